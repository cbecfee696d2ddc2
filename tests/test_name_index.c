/* The name index (sys/name_index.c) against the look-up it replaced: a scan from the front with
 * strcasecmp (strcmp for an exact index), over names of the shapes a large circuit gives
 * (`v.xf0317.vcap#branch`, `@r.x12.rleak[i]`, nodes), with duplicates that differ only in case,
 * through several growths, and prefix look-ups of a name's first bytes. The reference is
 * independent: it shares no code. */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "name_index.h"

enum { N = 5000 };

static long scan(int exact, char **names, size_t n, const char *want, size_t len)
{
    for (size_t i = 0; i < n; ++i)
        if (strlen(names[i]) == len && (exact ? strncmp(names[i], want, len) : strncasecmp(names[i], want, len)) == 0)
            return (long)i;
    return -1;
}

static void against_scan(int exact)
{
    static const char *const shapes[] = {"v.xf%04u.vcap#branch", "@r.xf%04u.rleak[i]", "xf%04u.c", "l.XF%04u.lcf#branch",
                                         "n%u", "B.xf%04u.BCF"};
    char **names = calloc(N, sizeof *names);
    assert_non_null(names);
    unsigned long seed = 12345u;
    hasel_name_index *x = exact ? hasel_name_index_alloc_exact(4) : hasel_name_index_alloc(4); /* it must grow */
    assert_non_null(x);
    for (size_t i = 0; i < N; ++i) {
        seed = seed * 6364136223846793005u + 1442695040888963407u;
        char buf[64];
        /* about one name in eight repeats an earlier one, in another case */
        const unsigned k = (unsigned)(seed >> 33) % 700u;
        snprintf(buf, sizeof buf, shapes[(seed >> 20) % 6], k);
        if ((seed >> 40) & 1)
            for (char *p = buf; *p; ++p) *p = (char)((*p >= 'a' && *p <= 'z') ? *p - 32 : *p);
        names[i] = strdup(buf);
        assert_non_null(names[i]);
        assert_int_equal(hasel_name_index_add(x, names[i], (long)i), HASEL_OK);
    }
    size_t found = 0, absent = 0;
    for (size_t i = 0; i < N; ++i) {
        const long want = scan(exact, names, N, names[i], strlen(names[i]));
        assert_int_equal(hasel_name_index_find(x, names[i]), want);
        found += want == (long)i;
        /* a prefix: the name without its last byte (mostly absent, sometimes another name) */
        const size_t len = strlen(names[i]) - 1;
        const long pre = scan(exact, names, N, names[i], len);
        assert_int_equal(hasel_name_index_find_n(x, names[i], len), pre);
        absent += pre < 0;
    }
    assert_int_equal(hasel_name_index_find(x, "v.xf9999.vcap#branch"), -1);
    assert_int_equal(hasel_name_index_find(x, ""), -1);
    /* the test means something: both first occurrences and repeats, and misses */
    assert_true(found > 100 && found < N);
    assert_true(absent > 100);
    /* a name in another case: the same name, or (exact) none */
    const long upper = hasel_name_index_find(x, "V.XF0001.VCAP#BRANCH"), lower = hasel_name_index_find(x, "v.xf0001.vcap#branch");
    assert_int_equal(upper, scan(exact, names, N, "V.XF0001.VCAP#BRANCH", 20));
    assert_int_equal(lower, scan(exact, names, N, "v.xf0001.vcap#branch", 20));
    if (!exact) assert_int_equal(upper, lower);
    hasel_name_index_free(x);
    for (size_t i = 0; i < N; ++i) free(names[i]);
    free(names);
}

static void test_folding_case(void **state)
{
    (void)state;
    against_scan(0);
}

static void test_exact(void **state)
{
    (void)state;
    against_scan(1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_folding_case), cmocka_unit_test(test_exact)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
