#!/usr/bin/env bash
# Valgrind memcheck of a representative subset (CI, .ci/run): the parsers' unit tests, the fuzz
# harnesses replaying their seeds and saved crashes, and the haselsim command on a curve, a short
# transient with every effect, a short sweep and a short netlist co-simulation (ngspice), each with
# its figures. Any invalid access, use of uninitialised memory or leak fails the script; ngspice's
# own unfreed allocations are suppressed (ngspice.supp), nothing else.
# Usage: tests/valgrind/run.sh [BUILD_DIR (default build)]
set -euo pipefail
cd "$(dirname "$0")/../.."
src=$PWD
build=$(cd "${1:-build}" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
vg=(valgrind --error-exitcode=99 --leak-check=full --show-leak-kinds=definite,indirect
  --errors-for-leak-kinds=definite,indirect --suppressions="$src/tests/valgrind/ngspice.supp" -q)
status=0
check() {
  local name=$1
  shift
  local t0=$SECONDS
  if (cd "$work" && "${vg[@]}" "$@" >"$work/$name.out" 2>"$work/$name.err"); then
    echo "valgrind: $name clean ($((SECONDS - t0)) s)"
  else
    status=1
    echo "valgrind: $name FAILED:"
    grep -E '==[0-9]+==' "$work/$name.err" | head -30 || tail -5 "$work/$name.err"
  fi
}
for t in test_units test_scene test_modelfile test_netlist test_netlist_policy test_geometry; do
  check "$t" "$build/tests/$t"
done
check fuzz_scene_replay "$build/tests/fuzz/fuzz_scene_replay" "$src/tests/fuzz/regress/fuzz_scene" "$src/examples"
check fuzz_modelfile_replay "$build/tests/fuzz/fuzz_modelfile_replay" "$src/tests/fuzz/regress/fuzz_modelfile" \
  "$src/models/materials" "$src/models/designs" "$src/models/muscles"
check fuzz_netlist_replay "$build/tests/fuzz/fuzz_netlist_replay" "$src/tests/fuzz/regress/fuzz_netlist" "$src/netlists"
check curve "$build/haselsim" curve --points 21 --output "$work/curve.csv" --plot "$work/curve.png" --quiet
check transient "$build/haselsim" run "$src/tests/valgrind/short.ini" --out "$work/short" --quiet
check sweep "$build/haselsim" run "$src/tests/valgrind/short-sweep.ini" --out "$work/sweep" --quiet
# Valgrind 3.19 does not know the Landlock system calls (it answers ENOSYS), so under it the
# confined child would refuse the netlist as on a kernel without Landlock: the netlist runs trusted
# here (seccomp alone); the confinement itself is tested in the normal and sanitizer builds.
check netlist "$build/haselsim" run "$src/tests/valgrind/short-netlist.ini" --out "$work/netlist" --quiet --trust-netlist
exit $status
