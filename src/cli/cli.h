/* The haselsim command: subcommands only parse arguments and call the library. Exit statuses:
 * 0 success, 1 the run failed (solver, I/O, external program), 2 bad input (docs/cli.md). */
#ifndef HASEL_CLI_H
#define HASEL_CLI_H

#include "../status.h"

enum { HASEL_EXIT_OK = 0, HASEL_EXIT_FAILURE = 1, HASEL_EXIT_USAGE = 2 };

int hasel_cli_curve(int argc, char **argv);
int hasel_cli_run(int argc, char **argv);

/* Prints "haselsim: message" on stderr and returns the exit status for err's class. */
int hasel_cli_fail(const hasel_error *err);

#endif
