#!/usr/bin/env bash
# CLI contract of `haselsim curve` and `haselsim run`: each class of bad input gives a one-line
# message naming the value at fault and exit status 2, a failed simulation exit status 1; a good run
# prints the documented header and N rows; failed runs leave no result file behind; netlists with
# control blocks or outside includes are refused; an output folder holds one run.
# Usage: test_cli.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"
cli_workdir "$@"

expect 2 "unknown option '--frobnicate'" -- curve --frobnicate
expect 2 "unknown command 'curvy'" -- curvy
expect 2 "thickness = 'abc': not a number" -- curve --thickness abc
expect 2 "thickness = '-20u': must be >= 1e-07 and <= 0.01" -- curve --thickness -20u
expect 2 "thickness = '0': must be >= 1e-07" -- curve --thickness 0
expect 2 "alpha0 = '1.6': must be > 0 and <= 1.5708" -- curve --alpha0 1.6
expect 2 "alpha0 = '0': must be > 0" -- curve --alpha0 0
expect 2 "alpha0 = 1.5708 rad: must lie in \(0, pi/2\)" -- curve --alpha0 1.5707963267948966
expect 2 "alpha0 = 0.001 rad with thickness = 2e-05 m: the films open too slowly" -- curve --alpha0 1m
expect 2 "voltage = '1e300': must be >= 0 and <= 1e\+06" -- curve --voltage 1e300
expect 1 "/nonexistent/x.png: cannot create: No such file or directory" -- curve --plot /nonexistent/x.png --output never2.csv
[ ! -e never2.csv ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a result file after a failed plot"; }
expect 2 "electrode_length = 0.03 m: must not exceed pouch_length" -- curve --electrode-length 30m
expect 2 "voltage = 'nan': not a" -- curve --voltage nan
expect 2 "width = 'inf': not a" -- curve --width inf
expect 2 "'M' is milli" -- curve --voltage 7.6M
expect 2 "option '--points' needs a value" -- curve --points
expect 2 "--points '1': expected a whole number" -- curve --points 1
expect 2 "--points '10x'" -- curve --points 10x
expect 2 "--capacitance 'magic'" -- curve --capacitance magic
expect 2 "--format 'xml'" -- curve --format xml
expect 2 "unexpected argument 'extra'" -- curve extra
expect 2 "nowhere.ini: cannot open" -- curve --design nowhere.ini
expect 2 "must end in .png or .svg" -- curve --plot figure.jpg
printf '[design]\nname = x\nwidth = wide\n' >bad.ini
expect 2 "bad.ini:3: \[design\] width = 'wide': not a number" -- curve --design bad.ini

# Good runs.
expect 0 "" -- curve --points 5
if [ "$(head -1 out.txt)" = "alpha_rad,zipped_length_m,strain,force_N,capacitance_F,force_kellaris_N,actuator_length_m,dcapacitance_dalpha_F_rad" ] \
   && [ "$(wc -l <out.txt)" -eq 6 ] && ! grep -q -i -E 'nan|inf' out.txt; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: CSV header or row count"; cat out.txt
fi
expect 0 "" -- curve --design "$src/models/designs/paper-validation.ini" --format json --points 3 --capacitance parallel-plate
if grep -q '"max_strain"' out.txt && grep -q '"capacitance_model":[[:space:]]*"parallel-plate"' out.txt; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: JSON summary"; head -20 out.txt
fi
expect 0 "" -- --help
expect 0 "" -- curve --help
grep -q -- "--electrode-length" out.txt && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: curve --help"; }

# --output writes atomically; a failing plot leaves no result file.
expect 0 "" -- curve --output result.csv --points 4 --quiet
[ -s result.csv ] && [ ! -s out.txt ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --output"; }
expect 2 "must end in" -- curve --output never.csv --plot bad.gif
[ ! -e never.csv ] && ! ls ./*.tmp.* >/dev/null 2>&1 && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: partial file left"; }

# haselsim run: scene errors give exit 2 with file:line; a curve scene runs no integrator.
expect 2 "expected exactly one scene file" -- run
expect 2 "nowhere.ini: cannot open" -- run nowhere.ini
printf '[scene]\nanalysis = transient\n[load]\nmass = heavy\n' >bad-scene.ini
expect 2 "bad-scene.ini:4: \[load\] mass = 'heavy': not a number" -- run bad-scene.ini
printf '[scene]\nanalysis = transient\n[effects]\ninertia = off\nviscous = off\n' >still.ini
expect 2 "transient needs inertia or a dissipative effect" -- run still.ini
printf '[scene]\nanalysis = transient\n[drive]\nkind = netlist\nnetlist = x.cir\n' >netlist.ini
expect 2 "x.cir: cannot open" -- run netlist.ini
printf '[scene]\nname = qs\nanalysis = curve\n[fibre]\ndesign = %s/models/designs/paper-optimum.ini\n[output]\nplots = none\n' "$src" >qs.ini
expect 0 "" -- run qs.ini --out qs-out --quiet
[ -s qs-out/curve.csv ] && [ -s qs-out/summary.json ] && [ ! -e qs-out/timeseries.csv ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: curve scene outputs"; }
grep -q '"analysis":[[:space:]]*"curve"' qs-out/summary.json && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: curve summary"; }
printf '[scene]\nname = tr\nanalysis = transient\n[drive]\nramp = 5m\nhold = 5m\nfall = 5m\n[load]\nforce = 1\nmass = 10m\n[output]\nplots = none\n' >tr.ini
expect 0 "" -- run tr.ini --out tr-out --json
for key in scene analysis drive effects fibres instance count margins max_strain final_strain peak_current_A supply_J stored_J mechanical_J kinetic_J losses_J balance_error_rel steps rhs_evals rejected wall_s; do
  grep -q "\"$key\"" out.txt && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: summary lacks $key"; }
done
[ "$(head -1 tr-out/timeseries.csv | cut -d, -f1-8)" = "time_s,voltage_V,charge_C,current_A,alpha_rad,strain,velocity_m_s,force_N" ] \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: timeseries header"; head -1 tr-out/timeseries.csv; }

# Severity: exit 0 whatever the verdicts, severity.json and severity.md; muscle: its files.
printf '[scene]\nname = sev\nanalysis = severity\n[load]\nforce = 50\nmass = 10m\n[output]\nplots = none\n' >sev.ini
expect 0 "" -- run sev.ini --out sev-out --quiet
[ -s sev-out/severity.json ] && [ -s sev-out/severity.md ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: severity outputs"; }
grep -q '"status":[[:space:]]*"fail"' sev-out/severity.json && grep -q '| geometry: cannot activate or cannot carry the load | fail | 3 (full) |' sev-out/severity.md \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: severity verdicts"; }
printf '[scene]\nname = mus\nanalysis = muscle\n[muscle]\nfibres = 4\npouches = 2\nthickness_spread = 0.05\n[output]\nplots = none\n' >mus.ini
expect 0 "" -- run mus.ini --out mus-out --json
[ "$(wc -l <mus-out/fibres.csv)" -eq 5 ] && [ "$(head -1 mus-out/force_length.csv)" = "strain,displacement_m,force_N,nominal_force_N,human_force_N" ] \
  && grep -q '"frechet"' out.txt && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: muscle outputs"; }
printf '[scene]\nanalysis = transient\n[severity]\nsafety_factor = 2\n' >sev-bad.ini
expect 2 "sev-bad.ini:4: \[severity\] safety_factor is given but \[scene\] analysis = transient" -- run sev-bad.ini
printf '[scene]\nanalysis = muscle\n[muscle]\nfibres = 0\n' >mus-bad.ini
expect 2 "mus-bad.ini:4: \[muscle\] fibres = '0'" -- run mus-bad.ini

# Netlist drives: each class of ngspice failure gives one line and the right status (2: the
# netlist is at fault; 1: the run failed). The stand-in is copied beside the test netlists.
cp "$src/netlists/hasel_fibre_standin.lib" .
fibre_netlist() { # name, extra lines
  printf '* %s\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 1m 1k)\nRs drv fp 100k\nX1 fp 0 hasel_fibre\n%b.tran 10u 2m\n.end\n' "$1" "$2" >"$1.cir"
  printf '[scene]\nname = %s\n[drive]\nkind = netlist\nnetlist = %s.cir\n%b[load]\nmass = 10m\n[solver]\nt_end = 2m\n[output]\nplots = none\n' "$1" "$1" "${3:-}" >"$1.ini"
}
fibre_netlist good ''
expect 0 "" -- run good.ini --out good-out --quiet
[ -s good-out/circuit.raw ] && [ -s good-out/circuit.csv ] && grep -q '"tellegen_rel"' good-out/summary.json \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: netlist run outputs"; }
fibre_netlist syntax 'frobnicate 1 2\n'
expect 2 "ngspice: .*frobnicate" -- run syntax.ini --out syntax-out
fibre_netlist nomodel 'D1 fp 0 nosuchmodel\n'
expect 2 "ngspice: .*could not find a valid modelname" -- run nomodel.ini --out nomodel-out
fibre_netlist noinclude '.include /nonexistent/haselsim-test.lib\n'
expect 2 "noinclude.cir:6: .include '/nonexistent/haselsim-test.lib': no such file to check" -- run noinclude.ini --out noinclude-out
expect 2 "ngspice: Could not find include file /nonexistent/haselsim-test.lib" -- run noinclude.ini --out noinclude-out --trust-netlist
fibre_netlist blowup 'Cx fp 0 1n\nRneg fp 0 -1\n'
expect 1 "Timestep too small|ran away|runs away" -- run blowup.ini --out blowup-out
[ ! -e blowup-out/summary.json ] && [ ! -e blowup-out/circuit.raw ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a failed netlist run left results"; }
fibre_netlist control '.control\nrun\n.endc\n'
expect 2 "control.cir:6: .control block: ngspice runs its commands while loading" -- run control.ini --out control-out
printf '* no fibre\nV1 a 0 1\nR1 a 0 1k\n.tran 10u 1m\n.end\n' >nofibre.cir
printf '[scene]\n[drive]\nkind = netlist\nnetlist = nofibre.cir\n' >nofibre.ini
expect 2 "nofibre.cir: no fibre" -- run nofibre.ini --out nofibre-out
fibre_netlist typo '' 'parameters = vmaxx=8k\n'
expect 2 "typo.cir: no .param vmaxx to override" -- run typo.ini --out typo-out
fibre_netlist expr '' 'parameters = vmax={2*4k}\n'
expect 2 "expr.ini:6: \[drive\] parameters" -- run expr.ini --out expr-out
fibre_netlist leak '' '[effects]\nleakage = on\n'
expect 2 "\[effects\] leakage: with a netlist drive" -- run leak.ini --out leak-out
# Last: an undefined {parameter} is fatal inside ngspice 39 (it asks to be unloaded); the process
# reports it and exits cleanly.
fibre_netlist fatal 'Rx fp 0 {nosuchparam}\n'
expect 2 "Undefined parameter \[nosuchparam\]" -- run fatal.ini --out fatal-out

# Numbers in every input file kind and option: NaN, infinities, negative and absurd values are
# refused with exit 2, naming the file:line and key (or the option) and the value.
# scene_number SECTION KEY VALUE MESSAGE: a scene with that one key is refused, naming line 4.
scene_number() {
  printf '[scene]\nanalysis = transient\n[%s]\n%s = %s\n' "$1" "$2" "$3" >num.ini
  expect 2 "num.ini:4: \[$1\] $2 = $4" -- run num.ini
}
scene_number drive hold 1e308 "'1e308': must be >= 0 and <= 100000"
scene_number load force nan "'nan': not a"
scene_number load mass -1 "'-1': must be >= 0"
scene_number solver t_end inf "'inf': not a"
scene_number drive ramp 1e-300 "1e-300 s: must be 0 \(a step\) or at least 1e-12 s"
scene_number fibre count 1e3 "'1e3': a count is written in plain digits \(1000\)"
scene_number fibre count 2.5 "'2.5': not a whole number"
scene_number effects leakage_resistance 0 "'0': must be >= 1"
printf '[design]\nname = d\npouch_length = 20m\nelectrode_length = 10m\nwidth = 80m\nthickness = inf\nalpha0 = 0.4\nvoltage = 7.6k\nfilm = %s/models/materials/bopp.ini\nliquid = %s/models/materials/fr3.ini\n' "$src" "$src" >d1.ini
expect 2 "d1.ini:6: \[design\] thickness = 'inf': not a" -- curve --design d1.ini
sed 's/thickness = inf/thickness = 20u/; s/voltage = 7.6k/voltage = -7.6k/' d1.ini >d2.ini
expect 2 "d2.ini:8: \[design\] voltage = '-7.6k': must be >= 0" -- curve --design d2.ini
sed 's/^density = .*/density = nan/' "$src/models/materials/bopp.ini" >m1.ini
sed 's/thickness = inf/thickness = 20u/; s|^film = .*|film = m1.ini|' d1.ini >d3.ini
expect 2 "d3.ini: \[design\] film: (\./)?m1.ini:[0-9]+: \[material\] density = 'nan': not a" -- curve --design d3.ini
expect 2 "width = '1e300': must be > 0 and <= 10" -- curve --width 1e300
mkfifo design.fifo
expect 2 "design.fifo: not a regular file" -- curve --design design.fifo

# Exit status 1: a genuine simulation failure (a driver that runs away: ngspice's timestep
# collapses), with no result left in the output folder.
printf '* runaway: a current source that grows with the voltage it makes\nB1 0 p I=1e-6*exp(v(p)/100)\nX1 p 0 hasel_fibre\n.tran 1u 1m\n.end\n' >runaway.cir
printf '[scene]\nanalysis = transient\n[drive]\nkind = netlist\nnetlist = runaway.cir\n[load]\nforce = 1\n[solver]\nt_end = 1m\n' >runaway.ini
expect 1 "ngspice: .*Timestep too small" -- run runaway.ini --out runaway-out
[ -z "$(ls runaway-out)" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: results left by a failed run: $(ls runaway-out)"; }

# Netlists are code: a .control block or an include outside the scene's folder and netlists/ is
# refused (exit 2, file:line of the card) unless --trust-netlist.
printf '* ramp\n.include %s/netlists/hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 1m 1k)\nRs drv fp 100k\nX1 fp 0 hasel_fibre\n.tran 10u 1m\n.control\necho trusted\n.endc\n.end\n' "$src" >ctl.cir
printf '[scene]\nanalysis = transient\n[drive]\nkind = netlist\nnetlist = ctl.cir\n[load]\nforce = 1\n[solver]\nt_end = 1m\n[output]\nplots = none\n' >ctl.ini
expect 0 "" -- run qs.ini --out ctl-out --quiet
expect 2 "ctl.cir:7: .control block: .*--trust-netlist" -- run ctl.ini --out ctl-out
[ -s ctl-out/curve.csv ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused netlist cleared the folder"; }
expect 0 "" -- run ctl.ini --out ctl-out --quiet --trust-netlist
[ -s ctl-out/summary.json ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --trust-netlist run"; }
sed 's|^.control$|.include /etc/hostname|; /^echo trusted$/d; /^.endc$/d' ctl.cir >inc.cir
sed 's/ctl.cir/inc.cir/' ctl.ini >inc.ini
expect 2 "inc.cir:7: .include '/etc/hostname' is outside the allowed folders" -- run inc.ini --out inc-out

# The output folder holds one run: a new run replaces its predecessor's files (none is left
# over), and a folder with files haselsim did not write is refused unless --force.
expect 0 "" -- run tr.ini --out same --quiet
expect 0 "" -- run qs.ini --out same --quiet
[ -s same/curve.csv ] && [ ! -e same/timeseries.csv ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: stale results mixed in: $(ls same)"; }
echo partial >same/curve.csv.tmp.Ab12Cd # what an interrupted write leaves: cleared, not foreign
expect 0 "" -- run qs.ini --out same --quiet
[ ! -e same/curve.csv.tmp.Ab12Cd ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: leftover temporary kept"; }
expect 0 "" -- run qs.ini --out foreign --quiet
echo mine >foreign/notes.txt
expect 2 "output folder 'foreign' holds 'notes.txt', which no earlier haselsim run there wrote" -- run qs.ini --out foreign
[ -s foreign/curve.csv ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused run removed results"; }
printf '[scene]\nanalysis = transient\n[drive]\nseries_resistance = 1\n' >rc.ini # an RC the books cannot close
expect 2 "rc.ini: \[drive\] series_resistance = 1 ohm gives RC" -- run rc.ini --out foreign
[ -s foreign/curve.csv ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused model removed results"; }
expect 0 "" -- run qs.ini --out foreign --quiet --force
[ -s foreign/curve.csv ] && [ -s foreign/notes.txt ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --force"; }

# An accuracy sweep from a scene: each run against the tight reference (rtol 1e-11); the error
# must fall with rtol (the reference is an independent, tighter integration of the same system).
printf '[scene]\nname = acc\nanalysis = sweep\n[drive]\nramp = 5m\nhold = 5m\nfall = 5m\n[load]\nforce = 1\nmass = 10m\n[sweep]\nparameter = rtol\nvalues = 1e-4, 1e-8\nrecord = accuracy\n[output]\nplots = none\n' >acc.ini
expect 0 "" -- run acc.ini --out acc-out --quiet
awk -F, 'NR == 2 { e1 = $14 } NR == 3 { e2 = $14 } END { exit !(e1 > 10 * e2 && e2 < 1e-6 && e2 > 0) }' acc-out/sweep.csv \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: accuracy sweep errors"; cat acc-out/sweep.csv; }
printf '[scene]\nanalysis = sweep\n[sweep]\nparameter = mass\nvalues = 1m\nrecord = accuracy\n' >acc-bad.ini
expect 2 "acc-bad.ini:6: \[sweep\] record = accuracy needs parameter = rtol or max_step" -- run acc-bad.ini

# [drive] waveform: each waveform's keys only, the points and CSV files checked with file:line.
printf '[drive]\nwaveform = sine\nfrequency = 10\namplitude = 1k\nduty = 0.2\n' >wave-duty.ini
expect 2 "wave-duty.ini:5: \[drive\] duty is for waveform = square \(this scene's waveform is sine\)" -- run wave-duty.ini
printf '[drive]\nwaveform = square\nfrequency = 10\namplitude = 1k\nramp = 5m\n' >wave-ramp.ini
expect 2 "wave-ramp.ini:5: \[drive\] ramp is for waveform = ramp" -- run wave-ramp.ini
printf '[drive]\nfrequency = 10\n' >wave-default.ini
expect 2 "wave-default.ini:2: \[drive\] frequency is for waveform = sine or square \(this scene's waveform is ramp\)" -- run wave-default.ini
printf '[drive]\nwaveform = sine\namplitude = 1k\n' >wave-nofreq.ini
expect 2 "wave-nofreq.ini:2: \[drive\] waveform = sine needs \[drive\] frequency" -- run wave-nofreq.ini
printf '[drive]\nwaveform = pwl\npoints = 0:0, 10m:1k, 5m:0\n' >wave-pwl.ini
expect 2 "wave-pwl.ini:3: \[drive\] points: point 3: time 0.005 s is before the previous point's 0.01 s" -- run wave-pwl.ini
printf '[drive]\nwaveform = pwl\npoints = 0:0, 10m\n' >wave-pair.ini
expect 2 "wave-pair.ini:3: \[drive\] points: pair 2 '10m' is not time:voltage" -- run wave-pair.ini
printf 'time_s,voltage_V\n0,0\n0.01,1000\n# a comment\n0.02,abc\n' >bad-wave.csv
printf '[drive]\nwaveform = file\nfile = bad-wave.csv\n' >wave-file.ini
expect 2 "wave-file.ini:3: \[drive\] file: .*bad-wave.csv:5: '0.02,abc' is not two finite numbers" -- run wave-file.ini
printf '0,0\n0.02,1000\n0.01,0\n' >back-wave.csv
printf '[drive]\nwaveform = file\nfile = back-wave.csv\n' >wave-back.ini
expect 2 "wave-back.ini:3: \[drive\] file: .*back-wave.csv:3: point 3: time 0.01 s is before" -- run wave-back.ini
printf '[drive]\nwaveform = file\nfile = missing-wave.csv\n' >wave-missing.ini
expect 2 "wave-missing.ini:3: \[drive\] file: .*missing-wave.csv: No such file" -- run wave-missing.ini
printf '[scene]\nanalysis = sweep\n[drive]\nwaveform = sine\nfrequency = 1\namplitude = 1k\n[sweep]\nparameter = mass\nvalues = 1m\n' >wave-sweep.ini
expect 2 "wave-sweep.ini:4: \[drive\] waveform = sine is for analysis = transient \(this is sweep\)" -- run wave-sweep.ini
# analysis = frequency_response: a sine about a nonzero offset, its frequencies from its own section.
printf '[scene]\nanalysis = frequency_response\n[drive]\noffset = 6k\namplitude = 60\nfrequency = 5\n[frequency_response]\nfrequencies = 1, 2\n' >fr-freq.ini
expect 2 "fr-freq.ini:6: \[drive\] frequency: analysis = frequency_response sets it" -- run fr-freq.ini
printf '[scene]\nanalysis = frequency_response\n[drive]\namplitude = 60\n[frequency_response]\nfrequencies = 1, 2\n' >fr-offset.ini
expect 2 "fr-offset.ini:2: \[drive\] waveform = sine needs \[drive\] offset" -- run fr-offset.ini
printf '[scene]\nanalysis = frequency_response\n[drive]\noffset = 6k\namplitude = 60\n[frequency_response]\nfrequencies = 2, 1\n' >fr-order.ini
expect 2 "fr-order.ini:7: \[frequency_response\] frequency 2 = 1 Hz: the frequencies must increase" -- run fr-order.ini
printf '[scene]\nanalysis = frequency_response\n[drive]\noffset = 6k\namplitude = 60\n[frequency_response]\nfrequencies = 1\n[solver]\nt_end = 1\n' >fr-tend.ini
expect 2 "fr-tend.ini:9: \[solver\] t_end: a frequency response runs each frequency until it is steady" -- run fr-tend.ini
printf '[scene]\nanalysis = transient\n[frequency_response]\nfrequencies = 1, 2\n' >fr-owner.ini
expect 2 "fr-owner.ini:4: \[frequency_response\] frequencies is given but \[scene\] analysis = transient" -- run fr-owner.ini
printf '[scene]\nanalysis = frequency_response\n[drive]\noffset = 6k\namplitude = 60\n[frequency_response]\nfrequencies = 1, 2\n' >fr-stop.ini
expect 2 "the operating point at 6000 V is on the end stop" -- run fr-stop.ini --out fr-stop-out
# An effect with states of its own (the lens's modes) is the linearisation's to refuse, at its key's line.
printf '[scene]\nanalysis = frequency_response\n[drive]\noffset = 4k\namplitude = 60\n[load]\nforce = 2\nmass = 50m\n[frequency_response]\nfrequencies = 1, 2\n[effects]\ninertia = on\nlens_modes = on\n' >fr-lens.ini
expect 2 "fr-lens.ini:13: \[effects\] lens_modes adds 6 states that the frequency response's linearisation does not carry" -- run fr-lens.ini --out fr-lens-out

echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
