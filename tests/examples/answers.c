/* Stored answers for every shipped example (every .ini of examples/, found in the folder, not listed by
 * hand): runs `haselsim run EXAMPLE --out DIR --quiet` for each, reads its summary.json and
 * compares the key figures with tests/examples/answers/<example>.json, each within its stated
 * tolerance. With --refresh it writes the answers anew and prints what changed, figure by figure,
 * so that a change of behaviour is a reviewed diff, never a silent drift.
 *
 * What is stored: every number of summary.json except run statistics that depend on the machine or
 * on the solver's path rather than on the answer (wall times, step and call counts); of arrays the
 * first three elements and the last. Tolerances, by the figure's name:
 * - a residual (closure, error, tellegen, balance, ..._rel): an upper bound, max(10 x stored, 1e-9)
 *   (a residual that grows tenfold is a regression; one that shrinks is not);
 * - anything else: |new - stored| <= 1e-4 |stored| + 1e-12 (the solver tolerances are 1e-6 .. 1e-8;
 *   1e-4 leaves room for another compiler's rounding, not for a change of physics).
 * The reference is independent of the code under test in the sense that matters here: it is what
 * the previous reviewed version computed, and each refresh says what moved.
 * Every summary (and an optimisation's best-circuit/summary.json) is also validated against
 * docs/summary.schema.json (schema.c: the subset of JSON Schema it uses); the validator is first
 * shown to refuse two summaries that break the schema, so that a pass means something.
 * Usage: answers HASELSIM SOURCE_DIR [--refresh] [FILTER] */
#define _GNU_SOURCE
#include <cjson/cJSON.h>
#include <dirent.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "schema.h"

extern char **environ;

#define PATH_LEN 4096

static int skipped_name(const char *name)
{
    static const char *const skip[] = {"wall_s", "wall", "seconds", "accepted", "rejected", "source_calls", "steps",
                                       "rhs_evals", "events", "restarts", "evaluations_per_s", "time_s_per_eval",
                                       "circuit_evaluations_s", "sync_calls", "landlock_abi", "child_peak_rss"};
    for (size_t i = 0; i < sizeof skip / sizeof skip[0]; ++i)
        if (strcmp(name, skip[i]) == 0) return 1;
    return strstr(name, "wall") != NULL || strstr(name, "time_per") != NULL;
}

static int residual_name(const char *name)
{
    static const char *const words[] = {"closure", "error", "tellegen", "balance", "_rel", "residual"};
    for (size_t i = 0; i < sizeof words / sizeof words[0]; ++i)
        if (strstr(name, words[i]) != NULL) return 1;
    return 0;
}

/* Every stored number of a summary, as "path" -> value, into out (an object). */
static void collect(const cJSON *node, const char *path, const char *name, cJSON *out)
{
    if (cJSON_IsNumber(node)) {
        if (!skipped_name(name) && strstr(path, "wall") == NULL) cJSON_AddNumberToObject(out, path, node->valuedouble);
        return;
    }
    if (cJSON_IsArray(node)) {
        const int n = cJSON_GetArraySize(node);
        for (int i = 0; i < n; ++i) {
            if (i >= 3 && i != n - 1) continue;
            char sub[PATH_LEN];
            snprintf(sub, sizeof sub, "%s/%d", path, i);
            collect(cJSON_GetArrayItem(node, i), sub, name, out);
        }
        return;
    }
    if (cJSON_IsObject(node))
        for (const cJSON *c = node->child; c != NULL; c = c->next) {
            char sub[PATH_LEN];
            snprintf(sub, sizeof sub, "%s%s%s", path, path[0] ? "/" : "", c->string);
            collect(c, sub, c->string, out);
        }
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf != NULL && (got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 == cap) {
            char *grown = realloc(buf, cap *= 2);
            if (grown == NULL) free(buf);
            buf = grown;
        }
    }
    fclose(f);
    if (buf != NULL) buf[n] = '\0';
    return buf;
}

static int run_example(const char *bin, const char *scene, const char *out)
{
    char *const argv[] = {(char *)bin, "run", (char *)scene, "--out", (char *)out, "--quiet", "--force", NULL};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    int rc = posix_spawn(&pid, bin, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int ws;
    if (waitpid(pid, &ws, 0) < 0) return -1;
    return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
}

static int compare(const char *example, const cJSON *stored, const cJSON *now)
{
    int bad = 0;
    for (const cJSON *s = stored->child; s != NULL; s = s->next) {
        const cJSON *n = cJSON_GetObjectItemCaseSensitive(now, s->string);
        const char *leaf = strrchr(s->string, '/');
        leaf = leaf != NULL ? leaf + 1 : s->string;
        if (!cJSON_IsNumber(n)) {
            printf("FAIL %s: %s is gone (stored %.9g)\n", example, s->string, s->valuedouble);
            bad++;
            continue;
        }
        const double a = s->valuedouble, b = n->valuedouble;
        const int ok = residual_name(s->string) ? b <= fmax(10.0 * fabs(a), 1e-9)
                                                : fabs(b - a) <= 1e-4 * fabs(a) + 1e-12;
        if (!ok) {
            printf("FAIL %s: %s = %.9g, stored %.9g (%s)\n", example, s->string, b, a,
                   residual_name(s->string) ? "residual bound 10x" : "rtol 1e-4");
            bad++;
        }
        (void)leaf;
    }
    return bad;
}

static int refresh(const char *example, const char *answer_path, const cJSON *old, const cJSON *now)
{
    int changed = 0;
    for (const cJSON *n = now->child; n != NULL; n = n->next) {
        const cJSON *o = old != NULL ? cJSON_GetObjectItemCaseSensitive(old, n->string) : NULL;
        if (o == NULL) printf("%s: new %s = %.9g\n", example, n->string, n->valuedouble), changed++;
        else if (o->valuedouble != n->valuedouble)
            printf("%s: %s %.9g -> %.9g\n", example, n->string, o->valuedouble, n->valuedouble), changed++;
    }
    for (const cJSON *o = old != NULL ? old->child : NULL; o != NULL; o = o->next)
        if (cJSON_GetObjectItemCaseSensitive(now, o->string) == NULL)
            printf("%s: gone %s (was %.9g)\n", example, o->string, o->valuedouble), changed++;
    char *text = cJSON_Print(now);
    FILE *f = text != NULL ? fopen(answer_path, "w") : NULL;
    int fail = f == NULL || fputs(text, f) < 0 || fputc('\n', f) < 0;
    if (f != NULL && fclose(f) != 0) fail = 1;
    free(text);
    if (fail) printf("FAIL %s: cannot write %s\n", example, answer_path);
    else if (changed == 0) printf("%s: unchanged\n", example);
    return fail;
}

/* Summaries the schema must refuse: no fibres[]; a fibre entry under the old ideal-drive names. */
static int schema_self_check(const cJSON *schema)
{
    static const char *const bad[] = {
        "{\"scene\": \"s\", \"analysis\": \"transient\", \"drive\": \"ideal\", \"effects\": []}",
        "{\"scene\": \"s\", \"analysis\": \"sweep\", \"drive\": \"ideal\", \"sweep\": {}, \"fibres\": [],"
        " \"breakdown\": {\"min_film_margin\": 2, \"min_margin_film\": 2, \"min_margin_liquid\": null,"
        " \"min_margin_air\": null, \"at_time_s\": 0}}"};
    int failures = 0;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        cJSON *doc = cJSON_Parse(bad[i]);
        if (doc == NULL || hasel_schema_validate(schema, doc, "self-check", 0) == 0) {
            printf("FAIL schema self-check: the validator accepts summary %zu, which breaks the schema\n", i);
            failures++;
        }
        cJSON_Delete(doc);
    }
    return failures;
}

static int validate_file(const cJSON *schema, const char *path, const char *what)
{
    char *text = slurp(path);
    cJSON *doc = text != NULL ? cJSON_Parse(text) : NULL;
    free(text);
    const int bad = doc != NULL ? hasel_schema_validate(schema, doc, what, 1) : 0;
    cJSON_Delete(doc);
    return bad;
}

static int by_name(const struct dirent **a, const struct dirent **b) { return strcmp((*a)->d_name, (*b)->d_name); }

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: answers HASELSIM SOURCE_DIR [--refresh] [FILTER]\n");
        return 2;
    }
    const char *bin = argv[1], *src = argv[2];
    const int do_refresh = argc > 3 && strcmp(argv[3], "--refresh") == 0;
    const char *filter = argc > 3 + do_refresh ? argv[3 + do_refresh] : NULL;
    char dir[PATH_LEN], work[] = "/tmp/haselsim-answers-XXXXXX";
    snprintf(dir, sizeof dir, "%s/examples", src);
    if (mkdtemp(work) == NULL) return 1;
    char schema_path[PATH_LEN + 32];
    snprintf(schema_path, sizeof schema_path, "%s/docs/summary.schema.json", src);
    char *schema_text = slurp(schema_path);
    cJSON *schema = schema_text != NULL ? cJSON_Parse(schema_text) : NULL;
    free(schema_text);
    if (schema == NULL) {
        printf("FAIL: cannot read the schema %s\n", schema_path);
        return 1;
    }
    int schema_failures = schema_self_check(schema);
    struct dirent **list;
    int n = scandir(dir, &list, NULL, by_name);
    if (n < 0) return 1;
    int failures = 0, checked = 0, failed_examples = 0;
    for (int i = 0; i < n; ++i) {
        const char *name = list[i]->d_name;
        const size_t len = strlen(name);
        if (len < 5 || strcmp(name + len - 4, ".ini") != 0 || (filter != NULL && strstr(name, filter) == NULL)) {
            free(list[i]);
            continue;
        }
        char scene[2 * PATH_LEN], out[2 * PATH_LEN], summary[2 * PATH_LEN + 16], answer[2 * PATH_LEN + 64];
        snprintf(scene, sizeof scene, "%s/%s", dir, name);
        snprintf(out, sizeof out, "%s/%.*s", work, (int)(len - 4), name);
        snprintf(summary, sizeof summary, "%s/summary.json", out);
        snprintf(answer, sizeof answer, "%s/tests/examples/answers/%.*s.json", src, (int)(len - 4), name);
        const int rc = run_example(bin, scene, out);
        char *text = rc == 0 ? slurp(summary) : NULL;
        if (rc == 0 && text == NULL) { /* the severity analysis's summary */
            snprintf(summary, sizeof summary, "%s/severity.json", out);
            text = slurp(summary);
        }
        cJSON *sum = text != NULL ? cJSON_Parse(text) : NULL;
        free(text);
        cJSON *now = cJSON_CreateObject();
        const int before = failures;
        if (sum == NULL) {
            printf("FAIL %s: the run exited %d%s\n", name, rc, rc == 0 ? " without a readable summary.json" : "");
            failures++;
        } else {
            collect(sum, "", "", now);
            const int invalid = hasel_schema_validate(schema, sum, name, 1);
            char best[2 * PATH_LEN + 64];
            snprintf(best, sizeof best, "%s/best-circuit/summary.json", out);
            const int invalid_best = access(best, F_OK) == 0 ? validate_file(schema, best, name) : 0;
            failures += invalid + invalid_best;
            char *stored_text = slurp(answer);
            cJSON *stored = stored_text != NULL ? cJSON_Parse(stored_text) : NULL;
            free(stored_text);
            if (do_refresh) failures += refresh(name, answer, stored, now);
            else if (stored == NULL) printf("FAIL %s: no stored answers (%s): run with --refresh\n", name, answer), failures++;
            else {
                const int bad = compare(name, stored, now);
                printf("%s: %d figures, %s\n", name, cJSON_GetArraySize(stored), bad ? "DIFFERENT" : "as stored");
                failures += bad;
            }
            cJSON_Delete(stored);
        }
        cJSON_Delete(sum);
        cJSON_Delete(now);
        checked++;
        failed_examples += failures > before;
        free(list[i]);
    }
    free(list);
    char *const rm[] = {"/bin/rm", "-rf", work, NULL}; /* only what the runs wrote */
    pid_t pid;
    if (posix_spawn(&pid, "/bin/rm", NULL, NULL, rm, environ) == 0) waitpid(pid, NULL, 0);
    cJSON_Delete(schema);
    printf("examples: %d passed, %d failed%s\n", checked - failed_examples, failed_examples,
           schema_failures ? "; the schema validator failed its self-check" : "");
    return failures > 0 || schema_failures > 0 || checked == 0;
}
