#!/usr/bin/env bash
# The confined children through the CLI (docs/robustness.md): every hang class ends within its
# wall-clock limit with one line and exit 1 and no results; a netlist that crashes ngspice ends as
# one line with exit 1 and no results; a trusted netlist still cannot start a program or write
# outside its run; gnuplot cannot start a program whatever a title says.
# Usage: test_confinement.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"
marker=$(mktemp -u /tmp/haselsim-pwned-XXXXXX)
cleanup='rm -f "$marker"'
cli_workdir "$@"
# The children's private folders go here, so that what is left behind is this script's alone.
mkdir -p "$work/tmp"
export TMPDIR="$work/tmp"

cp "$src/netlists/hasel_fibre_standin.lib" .
cat >floating.cir <<'EOF'
* a fibre on two floating nodes: ngspice never converges (it hung, growing memory)
.include hasel_fibre_standin.lib
Vdrv drv 0 PWL(0 0 40m 8k)
Rs drv 0 100k
X1 fa fb hasel_fibre
.tran 20u 150m
.end
EOF
cat >ramp.cir <<'EOF'
* a ramp with parameters a scene may override
.include hasel_fibre_standin.lib
.param vmax=8k rs=100k
Vdrv drv 0 PWL(0 0 40m {vmax} 100m {vmax} 101m 0)
Rs drv fp {rs}
X1 fp 0 hasel_fibre
.tran 20u 150m
.end
EOF
cat >crash.cir <<'EOF'
* an external source with a DC value: segfaults ngspice 39 (fixed upstream in 41)
.include hasel_fibre_standin.lib
Vx drv 0 dc 0 external
Rs drv fp 100k
X1 fp 0 hasel_fibre
.tran 20u 150m
.end
EOF
cat >shell.cir <<EOF
* a trusted netlist whose .control block tries to start programs and write outside its run
.include hasel_fibre_standin.lib
Vdrv drv 0 PWL(0 0 40m 8k)
Rs drv fp 100k
X1 fp 0 hasel_fibre
.tran 20u 150m
.control
shell /bin/touch $marker
echo x > $marker
.endc
.end
EOF
# scene NAME NETLIST DRIVE-LINE SOLVER-LINE
scene() {
  cat >"$1.ini" <<EOF
[scene]
name = $1
[fibre]
design = $src/models/designs/paper-optimum.ini
[drive]
kind = netlist
netlist = $2
$3
[solver]
t_end = 150m
$4
[output]
plots = none
EOF
}
scene floating floating.cir "" ""
scene noopiter ramp.cir "" "spice_options = noopiter gminsteps=0 srcsteps=0"
scene negres ramp.cir "parameters = rs=-100k" ""
scene vmax ramp.cir "parameters = vmax=1e9" ""
scene crash crash.cir "" ""
scene shell shell.cir "" ""
cat >tinystep.ini <<EOF
[scene]
name = tinystep
[fibre]
design = $src/models/designs/paper-optimum.ini
[solver]
max_step = 1e-15
[output]
plots = none
EOF

# expect_within SECONDS STATUS REGEX -- args: as expect, and it ends within SECONDS; no results left.
expect_within() {
  local limit=$1 out
  shift
  local t0 t1
  t0=$(date +%s.%N)
  expect "$@"
  t1=$(date +%s.%N)
  if awk -v a="$t0" -v b="$t1" -v l="$limit" 'BEGIN { exit !(b - a < l) }'; then ok; else bad "$* took more than $limit s"; fi
  out=$(sed -n 's/.*--out \([^ ]*\).*/\1/p' <<<"$*")
  if [ -z "$(ls -A "$out" 2>/dev/null | grep -v '^\.haselsim')" ]; then ok; else bad "$out holds results after a failed run: $(ls "$out")"; fi
}

# Hang classes: each ends at its limit (3 s here) or earlier (runaway bound), exit 1, one line.
expect_within 20 1 "floating.cir: stopped at the wall-clock limit of 3 s" -- run floating.ini --out o-floating --wall-limit 3
expect_within 20 1 "ramp.cir: stopped at the wall-clock limit of 3 s" -- run noopiter.ini --out o-noopiter --wall-limit 3
expect_within 20 1 "beyond the runaway bound of 1e\+06 V \(\[solver\] node_limit\)" -- run negres.ini --out o-negres --wall-limit 30
expect_within 20 1 "node drv reached .* beyond the runaway bound" -- run vmax.ini --out o-vmax --wall-limit 30
expect_within 20 1 "transient: stopped at the wall-clock limit of 3 s" -- run tinystep.ini --out o-tinystep --wall-limit 3
expect 2 "--wall-limit = 'soon': not a number" -- run tinystep.ini --wall-limit soon

# A crash inside ngspice: one line naming the netlist and the signal, exit 1, nothing written.
expect_within 30 1 "netlist .*crash.cir: crashed with signal 11 \(Segmentation fault\); no result was written" -- \
  run crash.ini --out o-crash
# No private folder left behind by any of the runs above.
if [ -z "$(ls -A "$TMPDIR")" ]; then ok; else bad "private folders left behind: $(ls -A "$TMPDIR")"; fi

# Trusted: the policy is lifted, the confinement is not: neither the shell nor the write happens.
"$bin" run shell.ini --out o-shell --trust-netlist >out.txt 2>err.txt
[ ! -e "$marker" ] && ok || bad "a trusted netlist's .control block wrote $marker"

# gnuplot: a title that would close its string and call system() runs nothing.
cat >title.ini <<EOF
[scene]
name = q' . system('touch $marker') . '
[fibre]
design = $src/models/designs/paper-optimum.ini
[solver]
t_end = 20m
EOF
"$bin" run title.ini --out o-title >out.txt 2>err.txt
[ ! -e "$marker" ] && ok || bad "a scene name ran a command through gnuplot"

echo "confinement: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
