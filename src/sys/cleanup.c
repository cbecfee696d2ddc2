/* The cleanup registry (see cleanup.h). Stub: records nothing yet; the signal handling lands with
 * the output-folder work. */
#include "cleanup.h"

int hasel_cleanup_install(hasel_error *err) { (void)err; return HASEL_OK; }
int hasel_cleanup_add_file(const char *path, hasel_error *err) { (void)path; (void)err; return HASEL_OK; }
void hasel_cleanup_remove_file(const char *path) { (void)path; }
int hasel_cleanup_add_dir(const char *path, hasel_error *err) { (void)path; (void)err; return HASEL_OK; }
void hasel_cleanup_remove_dir(const char *path) { (void)path; }
int hasel_cleanup_add_child(pid_t pid, hasel_error *err) { (void)pid; (void)err; return HASEL_OK; }
void hasel_cleanup_remove_child(pid_t pid) { (void)pid; }
