#!/bin/sh
# Refinement and truncation study behind capacitance2d-convergence.md.
#   sh tests/validation/convergence-study.sh [variant ...]
# Each variant is a quoted set of extra capacitance2d.edp options; the
# default set is the one in the note.  Prints one line per state and variant:
#   geometry alpha options C triangles wall_s
set -eu
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -eq 0 ]; then
    set -- "-refine 1" "-refine 2" "-refine 4" \
        "-refine 1 -farbc 0" "-refine 1 -farbc 1" "-refine 1 -Rfar 40"
fi
sh "$here/make-reference.sh" --states | while read -r g Lp Le t a0 a ef el eo; do
    for v in "$@"; do
        start=$(date +%s.%N)
        # $v is split into options on purpose
        out=$(FreeFem++-nw -v 0 "$here/capacitance2d.edp" -Lp "$Lp" -Le "$Le" -t "$t" \
            -alpha0 "$a0" -alpha "$a" -epsf "$ef" -epsl "$el" -epso "$eo" $v 2>/dev/null) || out="FAILED"
        end=$(date +%s.%N)
        C=$(echo "$out" | tail -n 1 | awk '$1 == "C_per_width_F_per_m" { print $2 }')
        nt=$(echo "$out" | awk '$2 == "triangles" { print $3 }')
        echo "$g $a [$v] C=${C:-FAILED} nt=${nt:-?} wall=$(echo "$end - $start" | bc)"
    done
done
