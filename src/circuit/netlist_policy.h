/* What a netlist may do before haselsim hands it to ngspice (docs/netlists.md, "Netlists are
 * code"). ngspice runs a `.control` block while it loads a netlist, runs a `*#` line as a command,
 * and takes a deck whose title is (or is set by `.title` to) `*ng_script` as a command script, so
 * such lines can run programs (`shell`), load shared libraries or write files; an `.include` or
 * `.lib` can pull in any file the user can read, and ngspice echoes the lines it cannot parse into
 * the error message; XSPICE code models and CIDER devices read the files their model cards name.
 * So by default a netlist, and every file it includes, must hold none of those commands and must
 * make ngspice read only regular files inside the allowed folders: the scene's folder, the
 * scene's include folders and the shipped netlists/. A text check that follows ngspice 39's own
 * reading of each file (include spellings, path search order, comments, line ends); where it
 * cannot tell what ngspice would read, it refuses. Nothing runs. */
#ifndef HASEL_NETLIST_POLICY_H
#define HASEL_NETLIST_POLICY_H

#include "../status.h"
#include "netlist.h"

/* Most allowed folders a check takes, and how deep includes may nest. */
#define HASEL_POLICY_MAX_ROOTS 16
#define HASEL_POLICY_MAX_DEPTH 8

/* The name of the start-up file the bridge leaves in ngspice's private working folder: the only
 * file there when ngspice reads a netlist, so the only one a path relative to that folder finds. */
#define HASEL_POLICY_WORKDIR_FILE ".spiceinit"

/* Checks nl (from hasel_netlist_read or _parse) and, recursively, every file ngspice would read
 * for it, against the allowed folders roots (NULL-terminated; a root that does not exist allows
 * nothing). A file is allowed if its real path (symbolic links resolved) lies in or below a root.
 * ngspice runs nl from its private working folder (the bridge's): a relative path in nl's own
 * lines resolves there, as ngspice resolves it. dir is unused (kept for callers; pass NULL).
 * Returns HASEL_OK or HASEL_EINVAL with "file:line: ..." naming the card at fault. */
int hasel_netlist_policy_check(const hasel_netlist *nl, const char *dir, const char *const *roots,
                               hasel_error *err);

/* Reads the netlist at path with the front end (its errors as hasel_netlist_read's) and checks it. */
int hasel_netlist_policy_check_file(const char *path, const char *const *roots, hasel_error *err);

#endif
