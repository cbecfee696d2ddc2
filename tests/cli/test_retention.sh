#!/usr/bin/env bash
# Charge retention in the force (docs/dynamics.md, "Charge retention"), through the CLI:
# 1. a DC step into a fibre held at rest (C fixed at C0): the active layer's voltage against the
#    closed form V0 cdrift/(C0+cdrift) exp(-t/tau), tau = rdrift (C0 + cdrift), at several times,
#    and the same circuit in the ngspice program alone with the stand-in at c0 = C0;
# 2. examples/netlist-dc-hold-retention.ini (the fibre moves, C(t) varies): the active layer's
#    voltage against a separate integration of the exact ODE d[(C+Ct) va]/dt = Ct dV/dt - va/R
#    with C(t) from the mechanics, the stroke lost during the hold and regained at the short;
#    examples/netlist-polarity-reversal.ini (same retention parameters): no phase loses stroke
#    against the first one;
# 3. every run's books close (the bar of the other co-simulation tests: 1e-3, 1e-4 for the circuit).
# Usage: test_retention.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1
src=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"

json_num() { sed -n "s/^[[:space:]]*\"$1\":[[:space:]]*\\([^,]*\\),\\{0,1\\}$/\\1/p" "$2" | head -1; }
# near GOT WANT REL: |got - want| <= rel |want|
near() { awk -v g="$1" -v w="$2" -v r="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; a = w < 0 ? -w : w; exit !(g != "" && d <= r * a) }'; }
# below GOT BOUND: got <= bound
below() { awk -v g="$1" -v b="$2" 'BEGIN { exit !(g != "" && g + 0 <= b + 0) }'; }
# books DIR: the audit closes (circuit 1e-4, fibres' and whole books 1e-3)
books() {
  below "$(json_num circuit_closure_rel "$1/summary.json")" 1e-4 && below "$(json_num fibre_closure_rel "$1/summary.json")" 1e-3 &&
    below "$(json_num closure_rel "$1/summary.json")" 1e-3
}
# column FILE NAME: the index of a CSV column
column() { head -1 "$1" | tr ',' '\n' | grep -n -x -- "$2" | cut -d: -f1; }

# ---- 1. fixed C: a 10 us step to 8 kV behind 1 kohm, a load the fibre cannot lift ----
cp "$src/netlists/hasel_fibre_standin.lib" .
cat >step.cir <<'EOF2'
* DC step into a fibre with charge retention
.include hasel_fibre_standin.lib
.param c0=17.695p
Vs s 0 PWL(0 0 10u 8k)
Rs s fp 1k
X1 fp 0 hasel_fibre c0={c0} rdrift=100meg cdrift=1n
.tran 100u 300m 0 100u
.meas tran va1 FIND par('v(fp)-v(x1.d)') AT=50m
.meas tran va2 FIND par('v(fp)-v(x1.d)') AT=150m
.meas tran va3 FIND par('v(fp)-v(x1.d)') AT=300m
.end
EOF2
cat >step.ini <<EOF2
[scene]
name = retention-step
analysis = transient
[fibre]
design = $src/models/designs/paper-optimum.ini
[drive]
kind = netlist
netlist = step.cir
[load]
force = 100
[solver]
rtol = 1e-8
[output]
plots = none
EOF2
if "$bin" run step.ini --out step --quiet 2>err.txt; then ok; else bad "fixed-C step run: $(cat err.txt)"; fi
f=step/fibre-X1.csv
ct=$(column "$f" time_s) cv=$(column "$f" voltage_V) cc=$(column "$f" capacitance_F) ch=$(column "$f" held_at_stop)
# The fibre never moves (held at rest) and its capacitance stays C0.
c0=$(awk -F, -v c="$cc" 'NR == 2 { print $c }' "$f")
if awk -F, -v c="$cc" -v h="$ch" -v c0="$c0" 'NR > 1 { d = $c - c0; if (d < 0) d = -d; if (d > 1e-9 * c0 || $h != 1) bad = 1 }
    END { exit bad }' "$f"; then ok; else bad "the fibre moved under the step (C0 $c0)"; fi
# The closed form, t from the middle of the 10 us rise, within 2e-3 (step ~ 1e-4 of tau).
for t in 0.01 0.05 0.1 0.2 0.3; do
  got=$(awk -F, -v c="$ct" -v v="$cv" -v t="$t" 'NR > 1 { d = $c - t; if (d < 0) d = -d; if (best == "" || d < best) { best = d; x = $v } }
      END { print x }' "$f")
  want=$(awk -v c0="$c0" -v t="$t" 'BEGIN { ct = 1e-9; tau = 1e8 * (c0 + ct); print 8000 * ct / (c0 + ct) * exp(-(t - 5e-6) / tau) }')
  echo "fixed C: active layer at $t s: $got V, closed form $want V"
  if near "$got" "$want" 2e-3; then ok; else bad "fixed C: active layer at $t s: $got V, closed form $want V"; fi
done
if books step; then ok; else bad "fixed-C step: books do not close"; fi
# The ngspice program on the same circuit, stand-in at c0 = C0 (the closed form's C0 from above).
if command -v ngspice >/dev/null 2>&1; then
  sed -i "s/^\\.param c0=.*/.param c0=$c0/" step.cir
  ngspice -b step.cir >ng.txt 2>&1
  for m in "va1 0.05" "va2 0.15" "va3 0.3"; do
    set -- $m
    ref=$(sed -n "s/^$1[[:space:]]*=[[:space:]]*\\([^[:space:]]*\\).*/\\1/p" ng.txt | head -1)
    got=$(awk -F, -v c="$ct" -v v="$cv" -v t="$2" 'NR > 1 { d = $c - t; if (d < 0) d = -d; if (best == "" || d < best) { best = d; x = $v } }
        END { print x }' "$f")
    echo "fixed C: active layer at $2 s: $got V, ngspice alone $ref V"
    if near "$got" "$ref" 2e-3; then ok; else bad "fixed C: active layer at $2 s: $got V, ngspice alone $ref V"; fi
  done
fi

# ---- 2. the DC-hold example: the moving fibre against the exact ODE with its own C(t) ----
if "$bin" run "$src/examples/netlist-dc-hold-retention.ini" --out hold --quiet 2>err.txt; then ok; else bad "DC-hold example: $(cat err.txt)"; fi
f=hold/fibre-X1.csv
ct=$(column "$f" time_s) cv=$(column "$f" voltage_V) cc=$(column "$f" capacitance_F) cs=$(column "$f" strain)
# u = (C + Ct) va obeys du/dt = Ct dV/dt - u / (R (C + Ct)), V the netlist's source (8 kV over
# 1 ms, held to 1.2 s, back to 0 over 1 ms; the 100 kohm drop is < 2e-3 of it), integrated here
# row by row with the exponential of the mean rate. Compared at times off the rises, within 1 %.
awk -F, -v c="$ct" -v v="$cv" -v k="$cc" -v s="$cs" '
  function src(t) { return t < 1e-3 ? 8000 * t / 1e-3 : t < 1.2 ? 8000 : t < 1.201 ? 8000 * (1.201 - t) / 1e-3 : 0 }
  NR == 2 { u = 0; t0 = $c; c0 = $k }
  NR > 2 {
    h = $c - t0; r = 0.5 * (1 / (3e8 * (c0 + 1e-9)) + 1 / (3e8 * ($k + 1e-9)))
    u = u * exp(-r * h) + 1e-9 * (src($c) - src(t0)) * exp(-0.5 * r * h)
    t0 = $c; c0 = $k
    printf "%.9g %.9g %.9g %.9g\n", $c, $v, u / ($k + 1e-9), $s }' "$f" >ode.txt
for t in 0.05 0.2 0.4 0.8 1.19 1.25 1.5 1.9; do
  read -r _ got want _ <<<"$(awk -v t="$t" '{ d = $1 - t; if (d < 0) d = -d; if (best == "" || d < best) { best = d; l = $0 } } END { print l }' ode.txt)"
  echo "DC hold: active layer at $t s: $got V, ODE $want V"
  if near "$got" "$want" 1e-2; then ok; else bad "DC hold: active layer at $t s: $got V, ODE $want V"; fi
done
# The stroke: the peak in the first 50 ms, none left at the end of the hold (va ~ 0.2 kV, below
# the load's release), a contraction again after the drive returns to 0 (va ~ -7 kV).
peak1=$(awk '$1 < 0.05 && $4 > m { m = $4 } END { print m + 0 }' ode.txt)
end1=$(awk '$1 > 1.1 && $1 < 1.2 && $4 > m { m = $4 } END { print m + 0 }' ode.txt)
peak2=$(awk '$1 > 1.2 && $1 < 1.3 && $4 > m { m = $4 } END { print m + 0 }' ode.txt)
echo "DC hold: stroke $peak1 at the start, $end1 at the end of the hold, $peak2 after the short"
if below 0.15 "$peak1" && below "$end1" 1e-6 && below 0.15 "$peak2"; then ok
else bad "DC hold: stroke $peak1 at the start, $end1 at the end of the hold, $peak2 after the short"; fi
if books hold; then ok; else bad "DC hold: books do not close"; fi

# ---- polarity reversal, same retention: every phase keeps the first phase's stroke ----
# Physics: a phase starts with the trapped charge the previous, opposite phase left, which adds
# to the field across the active layer, so no later phase starts weaker than the first (X = 0;
# 1e-3 allowed for the solvers). The DC hold has lost 80 % of its stroke by 0.2 s.
if "$bin" run "$src/examples/netlist-polarity-reversal.ini" --out pol --quiet 2>err.txt; then ok; else bad "polarity example: $(cat err.txt)"; fi
f=pol/fibre-X1.csv
ct=$(column "$f" time_s) cs=$(column "$f" strain)
phases=$(awk -F, -v c="$ct" -v s="$cs" 'NR > 1 { p = int($c / 0.05); if (p > 3) p = 3; if ($s > m[p]) m[p] = $s }
    END { printf "%.9g %.9g %.9g %.9g", m[0], m[1], m[2], m[3] }' "$f")
read -r p0 p1 p2 p3 <<<"$phases"
echo "polarity reversal: phase peaks $phases; DC hold at 0.15-0.2 s: $(awk '$1 > 0.15 && $1 < 0.2 && $4 > m { m = $4 } END { print m + 0 }' ode.txt)"
if awk -v a="$p0" -v b="$p1" -v c="$p2" -v d="$p3" 'BEGIN { m = a * (1 - 1e-3); exit !(a > 0.1 && b >= m && c >= m && d >= m) }'; then ok
else bad "polarity reversal: phase peaks $phases (none may fall below the first's)"; fi
hold02=$(awk '$1 > 0.15 && $1 < 0.2 && $4 > m { m = $4 } END { print m + 0 }' ode.txt)
if below "$hold02" "$(awk -v a="$p0" 'BEGIN { print 0.5 * a }')"; then ok; else bad "DC hold at 0.15-0.2 s: $hold02, not below half of $p0"; fi
if books pol; then ok; else bad "polarity reversal: books do not close"; fi

echo "retention: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
