#!/bin/sh
# Regenerates pocket-field-corners.csv: the zipping front's corner in the electrode's field solved
# by FreeFEM (pocketfield2d.edp) at Kellaris' tension, at six tangent angles along the paper's
# optimum's stroke with their g / lambda (BOPP, 20 um: g / lambda = 0.0794 / sin(alpha / 2)) and at
# one of films ten times softer, at N elements along 24 lambda (default 1000: N = 250 and 500
# differ by 6e-8 at most).
#   N=1000 sh tests/validation/make-pocketfield-reference.sh
here=$(cd "$(dirname "$0")" && pwd)
printf '%s\n' "0.6 0.2671" "0.9 0.1826" "1.2 0.1411" "1.4 0.1230" "1.5707963267948966 0.1123" "1.2 0.4462" "0.3 0.5306" |
    exec sh "$here/freefem-table.sh" "$here/pocketfield2d.edp" "$here/pocket-field-corners.csv" \
        "alpha_rad,g_over_lambda,far_tension_over_T,front_reaction_over_T,virtual_kink_over_lambda,extra_length_over_lambda,fillet_area_over_lambda2" alpha,b \
        far_tension,front_reaction,virtual_kink_over_lambda,extra_length_over_lambda,fillet_area_over_lambda2 -n "${N:-1000}"
