#!/usr/bin/env bash
# CLI contract of analysis = optimize: bad [optimize] keys exit 2 with file:line; the result files;
# the best design usable as a design file; the same seed gives the same search, another seed
# another; a scene infeasible everywhere says so (exit 1, "feasible": false); a voltage cap that
# binds lowers the chosen voltage to the cap; the paper's 2-D verification (Fig. 3a) gathers at
# alpha0 = 0.70 +- 0.02 rad within 70 generations. Usage: test_optimize.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"
cli_workdir "$@"

# scene NAME BODY: an optimize scene of the paper design with BODY appended to [optimize]
scene() { paper_scene "$1" optimize "[optimize]\n$2"; }

# Bad input: exit 2, file:line.
scene unknown 'mu = 10\nfrobnicate = 1\n'
expect 2 "unknown.ini:10: unknown key 'frobnicate' in \[optimize\]" -- run unknown.ini
scene param 'parameters = width, bogus\n'
expect 2 "param.ini:9: \[optimize\] parameters: 'bogus' is not width, alpha0, thickness or voltage" -- run param.ini
scene twice 'parameters = width, width\n'
expect 2 "twice.ini:9: \[optimize\] parameters: 'width' is given twice" -- run twice.ini
scene range 'width_min = 200m\nwidth_max = 100m\n'
expect 2 "range.ini:10: \[optimize\] width_min = 0.2 must be below width_max = 0.1" -- run range.ini
scene mu 'mu = 1\n'
expect 2 "mu.ini:9: \[optimize\] mu = '1': must be >= 2" -- run mu.ini
scene comma 'mu = 10\nlambda = 5\nselection = comma\n'
expect 2 "comma.ini:11: \[optimize\] selection = comma needs lambda >= mu" -- run comma.ini
scene circuit 'circuit_top_k = 2\n'
expect 2 "circuit.ini:9: \[optimize\] circuit_top_k needs a driver netlist" -- run circuit.ini
scene current 'max_peak_current = 1m\n'
expect 2 "current.ini:9: \[optimize\] max_peak_current is measured in a dynamic run" -- run current.ini
scene objective 'objective = best\n'
expect 2 "objective.ini:9: \[optimize\] objective = 'best': expected paper or max_strain" -- run objective.ini
scene muscle 'muscle = nowhere.ini\n'
expect 2 "muscle.ini:9: \[optimize\] muscle: .*nowhere.ini: cannot open" -- run muscle.ini
printf '[scene]\nanalysis = transient\n[optimize]\nmu = 10\n' >notopt.ini
expect 2 "notopt.ini:4: \[optimize\] mu is given but \[scene\] analysis is not optimize" -- run notopt.ini

scene mu7 'mu = 1e7\n'
expect 2 "mu7.ini:9: \[optimize\] mu = '1e7': must be >= 2 and <= 1e\+06" -- run mu7.ini
scene mu20k 'mu = 20k\n'
expect 2 "mu20k.ini:9: \[optimize\] mu = '20k': a count is written in plain digits \(20000\)" -- run mu20k.ini

# A key that has no effect: exit 2, file:line, the reason (docs/scenes.md, "[optimize] keys that
# have no effect").
scene unsearched 'parameters = voltage, alpha0\nwidth_max = 150m\n'
expect 2 "unsearched.ini:10: \[optimize\] width_max has no effect: width is not searched \(parameters = voltage, alpha0\)$" -- run unsearched.ini
scene outside 'parameters = voltage, alpha0\nthickness_min = 55u\n'
expect 2 "outside.ini:10: \[optimize\] thickness_min has no effect: thickness is not searched \(parameters = voltage, alpha0\), and the design's thickness 2e-05 m, which every candidate has, lies outside them" -- run outside.ini
for k in 'weight_force = 2' 'force_target = 8' 'split_strain = 0.04' 'strain_fraction = 0.7' \
  "muscle = $src/models/muscles/triceps-surae.ini" 'points = 32' 'nodes = 8' 'min_efficiency = 0.1' \
  'weight_strain = 2' 'weight_mimicry = 2' 'min_load_margin = 2'; do
  scene strain "objective = max_strain\n$k\n"
  expect 2 "strain.ini:10: \[optimize\] ${k%% *} has no effect with objective = max_strain" -- run strain.ini
done
for k in 'lambda = 20' 'selection = comma' 'recombination = intermediate' 'tau_global = 0.3' 'tau_local = 0.3' 'sigma_min = 1e-5'; do
  scene nogen "generations = 0\n$k\n"
  expect 2 "nogen.ini:10: \[optimize\] ${k%% *} has no effect with generations = 0" -- run nogen.ini
done
scene vfixed 'parameters = width\nmax_voltage = 6k\n'
expect 2 "vfixed.ini:10: \[optimize\] max_voltage has no effect: voltage is not searched \(parameters = width\), every candidate has the design's 7600 V, above it" -- run vfixed.ini
scene vlow 'voltage_min = 4k\nmax_voltage = 3.5k\n'
expect 2 "vlow.ini:10: \[optimize\] max_voltage = 3500 V is below voltage_min = 4000 V: no candidate can meet it" -- run vlow.ini
scene vhigh 'max_voltage = 9k\n'
expect 2 "vhigh.ini:9: \[optimize\] max_voltage = 9000 V has no effect: it is not below voltage_max = 8000 V \(the default\)" -- run vhigh.ini
scene tieroff 'driver_tier = off\n'
expect 2 "tieroff.ini:9: \[optimize\] driver_tier = off has no effect: there is no driver netlist" -- run tieroff.ini

# tau_global = tau_local = 0 are the strategy's own rates, 1/sqrt(2n) and 1/sqrt(2 sqrt(n)) with
# n = 4 parameters: the same search as those values written out.
scene tauauto 'mu = 6\nlambda = 6\ngenerations = 3\ntau_global = 0\ntau_local = 0\n'
scene taugiven 'mu = 6\nlambda = 6\ngenerations = 3\ntau_global = 0.35355339059327373\ntau_local = 0.5\n'
expect 0 "" -- run tauauto.ini --out tauauto --quiet
expect 0 "" -- run taugiven.ini --out taugiven --quiet
cmp -s tauauto/history.csv taugiven/history.csv && cmp -s tauauto/population-final.csv taugiven/population-final.csv && ok ||
  bad "tau = 0 is not 1/sqrt(2n), 1/sqrt(2 sqrt(n))"

# A small 4-D search: the files, the summary, a best design any scene can use.
scene small 'mu = 20\nlambda = 10\ngenerations = 5\nseed = 3\n'
expect 0 "" -- run small.ini --out small
for f in history.csv population-initial.csv population-final.csv best-design.ini best-film.ini best-liquid.ini summary.json; do
  [ -s "small/$f" ] && ok || bad "missing small/$f"
done
[ "$(wc -l <small/history.csv)" -eq 7 ] && [ "$(wc -l <small/population-final.csv)" -eq 21 ] && ok || bad "history or population row counts"
head -1 small/history.csv | grep -q '^generation,evaluations,best_cost,median_cost,worst_cost,feasible_parents,best_violation,best_width_m,best_alpha0_rad,best_thickness_m,best_voltage_V$' && ok || bad "history header"
for key in width_m alpha0_rad thickness_m voltage_V cost feasible constraints generations evaluations wall_s; do
  grep -q "\"$key\"" small/summary.json && ok || bad "summary.json has no $key"
done
grep -q '"evaluations":[[:space:]]*70' small/summary.json && ok || bad "20 + 5 x 10 evaluations"
printf '[scene]\nanalysis = curve\n[fibre]\ndesign = small/best-design.ini\n[output]\nplots = none\n' >use.ini
expect 0 "" -- run use.ini --out use --quiet
w=$(grep '^width' small/best-design.ini | sed 's/.*= //')
grep -q "\"width_m\":[[:space:]]*$(printf '%.6g' "$w" | cut -c1-6)" use/summary.json && ok || bad "the curve scene did not use the best design's width $w"

# Reproducible by seed (a property: the same seed twice, another seed differs).
expect 0 "" -- run small.ini --out again
cmp -s small/history.csv again/history.csv && cmp -s small/population-final.csv again/population-final.csv && ok || bad "same seed, different search"
sed 's/seed = 3/seed = 4/' small.ini >other.ini
expect 0 "" -- run other.ini --out other
cmp -s small/history.csv other/history.csv && bad "another seed gave the same search" || ok

# Infeasible everywhere: no design reaches 50 % efficiency (quasi-static bound < 50 %, docs/model.md).
scene never 'mu = 10\nlambda = 10\ngenerations = 3\nmin_efficiency = 0.5\n'
expect 1 "never.ini: no feasible design in 40 evaluations" -- run never.ini --out never
grep -q '"feasible":[[:space:]]*false' never/summary.json && grep -q 'NOT feasible' never/best-design.ini && ok || bad "infeasible not reported in the files"

# A binding constraint: over the voltage alone the force term wants F = 10 N, about 6.8 kV for
# this design (F ~ V^2, 12.5 N at 7.6 kV); a 5 kV cap must move the optimum down onto the cap.
scene free 'parameters = voltage\nmu = 10\nlambda = 20\ngenerations = 40\n'
scene capped 'parameters = voltage\nmu = 10\nlambda = 20\ngenerations = 40\nmax_voltage = 5k\n'
expect 0 "" -- run free.ini --out free
expect 0 "" -- run capped.ini --out capped
vf=$(sed -n 's/^voltage = //p' free/best-design.ini)
vc=$(sed -n 's/^voltage = //p' capped/best-design.ini)
awk -v f="$vf" -v c="$vc" 'BEGIN { exit !(f > 6600 && f < 7000 && c <= 5000 && c > 4990) }' && ok || bad "voltage free $vf, capped $vc"

# The paper's 2-D verification (Fig. 3a) at the paper's scale: after 70 generations every parent
# has alpha0 within 0.70 +- 0.02 rad; thickness, which the geometry ignores, stays spread.
sed -e 's/^generations = .*/generations = 70/' -e "s|\.\./models|$src/models|" "$src/examples/optimize-verification-2d.ini" >fig3a.ini
expect 0 "" -- run fig3a.ini --out fig3a --quiet
awk -F, 'NR > 1 { if ($3 < 0.68 || $3 > 0.72) out++; if (NR == 2 || $4 < lo) lo = $4; if ($4 > hi) hi = $4 }
  END { exit !(out == 0 && hi - lo > 30e-6) }' fig3a/population-final.csv && ok || bad "Fig. 3a: the population did not gather at 0.70 +- 0.02 rad"

# The circuit tier: the best candidate of each batch through netlists/ideal-ramp.cir (its vmax set
# to the candidate's voltage). A peak-current limit only the circuit shows makes the final best,
# run through the circuit too, infeasible.
circuit() {
  printf '[scene]\nname = %s\nanalysis = optimize\n[fibre]\ndesign = %s/models/designs/paper-optimum.ini\n[drive]\nkind = netlist\nnetlist = %s/netlists/ideal-ramp.cir\n[load]\nforce = 1\nmass = 10m\n[output]\nplots = none\n[optimize]\nmu = 3\nlambda = 2\ngenerations = 1\ncircuit_top_k = 1\n%b' \
    "$1" "$src" "$src" "$2" >"$1.ini"
}
circuit circ 'circuit_voltage_param = vmax\n'
expect 0 "" -- run circ.ini --out circ
grep -q '"circuit_evaluations":[[:space:]]*2' circ/summary.json && ok || bad "circuit tier: 2 circuit runs expected"
awk -F, 'NR > 1 && $(NF-1) > 0.030 && $(NF-1) < 0.045 { n++ } END { exit !(n >= 1) }' circ/population-final.csv && ok || bad "circuit tier: 90 % stroke within the 40 ms ramp"
circuit capped 'circuit_voltage_param = vmax\ncircuit_final = on\nmax_peak_current = 1u\n'
expect 1 "capped.ini: no feasible design" -- run capped.ini --out capped-circ
grep -q '"peak_current":[[:space:]]*[1-9]' capped-circ/summary.json && ok || bad "circuit tier: the peak-current violation is not recorded"
[ -s capped-circ/best-circuit/fibre-X1.csv ] && grep -q '"charge"' capped-circ/best-circuit/summary.json && ok || bad "circuit_final: no full run of the best"
circuit novolt 'circuit_voltage_param = nosuch\n'
expect 2 "ideal-ramp.cir: no .param nosuch" -- run novolt.ini --out novolt
circuit needparam ''
expect 2 "needparam.ini:[0-9]+: \[optimize\] voltage is searched and the driver or circuit tier is on" -- run needparam.ini
circuit levels 'parameters = width\nmax_peak_current = 1m\ndriver_levels = 5\n'
expect 2 "levels.ini:21: \[optimize\] driver_levels has no effect: voltage is not searched \(parameters = width\)" -- run levels.ini
circuit scale 'circuit_voltage_scale = 2\n'
expect 2 "scale.ini:19: \[optimize\] circuit_voltage_scale has no effect without circuit_voltage_param" -- run scale.ini
circuit tieroff2 'circuit_voltage_param = vmax\ndriver_tier = off\n'
expect 2 "tieroff2.ini:20: \[optimize\] driver_tier = off has no effect: no max_peak_current, max_peak_power or max_charge_time is given" -- run tieroff2.ini

# The driver tier's fit error: netlists/polarity-reversal.cir (its fibre carries a drift branch, its
# supply a reservoir the loads drain) is far from a source behind a resistance and a limit, which
# the run says on standard error (one line, also with --quiet) and in summary.json; the run goes on.
printf '[scene]\nname = fit\nanalysis = optimize\n[fibre]\ndesign = %s/models/designs/paper-optimum.ini\n[drive]\nkind = netlist\nnetlist = %s/netlists/polarity-reversal.cir\n[output]\nplots = none\n[optimize]\nparameters = width\nmu = 2\nlambda = 2\ngenerations = 1\ndriver_tier = on\n' \
  "$src" "$src" >fit.ini
expect 0 "^haselsim: warning: .*polarity-reversal.cir: the driver tier's reduced model of the netlist misses its voltage by 0\.[0-9]+ of the level \(7600 V; more than 0\.05\)" -- run fit.ini --out fit --quiet
grep -q '"fit_warning":[[:space:]]*true' fit/summary.json && ok || bad "driver tier: fit_warning not in summary.json"
# The ideal ramp's reduced model is exact: no warning (the capped search above ran the driver tier).
grep -q '"fit_warning":[[:space:]]*false' capped-circ/summary.json && ok || bad "driver tier: ideal ramp flagged"

echo "cli optimize: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
