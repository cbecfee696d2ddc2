/* Entry point of the haselsim command: dispatches to one subcommand per file in cli/. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "../optimize/distribute.h"
#include "../sys/cleanup.h"
#include "cli.h"

static const char usage[] =
    "usage: haselsim <command> [options]\n"
    "\n"
    "Circuit-level electro-mechanical simulation of Peano-HASEL artificial-muscle fibres.\n"
    "\n"
    "commands:\n"
    "  run       run a scene file: curve, transient (activation cycle), sweep, severity or muscle\n"
    "  curve     quasi-static force, strain and capacitance curve of one fibre design\n"
    "\n"
    "options:\n"
    "  -h, --help     this text; 'haselsim <command> --help' for a command's options\n"
    "  --version      print the version\n"
    "\n"
    "Numbers accept SPICE engineering notation: 20u, 7.6k, 80m, 1meg (docs/cli.md).\n"
    "Exit status: 0 success, 1 the run failed, 2 bad input; 130, 143, 153 stopped by SIGINT,\n"
    "SIGTERM, SIGXFSZ (unfinished files removed).\n";

int hasel_cli_fail(const hasel_error *err)
{
    fprintf(stderr, "haselsim: %s\n", err->message[0] ? err->message : hasel_status_text(err->status));
    return hasel_status_is_input_error(err->status) ? HASEL_EXIT_USAGE : HASEL_EXIT_FAILURE;
}

int main(int argc, char **argv)
{
    /* gnuplot runs behind a pipe: if it dies, a write must fail with an error, not kill us. */
    signal(SIGPIPE, SIG_IGN);
    /* SIGINT, SIGTERM, SIGXFSZ: remove this run's unfinished files, one line, status 128 + signal
     * (sys/cleanup.h, docs/cli.md). */
    hasel_error err = {0};
    if (hasel_cleanup_install(&err) != HASEL_OK) return hasel_cli_fail(&err);
    /* GSL's default handler aborts; haselsim checks every status itself. */
    gsl_set_error_handler_off();
    if (argc < 2) {
        fputs(usage, stderr);
        return HASEL_EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0) {
        fputs(usage, stdout);
        return HASEL_EXIT_OK;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("haselsim %s\n", HASEL_VERSION);
        return HASEL_EXIT_OK;
    }
    if (strcmp(cmd, "curve") == 0) return hasel_cli_curve(argc - 1, argv + 1);
    if (strcmp(cmd, "run") == 0) {
        hasel_mpi_begin(&argc, &argv); /* only under an MPI launcher (docs/optimisation.md) */
        const int rc = hasel_cli_run(argc - 1, argv + 1);
        hasel_mpi_end();
        return rc;
    }
    fprintf(stderr, "haselsim: unknown command '%s' (try 'haselsim --help')\n", cmd);
    return HASEL_EXIT_USAGE;
}
