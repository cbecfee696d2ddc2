#!/usr/bin/env bash
# Output-folder faults of `haselsim run` (docs/cli.md, docs/robustness.md): two runs into one
# folder at once, SIGINT / SIGTERM / SIGXFSZ in the middle of a run, a link planted where the run
# writes, a manifest that names a user's file, a listed file changed since. After each, the folder
# holds the previous complete set or the new one (checked against the manifest by sha256sum's
# independent reading of the files: the listed sizes and names), never a temporary, and a user's
# file is never deleted or written through.
# Usage: test_outdir.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"
long_pid=
cleanup='[ -n "${long_pid:-}" ] && kill "$long_pid" 2>/dev/null'
cli_workdir "$@"

printf '[scene]\nname = qs\nanalysis = curve\n[output]\nplots = none\n' >qs.ini
printf '[scene]\nname = tr\nanalysis = transient\n[drive]\nramp = 5m\nhold = 5m\nfall = 5m\n[load]\nforce = 1\nmass = 10m\n[output]\nplots = none\n' >tr.ini
# An ideal transient that runs for minutes (a 20 us step limit over 60 s): stopped by the tests.
printf '[scene]\nname = long\nanalysis = transient\n[drive]\nramp = 5m\nhold = 5m\nfall = 5m\n[load]\nforce = 1\nmass = 10m\n[solver]\nt_end = 60\nmax_step = 20u\n[output]\nplots = none\n' >long.ini

# The folder holds exactly the files its manifest lists, each of the listed size, and nothing
# else of haselsim's (no staging folder, no temporary).
complete() {
  local dir=$1 names listed
  [ -f "$dir/.haselsim-run" ] || { echo "no manifest in $dir"; return 1; }
  [ ! -e "$dir/.haselsim-new" ] || { echo "staging folder left in $dir"; return 1; }
  ! ls -A "$dir" | grep -q '\.tmp' || { echo "temporary left in $dir: $(ls -A "$dir")"; return 1; }
  listed=$(awk '$1 == "f" { print $4 }' "$dir/.haselsim-run" | sort)
  while read -r kind _hash size name; do
    [ "$kind" = f ] || continue
    [ "$(stat -c %s "$dir/$name" 2>/dev/null)" = "$size" ] || { echo "$dir/$name: not the listed size $size"; return 1; }
  done <"$dir/.haselsim-run"
  names=$(ls "$dir" | sort)
  [ "$names" = "$listed" ] || { echo "$dir holds '$names', manifest lists '$listed'"; return 1; }
}

# Starts the long run into $1 in the background (long_pid) and waits until it has opened the
# folder (its staging folder is there).
start_long() {
  "$bin" run long.ini --out "$1" --quiet >long.out 2>long.err &
  long_pid=$!
  for _ in $(seq 1 200); do
    [ -d "$1/.haselsim-new" ] && return 0
    sleep 0.05
  done
  echo "the long run did not start"
  return 1
}

# A signal in the middle of a run: the status 128 + signal, one line, the previous set intact.
stopped_by() {
  local sig=$1 status=$2 dir=$3 before
  expect 0 "" -- run qs.ini --out "$dir" --quiet
  before=$(sha256sum "$dir"/* | sort)
  start_long "$dir" || { bad "$sig: start"; return; }
  sleep 0.3
  kill -s "$sig" "$long_pid"
  wait "$long_pid"
  local got=$?
  long_pid=
  if [ "$got" -eq "$status" ] && [ "$(wc -l <long.err)" -eq 1 ] && grep -q "stopped by SIG$sig" long.err; then ok
  else bad "$sig: status $got (want $status), stderr: $(cat long.err)"; fi
  complete "$dir" && [ "$(sha256sum "$dir"/* | sort)" = "$before" ] && ok || bad "$sig: the previous set is not intact"
}

# Two runs at once: the second is refused at once, the first goes on and writes its set.
expect 0 "" -- run qs.ini --out both --quiet
start_long both || bad "concurrent: start"
expect 2 "output folder 'both' is in use by another haselsim run" -- run qs.ini --out both
expect 2 "output folder 'both' is in use" -- run qs.ini --out both --force
kill -INT "$long_pid"; wait "$long_pid"; long_pid=
complete both && ok || bad "concurrent: the first run's folder"
expect 0 "" -- run qs.ini --out both --quiet # the lock went with the first run

stopped_by INT 130 int
stopped_by TERM 143 term

# SIGXFSZ: a file size limit (ulimit -f, 1 KiB blocks) below timeseries.csv (about 190 kB).
expect 0 "" -- run qs.ini --out xfsz --quiet
before=$(sha256sum xfsz/* | sort)
(ulimit -f 64; exec "$bin" run tr.ini --out xfsz --quiet) >xfsz.out 2>xfsz.err
got=$?
[ "$got" -eq 153 ] && [ "$(wc -l <xfsz.err)" -eq 1 ] && grep -q "stopped by SIGXFSZ" xfsz.err && ok ||
  bad "SIGXFSZ: status $got (want 153), stderr: $(cat xfsz.err)"
complete xfsz && [ "$(sha256sum xfsz/* | sort)" = "$before" ] && ok || bad "SIGXFSZ: the previous set is not intact"

# A run that completes replaces the set whole: nothing of the previous analysis is left.
expect 0 "" -- run tr.ini --out xfsz --quiet
complete xfsz && [ -s xfsz/timeseries.csv ] && [ ! -e xfsz/curve.csv ] && ok || bad "replacement: $(ls -A xfsz)"

# A manifest that names a user's file: refused without --force (the file is foreign), and with
# --force the file stays as it was (old manifest format, bare names, and a wrong hash alike).
mkdir -p forged
echo "my notes" >forged/notes.txt
printf '# haselsim\nnotes.txt\n' >forged/.haselsim-run
expect 2 "output folder 'forged' holds 'notes.txt', which no earlier haselsim run there wrote" -- run qs.ini --out forged
expect 0 "" -- run qs.ini --out forged --quiet --force
[ "$(cat forged/notes.txt)" = "my notes" ] && ok || bad "forged manifest: notes.txt deleted or changed"
printf '# haselsim\nf 0123456789abcdef 9 notes.txt\n' >forged/.haselsim-run
expect 0 "" -- run qs.ini --out forged --quiet --force
[ "$(cat forged/notes.txt)" = "my notes" ] && ok || bad "forged hash: notes.txt deleted or changed"

# A result file changed since its run is no longer that run's: kept, and refused without --force.
expect 0 "" -- run tr.ini --out edited --quiet
echo "my edit" >>edited/timeseries.csv
expect 2 "output folder 'edited' holds 'timeseries.csv'" -- run qs.ini --out edited
expect 0 "" -- run qs.ini --out edited --quiet --force
tail -1 edited/timeseries.csv | grep -q "my edit" && ok || bad "an edited result file was deleted"

# Links planted where a run writes (a --force run): at a result's name, at the staging folder's
# name, at an old-style temporary name. Each is replaced or removed as a link; no target changes.
mkdir -p planted victim
echo "victim" >victim/file
ln -s "$work/victim/file" planted/curve.csv
ln -s "$work/victim" planted/.haselsim-new
ln -s "$work/victim/file" planted/circuit.raw.tmp12345
expect 0 "" -- run qs.ini --out planted --quiet --force
[ "$(cat victim/file)" = "victim" ] && [ "$(ls victim)" = "file" ] && ok || bad "planted links: the target changed"
[ -f planted/curve.csv ] && [ ! -L planted/curve.csv ] && [ ! -L planted/.haselsim-new ] && ok ||
  bad "planted links: $(ls -lA planted)"

# A staging folder a killed run left (SIGKILL cannot be handled) is removed by the next run.
expect 0 "" -- run qs.ini --out killed --quiet
start_long killed || bad "SIGKILL: start"
kill -KILL "$long_pid"; wait "$long_pid" 2>/dev/null; long_pid=
[ -d killed/.haselsim-new ] && ok || bad "SIGKILL: no staging folder to clear (test broken)"
expect 0 "" -- run qs.ini --out killed --quiet
complete killed && ok || bad "SIGKILL: leftovers not cleared"

# A netlist drive writes a file per fibre: 200 fibres on a bus give 200 fibre-*.csv (the list once
# held 160 files, and a run of 200 fibres failed at its end), and the next run into the folder
# reads that manifest whole and replaces the set.
cp "$src/netlists/hasel_fibre_standin.lib" .
{ printf '* 200 fibres on a bus\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 1m 2k)\nRs drv bus 10k\n'
  for k in $(seq 0 199); do printf 'Xf%03d bus 0 hasel_fibre\n' "$k"; done
  printf '.tran 20u 1m\n.end\n'; } >bus200.cir
printf '[scene]\nname = bus\nanalysis = transient\n[drive]\nkind = netlist\nnetlist = bus200.cir\n[load]\nforce = 1\nmass = 10m\n[solver]\nmax_step = 10u\n[output]\nplots = none\n' >bus200.ini
expect 0 "" -- run bus200.ini --out many --quiet
complete many && [ "$(ls many | grep -c '^fibre-.*\.csv$')" -eq 200 ] && ok || bad "200 fibres: $(ls many | wc -l) files"
expect 0 "" -- run bus200.ini --out many --quiet
complete many && [ "$(ls many | grep -c '^fibre-.*\.csv$')" -eq 200 ] && ok || bad "200 fibres, again: $(ls many | wc -l) files"

# Fibre names are whole in every result: two fibres whose names share their first 41 characters
# (names were once cut at 31: one fibre-*.csv then held the other's results, and summary.json and
# circuit.csv named both alike), and a name as long as a result file's name allows (234
# characters: fibre-<name>.csv is 244 bytes, its writer's name.tmp.XXXXXX 255). One longer is
# refused before the run, naming the netlist's line.
a41=$(printf 'a%.0s' $(seq 41)); long=$(printf 'c%.0s' $(seq 232))
fibres_cir() { { printf '* named fibres\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 1m 2k)\n'
  local k=0; for name in "$@"; do k=$((k + 1)); printf 'R%d drv f%d %dk\n%s f%d 0 hasel_fibre\n' "$k" "$k" "$k" "$name" "$k"; done
  printf '.tran 20u 1m\n.end\n'; }; }
fibres_cir "Xf${a41}1" "Xf${a41}2" >names.cir
sed 's/bus200.cir/names.cir/' bus200.ini >names.ini
expect 0 "" -- run names.ini --out names --quiet
[ -f "names/fibre-Xf${a41}1.csv" ] && [ -f "names/fibre-Xf${a41}2.csv" ] &&
  [ "$(head -1 names/circuit.csv | tr ',' '\n' | grep -c '^v_Xf')" -eq 2 ] &&
  [ "$(head -1 names/circuit.csv | tr ',' '\n' | grep '^v_Xf' | sort -u | wc -l)" -eq 2 ] && ok ||
  bad "long names: $(ls names)"
fibres_cir "Xf$long" >longest.cir
sed 's/bus200.cir/longest.cir/' bus200.ini >longest.ini
expect 0 "" -- run longest.ini --out longest --quiet
[ -f "longest/fibre-Xf$long.csv" ] && ok || bad "a 234-character name: $(ls longest)"
fibres_cir "Xf${long}c" >toolong.cir
sed 's/bus200.cir/toolong.cir/' bus200.ini >toolong.ini
expect 2 "toolong.cir:5: fibre instance 'Xfcccc.*' has 235 characters: at most 234" -- run toolong.ini --out toolong --quiet
[ ! -e toolong/summary.json ] && ok || bad "a refused name: results written"

echo "output folders: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
