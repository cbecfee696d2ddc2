#!/usr/bin/env bash
# `cmake --install` delivers a usable library: install into a temporary prefix, build a program
# against it with pkg-config alone, and run it. The program checks Kellaris' closed form at rest
# against Eq. 4 evaluated here by hand (13.1279 N for the paper's optimum, 1e-4 relative).
# Usage: check-install.sh BUILD_DIR
set -euo pipefail
build=$1
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
libdir=$(find "$prefix" -name haselsim.pc -printf '%h\n' | head -1)
[ -n "$libdir" ] || { echo "FAIL: no haselsim.pc installed"; exit 1; }
[ -x "$prefix/bin/haselsim" ] || { echo "FAIL: no haselsim CLI installed"; exit 1; }
[ -f "$prefix/share/haselsim/models/designs/paper-optimum.ini" ] || { echo "FAIL: models not installed"; exit 1; }
cat >"$prefix/use.c" <<'C'
#include <math.h>
#include <stdio.h>
#include <haselsim/haselsim.h>
int main(void)
{
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    if (hasel_pouch_init(&p, &f, &err) != HASEL_OK) { puts(err.message); return 1; }
    double F = hasel_force_kellaris(&p, f.alpha0, f.voltage);
    double by_hand = cos(0.4) / (1 - cos(0.4)) * 8.8541878128e-12 * 2.2 * 0.08 / (4 * 20e-6) * 7600.0 * 7600.0;
    printf("F = %.6f N, by hand %.6f N\n", F, by_hand);
    return fabs(F / by_hand - 1) < 1e-4 ? 0 : 1;
}
C
export PKG_CONFIG_PATH="$libdir"
# shellcheck disable=SC2046 # pkg-config prints a list of flags
cc -std=c11 "$prefix/use.c" -o "$prefix/use" $(pkg-config --cflags --libs haselsim) -lm -Wl,-rpath,"$(pkg-config --variable=libdir haselsim)"
"$prefix/use"
"$prefix/bin/haselsim" curve --points 3 >/dev/null
echo "install: 1 passed, 0 failed"
