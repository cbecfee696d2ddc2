#!/usr/bin/env bash
# The modules' layers (docs/architecture.md "Layers"): which folders of src/ a folder's files may
# include. A module may include its own folder and the top-level status.h / units.h / name_index.h; an include of
# a folder not in its row is a layering violation (the input layer calling up into the solvers, a
# strategy library reaching for scenes). Reads the sources only: no build needed.
# Usage: test_layers.sh SRC_DIR
set -euo pipefail
src=${1:?usage: test_layers.sh SRC_DIR}
declare -A allowed=(
    [fibre]=""
    [muscle]=""
    [drive]=""
    [circuit]=""
    [optimize]="fibre muscle"
    [scene]="circuit drive effects fibre muscle optimize"
)
fail=0
checked=0
for module in "${!allowed[@]}"; do
    [ -d "$src/$module" ] || { echo "FAIL: no folder src/$module"; fail=1; continue; }
    for f in "$src/$module"/*.[ch]; do
        while IFS= read -r dep; do
            case " ${allowed[$module]} " in
                *" $dep "*) ;;
                *) echo "FAIL: ${f#"$src"/} includes ../$dep/ (src/$module may include: ${allowed[$module]:-nothing outside itself})"; fail=1 ;;
            esac
        done < <(sed -n 's|^#include "\.\./\([a-z_]*\)/.*|\1|p' "$f" | sort -u)
        checked=$((checked + 1))
    done
done
# The rule must see files (a wrong SRC_DIR would pass vacuously).
[ "$checked" -ge 20 ] || { echo "FAIL: only $checked files checked under $src"; fail=1; }
[ "$fail" -eq 0 ] && echo "layers: $checked files, no include across a layer"
exit "$fail"
