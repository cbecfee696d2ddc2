#!/usr/bin/env bash
# The stored FE reference (reference-states.csv, refine 4) must be what capacitance2d.edp computes:
# re-run FreeFEM on one stored state (the second row: partly zipped, the typical case) at refine 1,
# which takes seconds instead of minutes, and compare. Refine 1 differs from refine 4 by at most
# 2.3e-4 (capacitance2d-convergence.md), so the tolerance is 5e-4: a stale table or a changed
# script beyond that fails. Usage: check-reference.sh FREEFEM_BINARY [REFINE [TOLERANCE]]
set -euo pipefail
ff=$1
refine=${2:-1}
tol=${3:-5e-4}
here=$(cd "$(dirname "$0")" && pwd)
row=$(sed -n 3p "$here/reference-states.csv")
IFS=, read -r g Lp Le t a0 a ef el eo stored <<<"$row"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
got=$("$ff" -v 0 "$here/capacitance2d.edp" -Lp "$Lp" -Le "$Le" -t "$t" -alpha0 "$a0" -alpha "$a" \
  -epsf "$ef" -epsl "$el" -epso "$eo" -refine "$refine" 2>/dev/null | tail -n 1 | awk '$1 == "C_per_width_F_per_m" { print $2 }')
[ -n "$got" ] || { echo "FAIL: FreeFEM gave no capacitance for $g alpha=$a"; exit 1; }
if awk -v a="$got" -v b="$stored" -v tol="$tol" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d; exit !(d <= tol) }'; then
  echo "FE reference reproduced: $g alpha=$a stored $stored, recomputed $got (refine $refine)"
  echo "freefem: 1 passed, 0 failed"
else
  echo "FAIL: $g alpha=$a stored $stored, recomputed $got (refine $refine): the table is stale"
  echo "freefem: 0 passed, 1 failed"
  exit 1
fi
