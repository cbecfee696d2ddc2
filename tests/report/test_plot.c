/* The gnuplot text escape (report/plot.c, hasel_plot_put_text): hostile strings are written as
 * the hand-worked gnuplot literal (quotes doubled, non-printable bytes as '?'), and the gnuplot
 * program itself, given `print` of each literal, prints the sanitised text back and runs nothing
 * (no file that a `system`, a backquote or a quote breaking out of the string would create).
 * A figure whose script gnuplot refuses is one line naming the figure and gnuplot's reason, and
 * leaves no file behind (neither the figure nor the script gnuplot read). */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "report/plot.h"

#include <dirent.h>

typedef struct {
    const char *in, *literal, *printed;
} text_case;

static const text_case cases[] = {
    {"plain", "'plain'", "plain"},
    {"x' . system('touch pwned1') . 'y", "'x'' . system(''touch pwned1'') . ''y'", "x' . system('touch pwned1') . 'y"},
    {"`touch pwned2`", "'`touch pwned2`'", "`touch pwned2`"},
    {"a\\nb \\' c", "'a\\nb \\'' c'", "a\\nb \\' c"},
    {"new\nline'; system('touch pwned3'); print '", "'new?line''; system(''touch pwned3''); print '''",
     "new?line'; system('touch pwned3'); print '"},
    {"latin-1 \xe9 and \xc3\xa9", "'latin-1 ? and \xc3\xa9'", "latin-1 ? and \xc3\xa9"},
    {"esc \x1b[31m red", "'esc ?[31m red'", "esc ?[31m red"},
    {"{/Symbol a}^2_x @", "'{/Symbol a}^2_x @'", "{/Symbol a}^2_x @"},
};
#define NCASES (sizeof cases / sizeof cases[0])

static void test_literals(void **state)
{
    (void)state;
    for (size_t i = 0; i < NCASES; ++i) {
        char *buf = NULL;
        size_t n = 0;
        FILE *fp = open_memstream(&buf, &n);
        assert_non_null(fp);
        hasel_plot_put_text(fp, cases[i].in);
        fclose(fp);
        if (strcmp(buf, cases[i].literal) != 0) print_error("case %zu: got %s, want %s\n", i, buf, cases[i].literal);
        assert_string_equal(buf, cases[i].literal);
        free(buf);
    }
    char *buf = NULL;
    size_t n = 0;
    FILE *fp = open_memstream(&buf, &n);
    assert_non_null(fp);
    hasel_plot_put_column(fp, "say \"hi\"\t");
    fclose(fp);
    assert_string_equal(buf, "\"say 'hi'?\"");
    free(buf);
}

/* Skips the test where gnuplot is not installed; else makes the scratch folder dir (a mkdtemp template). */
static void gnuplot_dir(char *dir)
{
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        print_message("  gnuplot not installed: skipped\n");
        skip();
    }
    assert_non_null(mkdtemp(dir));
}

static void test_gnuplot_reads_back(void **state)
{
    (void)state;
    char dir[] = "/tmp/hasel-plot-test.XXXXXX";
    gnuplot_dir(dir);
    char script[64 + sizeof dir], out[64 + sizeof dir], cmd[256 + 3 * sizeof dir];
    snprintf(script, sizeof script, "%s/script.gp", dir);
    snprintf(out, sizeof out, "%s/out.txt", dir);
    FILE *g = fopen(script, "w");
    assert_non_null(g);
    fputs("set print '-'\n", g);
    for (size_t i = 0; i < NCASES; ++i) {
        fputs("print ", g);
        hasel_plot_put_text(g, cases[i].in);
        fputc('\n', g);
        fputs("set title ", g); /* the form the report writers use */
        hasel_plot_put_text(g, cases[i].in);
        fputs(" noenhanced\n", g);
    }
    fclose(g);
    snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot script.gp >out.txt 2>&1", dir);
    assert_int_equal(system(cmd), 0);
    FILE *fp = fopen(out, "r");
    assert_non_null(fp);
    char line[512];
    for (size_t i = 0; i < NCASES; ++i) {
        assert_non_null(fgets(line, sizeof line, fp));
        line[strcspn(line, "\n")] = '\0';
        if (strcmp(line, cases[i].printed) != 0) print_error("case %zu: gnuplot printed '%s'\n", i, line);
        assert_string_equal(line, cases[i].printed);
    }
    assert_null(fgets(line, sizeof line, fp)); /* nothing else: no error, no output of a command */
    fclose(fp);
    for (int k = 1; k <= 3; ++k) {
        char pwned[64 + sizeof dir];
        snprintf(pwned, sizeof pwned, "%s/pwned%d", dir, k);
        if (access(pwned, F_OK) == 0) print_error("%s exists: gnuplot ran a command\n", pwned);
        assert_int_not_equal(access(pwned, F_OK), 0);
    }
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

static void test_refused_script(void **state)
{
    (void)state;
    char dir[] = "/tmp/hasel-plot-test.XXXXXX";
    gnuplot_dir(dir);
    char path[64 + sizeof dir];
    snprintf(path, sizeof path, "%s/figure.png", dir);
    hasel_plot *pl = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_plot_open(&pl, path, &err), HASEL_OK);
    fputs("plot no_such_function(x)\n", hasel_plot_stream(pl));
    assert_int_equal(hasel_plot_close(pl, &err), HASEL_EEXTERNAL);
    print_message("  %s\n", err.message);
    assert_non_null(strstr(err.message, "gnuplot failed for "));
    assert_non_null(strstr(err.message, "figure.png: line "));
    assert_non_null(strstr(err.message, "undefined function: no_such_function"));
    assert_null(strstr(err.message, ".tmp."));
    assert_null(strchr(err.message, '\n'));
    DIR *d = opendir(dir);
    assert_non_null(d);
    int files = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            print_error("left behind: %s\n", e->d_name);
            files++;
        }
    closedir(d);
    assert_int_equal(files, 0);
    assert_int_equal(rmdir(dir), 0);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_literals), cmocka_unit_test(test_gnuplot_reads_back),
    cmocka_unit_test(test_refused_script))
