#!/usr/bin/env bash
# SPICE conventions of a netlist drive through the CLI (docs/netlists.md, "What haselsim reads"):
# `.tran` sets the run's length and step cap, `.meas` results reach summary.json (checked against
# the closed form of an RC charge), `[drive] parameters` finds .param cards in includes and .lib
# sections and honours `*@range`, keys that have no effect with the drive are refused, `[output]
# raw` and `csv_interval`, `.probe` refused, a sweep over a netlist parameter (charge time and energies against the
# closed forms of a capacitor charged through a resistor), and the progress line on a terminal.
# Usage: test_conventions.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"
cli_workdir "$@"

mkdir -p lib
# An RC branch (the closed form) beside a fibre on its own source. Parameters sit in an include and
# in a .lib section, as in a vendor library.
cat >rc.cir <<'EOF'
* RC charge beside a fibre
.include hasel_fibre_standin.lib
.include lib/params.lib
.lib lib/models.lib typ
V1 a 0 PWL(0 0 1n 10)
R1 a b {rch}
C1 b 0 {cch}
Vf fs 0 PWL(0 0 1n 100)
Rf fs fp {rdis}
X1 fp 0 hasel_fibre
.tran 1u 5m 0 2u
.meas tran vb FIND v(b) AT=1m
.meas tran tau WHEN v(b)=6.321205588 CROSS=1
.measure tran late FIND v(b) AT=10m
.end
EOF
cat >lib/params.lib <<'EOF'
* parameters of the charge stage
*@range rch 1k 10meg
.param rch=1k
EOF
cat >lib/models.lib <<'EOF'
.lib typ
.param cch=1u rdis=1meg
.endl typ
.lib slow
.param cslow=2u
.endl slow
EOF
scene() { # scene NAME [DRIVE_LINES [TAIL_LINES]]: a netlist scene of rc.cir (lines with \n escapes)
  printf '[drive]\nkind = netlist\nnetlist = rc.cir\n%b[load]\nforce = 1\nmass = 10m\n[output]\nplots = none\n%b' \
    "${2:-}" "${3:-}" >"$1.ini"
}

# .meas: v(b) at 1 ms is 10 (1 - 1/e) for R C = 1 ms; it crosses that value at t = R C; the third
# is out of the run (5 ms) and gives null with one warning line.
scene meas
expect 0 "\.meas late gave no value" -- run meas.ini --out meas --quiet
vb=$(json_num vb meas/summary.json)
check "meas: vb = $vb, want 6.3212056 (10 (1 - 1/e))" near "$vb" 6.32120559 1e-5
check "meas: tau = $(json_num tau meas/summary.json), want 1e-3 (R C)" near "$(json_num tau meas/summary.json)" 1e-3 1e-4
check "meas: late is not null" grep -q '"late":[[:space:]]*null' meas/summary.json
expect 0 "\.meas late gave no value" -- run meas.ini --out meas
check "meas in the text summary" grep -q '\.meas vb *6\.3212' out.txt

# .meas over device currents (saved for them without savecurrents): R1's largest current is the
# step's 10 V over its 1 kohm, 10 mA. A misspelt device (its .save would stop ngspice's transient
# before it starts), a parameter ngspice does not answer for it and an "@" in an inline comment
# leave the run and the other measurements alone; the misspelt ones are null, as under
# savecurrents in the ngspice program.
sed -e 's/^\.measure tran late.*/.meas tran ir MAX @R1[i] $ peak @ the step\n.meas tran ix MAX @rx[i] ; typo@here\n.meas tran iq MAX @r1[ii]/' rc.cir >imeas.cir
sed 's/rc.cir/imeas.cir/' meas.ini >imeas.ini
"$bin" run imeas.ini --out imeas --quiet >out.txt 2>err.txt
st=$?
check "meas: imeas runs (status $st)" test "$st" -eq 0 -a -s imeas/summary.json
check "meas: one warning each for ix and iq" test "$(grep -c -E '\.meas (ix|iq) gave no value' err.txt)" -eq 2
check "meas: ir = $(json_num ir imeas/summary.json), want 0.01 (10 V / 1 kohm)" near "$(json_num ir imeas/summary.json)" 0.01 2e-3
check "meas: ix (no such device) is null" grep -q '"ix":[[:space:]]*null' imeas/summary.json
check "meas: iq (no such parameter) is null" grep -q '"iq":[[:space:]]*null' imeas/summary.json
check "meas: vb unaffected" near "$(json_num vb imeas/summary.json)" 6.32120559 1e-5
# The netlist's own savecurrents with a VDMOS (whose model answers fewer currents than savecurrents
# asks for) would crash libngspice at the first point: refused, naming the card.
cat >vdsc.cir <<'EOF2'
* a VDMOS under the netlist's own savecurrents
.include hasel_fibre_standin.lib
Vhv hv 0 PWL(0 0 0.5m 1k)
Rch hv fp 100k
Vg g 0 PULSE(0 10 1m 1u 1u 10 20)
M1 fp g 0 mhv
.model mhv vdmos vto=3 kp=2 rd=2 rs=0.1 cgdmax=50p cgdmin=5p
.options savecurrents
X1 fp 0 hasel_fibre
.tran 1u 2m
.end
EOF2
printf '[drive]\nkind = netlist\nnetlist = vdsc.cir\n[load]\nforce = 1\nmass = 10m\n[output]\nplots = none\n' >vdsc.ini
expect 2 "vdsc.cir:8: \.options savecurrents: m1's model answers fewer currents than savecurrents asks for" -- run vdsc.ini --out x
# A .probe card (ngspice's 0 V sources on nodes of its own, which the audit would miss) is refused
# with its file and line, before ngspice runs; so is one in an included file.
sed 's/^\.tran 1u 5m 0 2u/.probe i(R1)\n&/' rc.cir >probe.cir
sed 's/rc.cir/probe.cir/' meas.ini >probe.ini
expect 2 "probe.cir:11: \.probe is not supported in a co-simulation" -- run probe.ini --out x
printf '* probes\n.PROBE alli\n' >lib/probes.lib
sed 's|^\.include lib/params.lib|&\n.include lib/probes.lib|' rc.cir >probeinc.cir
sed 's/rc.cir/probeinc.cir/' meas.ini >probeinc.ini
expect 2 "probes.lib:2: \.probe is not supported in a co-simulation" -- run probeinc.ini --out x
# ngspice acts on a .probe in a .control block too (a trusted netlist runs it): refused the same way.
sed 's/^\.tran 1u 5m 0 2u/.control\n.probe alli\n.endc\n&/' rc.cir >ctlprobe.cir
sed 's/rc.cir/ctlprobe.cir/' meas.ini >ctlprobe.ini
expect 2 "ctlprobe.cir:12: \.probe is not supported in a co-simulation" -- run ctlprobe.ini --out x --trust-netlist

# A truncated .meas card (it would crash ngspice 39) is refused before ngspice sees it.
sed 's/^\.measure tran late.*/.meas tran late FIND v(b)/' rc.cir >trunc.cir
sed 's/rc.cir/trunc.cir/' meas.ini >trunc.ini
expect 2 "trunc.cir:14: \.meas late: FIND without AT= or WHEN" -- run trunc.ini --out x

# .tran: the run ends at tstop (5 ms) with steps no longer than tmax (2 us); the scene's t_end wins.
last=$(tail -1 meas/circuit.csv | cut -d, -f1)
check ".tran: the run ends at $last, want 0.005" near "$last" 0.005 1e-9
check ".tran: a step longer than tmax" awk -F, 'NR > 2 && $1 - t > 2e-6 * (1 + 1e-6) { exit 1 } { t = $1 }' meas/circuit.csv
scene tend '' '[solver]\nt_end = 2m\n'
expect 0 "\.meas late" -- run tend.ini --out tend --quiet
check "t_end wins over .tran" near "$(tail -1 tend/circuit.csv | cut -d, -f1)" 0.002 1e-9
grep -v '^\.tran' rc.cir >notran.cir
printf '[drive]\nkind = netlist\nnetlist = notran.cir\n' >notran.ini
expect 2 "notran.ini:3: \[drive\] netlist (\./)?notran.cir has no \.tran: give \[solver\] t_end" -- run notran.ini --out x
sed 's/^\.tran .*/.tran 1u 5m 1m/' rc.cir >tstart.cir
printf '[drive]\nkind = netlist\nnetlist = tstart.cir\n' >tstart.ini
expect 2 "tstart.cir:11: \.tran tstart = 0.001 s: haselsim needs every point from t = 0" -- run tstart.ini --out x
sed 's/^\.tran .*/.tran 1u {tend}/' rc.cir >texpr.cir
printf '[drive]\nkind = netlist\nnetlist = texpr.cir\n' >texpr.ini
expect 2 "texpr.cir:11: \.tran tstop .*give \[solver\] t_end" -- run texpr.ini --out x

# .tran uic carries over: C1 starts from its ic = 5 V instead of the operating point (0 V), so
# v(b) at 1 ms is 10 - 5/e.
sed -e 's/^\.tran .*/.tran 1u 5m 0 2u uic/' -e 's/^C1 b 0 {cch}/C1 b 0 {cch} ic=5/' rc.cir >uic.cir
sed 's/rc.cir/uic.cir/' meas.ini >uic.ini
expect 0 "\.meas late" -- run uic.ini --out uic --quiet
check "uic: vb = $(json_num vb uic/summary.json), want 8.1606028 (10 - 5/e)" near "$(json_num vb uic/summary.json)" 8.16060279 1e-5

# Parameters: found in the include (rch) and the selected .lib section; the override takes effect
# (v(b) at 1 ms = 10 (1 - exp(-1/2)) for R = 2k), within the declared range, once, and only for a
# .param the deck defines (cslow sits in a section the netlist does not select).
scene p2k 'parameters = rch=2k\n'
expect 0 "\.meas late" -- run p2k.ini --out p2k --quiet
check "override: vb = $(json_num vb p2k/summary.json), want 3.9346934" near "$(json_num vb p2k/summary.json)" 3.93469340 1e-5
for bad in 'rch=-100k' 'rch=1e9'; do
  sed "s/rch=2k/$bad/" p2k.ini >pbad.ini
  expect 2 "outside the range \[1000, 1e\+07\] the netlist declares \(.*lib/params.lib:2\)" -- run pbad.ini --out x
done
sed "s/rch=2k/rch=2k rch=3k/" p2k.ini >pbad.ini
expect 2 "\[drive\] parameters: 'rch' is given twice" -- run pbad.ini --out x
sed "s/rch=2k/cslow=1u/" p2k.ini >pbad.ini
expect 2 "no \.param cslow to override" -- run pbad.ini --out x

# Keys that have no effect with the drive are refused, naming where the value belongs.
scene k1 'ramp = 10m\n'
expect 2 "k1.ini:[0-9]+: \[drive\] ramp has no effect with \[drive\] kind = netlist: the netlist's sources set the timing" -- run k1.ini --out x
printf '[fibre]\nstray_capacitance = 1p\n[drive]\nkind = netlist\nnetlist = rc.cir\n' >k2.ini
expect 2 "k2.ini:2: \[fibre\] stray_capacitance has no effect with \[drive\] kind = netlist: put a capacitor" -- run k2.ini --out x
printf '[solver]\ncoupling_tol = 1m\n' >k3.ini
expect 2 "k3.ini:2: \[solver\] coupling_tol has no effect with \[drive\] kind = ideal" -- run k3.ini --out x
printf '[output]\nraw = off\n' >k4.ini
expect 2 "k4.ini:2: \[output\] raw has no effect with \[drive\] kind = ideal" -- run k4.ini --out x

# [output] raw and csv_interval.
check "raw by default" test -s meas/circuit.raw
scene raw '' 'raw = off\ncsv_interval = 100u\n'
expect 0 "\.meas late" -- run raw.ini --out raw --quiet
check "raw = off wrote circuit.raw" test ! -e raw/circuit.raw
check "csv_interval: rows closer than 100 us" awk -F, 'NR > 2 && $1 - t < 1e-4 * (1 - 1e-9) && $1 < 0.005 { exit 1 } NR > 1 { t = $1 }' raw/circuit.csv
rows=$(($(wc -l <raw/circuit.csv) - 1))
check "csv_interval: $rows rows, want 51 or 52" test "$rows" -ge 51 -a "$rows" -le 52
check "csv_interval: fibre CSV not thinned" test "$(($(wc -l <raw/fibre-X1.csv) - 1))" -le 52

# A sweep of the fibre's charge resistor: the fibre stays at rest under its 1 N load at 100 V, so it
# is a capacitor C0 (the quasi-static model's capacitance at rest) charged from a step through R:
# 90 % at R C0 ln 10, supply C0 V^2, half of it lost in R.
c0=$("$bin" curve --points 2 | awk -F, 'NR == 2 { print $5 }')
printf '* a fibre charged from a step\n.include hasel_fibre_standin.lib\n.param rdis=1meg\nVf fs 0 PWL(0 0 1n 100)\nRf fs fp {rdis}\nX1 fp 0 hasel_fibre\n.tran 1u 1m\n.end\n' >fibre.cir
printf '[scene]\nanalysis = sweep\n[drive]\nkind = netlist\nnetlist = fibre.cir\n[sweep]\nparameter = netlist:rdis\nvalues = 1meg, 2meg\n[load]\nforce = 1\nmass = 10m\n[solver]\nt_end = 1m\n[output]\nplots = png\n' >sweep.ini
expect 0 "" -- run sweep.ini --out sweep --quiet
check "sweep: header" grep -q '^netlist_rdis,stroke,supply_J,driver_losses_J,fibre_losses_J,min_margin_film,min_margin_liquid,min_margin_air,charge_time_s' sweep/sweep.csv
check "sweep: figure" test -s sweep/sweep.png
for k in 2 3; do
  row=$(sed -n "${k}p" sweep/sweep.csv)
  r=$(echo "$row" | cut -d, -f1)
  t90=$(awk -v r="$r" -v c="$c0" 'BEGIN { print r * c * log(10) }')
  check "sweep: charge time $(echo "$row" | cut -d, -f9) at R = $r, want $t90" near "$(echo "$row" | cut -d, -f9)" "$t90" 0.01
  check "sweep: supply at R = $r" near "$(echo "$row" | cut -d, -f3)" "$(awk -v c="$c0" 'BEGIN { print c * 100 * 100 }')" 0.01
  check "sweep: driver losses at R = $r" near "$(echo "$row" | cut -d, -f4)" "$(awk -v c="$c0" 'BEGIN { print c * 100 * 100 / 2 }')" 0.01
done
sed 's/netlist:rdis/load_force/' sweep.ini >sbad.ini
expect 2 "\[sweep\] parameter = load_force with \[drive\] kind = netlist" -- run sbad.ini --out x
sed 's/netlist:rdis/netlist:r-dis/' sweep.ini >sbad.ini
expect 2 "NAME in netlist:NAME is a \.param name" -- run sbad.ini --out x

# Progress: on a terminal for a run of more than a second, never when piped or with --quiet.
scene slow '' '[solver]\nmax_step = 0.05u\n'
script -qec "$bin run slow.ini --out slow" /dev/null >tty.txt 2>&1
check "no progress line on a terminal" grep -q 'circuit [0-9.]* / 5 ms' tty.txt
script -qec "$bin run slow.ini --out slow --quiet" /dev/null >tty.txt 2>&1
check "a progress line with --quiet" bash -c '! grep -q "circuit [0-9.]* / 5 ms" tty.txt'
"$bin" run slow.ini --out slow >/dev/null 2>piped.txt
check "a progress line when piped" bash -c '! grep -q "circuit [0-9.]* /" piped.txt'

echo "conventions: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
