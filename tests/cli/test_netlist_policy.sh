#!/usr/bin/env bash
# The netlist policy through `haselsim run`, one case per route around it that the hostile-input
# campaign found (issue 11): each ran a program or read a file outside the allowed folders and
# exited 0; now each is refused with exit status 2 and one line naming file:line, before ngspice
# runs (no marker file appears). Also the include folders a scene or the command line allows
# ([drive] include_path, --include-dir) and their errors.
# Usage: test_netlist_policy.sh HASELSIM_BINARY SOURCE_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/cli/lib.sh
. "$here/lib.sh"
cli_workdir "$@"
mkdir -p "$work/proj/sub" "$work/outside" "$work/vendor"
cd "$work/proj" || exit 1
marker="$work/pwned"

cp "$src/netlists/hasel_fibre_standin.lib" .
# netlist NAME EXTRA-LINES [SCENE-LINES]: a fibre charged through Rs (from rs.inc when asked).
netlist() {
  printf '* %s\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 1m 1k)\n%bX1 fp 0 hasel_fibre\n.tran 10u 2m\n.end\n' \
    "$1" "$2" >"$1.cir"
  printf '[scene]\nname = %s\n[drive]\nkind = netlist\nnetlist = %s.cir\n%b[load]\nmass = 10m\n[solver]\nt_end = 2m\n[output]\nplots = none\n' \
    "$1" "$1" "${3:-}" >"$1.ini"
}
no_marker() {
  if [ -e "$marker" ]; then bad "$1: the netlist ran a program"; rm -f "$marker"; else ok; fi
}
printf 'Rs drv fp 100k\n' >rs.inc
printf '* shell\n.control\nshell touch %s\n.endc\n' "$marker" >"$work/outside/evil.inc"

# `*#` lines are front-end commands in ngspice 39, not comments.
netlist hash "Rs drv fp 100k\n*# shell touch $marker\n"
expect 2 "hash.cir:5: a \*# line" -- run hash.ini --out o-hash
no_marker "*#"
# `.title *ng_script` makes the deck a command script.
netlist title "Rs drv fp 100k\n.title *ng_script\nshell touch $marker\n"
expect 2 "title.cir:5: .title \*ng_script" -- run title.ini --out o-title
no_marker ".title *ng_script"

# A nested include through a linked file: ngspice looks beside the link (./b.inc, a link out).
printf '* a\n.include b.inc\n' >sub/a.inc
printf '* harmless\n' >sub/b.inc
ln -s sub/a.inc a.inc
ln -s ../outside/evil.inc b.inc
netlist link "Rs drv fp 100k\n.include a.inc\n"
expect 2 "a.inc:2 \(included from .*link.cir:5\): .include 'b.inc' is outside" -- run link.ini --out o-link
no_marker "include through a link"
rm -f a.inc b.inc

# A NUL byte in an included file, with a control block after it.
printf '* models\nRx drv 0 1meg\0\n.control\nshell touch %s\n.endc\n' "$marker" >nul.inc
netlist nul "Rs drv fp 100k\n.include nul.inc\n"
expect 2 "nul.inc:2 \(included from .*nul.cir:5\): a NUL byte" -- run nul.ini --out o-nul
no_marker "NUL"

# Every include spelling is rewritten to the netlist's folder: `.incl rs.inc` is read (the run
# needs its Rs), not looked up in ngspice's private folder.
netlist incl ".incl rs.inc\n"
expect 0 "" -- run incl.ini --out o-incl --quiet
netlist incq ".INCLUDE 'rs.inc'\n"
expect 0 "" -- run incq.ini --out o-incq --quiet
# Files outside the folders: refused, and never echoed.
netlist passwd "Rs drv fp 100k\n.incl ../../../../../../../../../etc/passwd\n"
expect 2 "passwd.cir:5: .incl '.*etc/passwd' is outside the allowed folders" -- run passwd.ini --out o-passwd
grep -q "root:" err.txt && bad "the refusal echoed /etc/passwd" || ok
# XSPICE code models: d_source's input_file (not only file=), a device, the default file.
netlist dsrc "Rs drv fp 100k\nA1 [d1] dsrc\n.model dsrc d_source (input_file = \"/etc/passwd\")\n"
expect 2 "dsrc.cir:6: .model d_source input_file= '/etc/passwd' is outside" -- run dsrc.ini --out o-dsrc
netlist zero "Rs drv fp 100k\nA1 [d1] dsrc\n.model dsrc d_source (input_file=/dev/zero)\n"
haselsim=$bin bin=timeout # bounded: /dev/zero never ends
expect 2 "zero.cir:6: .model d_source input_file= '/dev/zero' is not a regular file" -- 20 "$haselsim" run zero.ini --out o-zero
bin=$haselsim
netlist deflt "Rs drv fp 100k\nA1 %v(fp) src\n.model src filesource (amplscale=[1])\n"
expect 2 "deflt.cir:6: .model filesource without file=" -- run deflt.ini --out o-deflt
# A nested relative name that leaves ngspice's working folder.
printf '* up\n.include ../vendor/v.lib\n' >up.inc
netlist up "Rs drv fp 100k\n.include up.inc\n"
expect 2 "up.inc:2 .*leads out of it" -- run up.ini --out o-up

# Include folders: [drive] include_path (relative to the scene) and --include-dir.
printf '* vendor\n.model dv d is=1e-14\n' >"$work/vendor/v.lib"
netlist vend "Rs drv fp 100k\n.include ../vendor/v.lib\nD1 0 fp dv\n"
expect 2 "vend.cir:5: .include '.*vendor/v.lib' is outside" -- run vend.ini --out o-vend
netlist vendp "Rs drv fp 100k\n.include ../vendor/v.lib\nD1 0 fp dv\n" "include_path = ../vendor\n"
expect 0 "" -- run vendp.ini --out o-vendp --quiet
cp vend.cir vendd.cir && sed 's/vend.cir/vendd.cir/; s/name = vend/name = vendd/' vend.ini >vendd.ini
expect 0 "" -- run vendd.ini --out o-vendd --quiet --include-dir ../vendor
netlist nodir "Rs drv fp 100k\n" "include_path = ../vendor, nosuch\n"
expect 2 "nodir.ini:6: \[drive\] include_path: 'nosuch': No such file or directory" -- run nodir.ini --out o-nodir
netlist notdir "Rs drv fp 100k\n" "include_path = rs.inc\n"
expect 2 "notdir.ini:6: \[drive\] include_path: 'rs.inc' is not a folder" -- run notdir.ini --out o-notdir
printf '[scene]\nanalysis = transient\n[drive]\ninclude_path = ../vendor\n' >ideal.ini
expect 2 "ideal.ini:4: \[drive\] include_path is for kind = netlist" -- run ideal.ini --out o-ideal
printf '[scene]\nanalysis = curve\n' >curve.ini
expect 2 "--include-dir ../vendor: the scene curve.ini has no netlist drive" -- run curve.ini --include-dir ../vendor --out o-curve
expect 2 "--include-dir nosuch: No such file or directory" -- run vend.ini --include-dir nosuch
expect 2 "--include-dir rs.inc: not a folder" -- run vend.ini --include-dir rs.inc

echo "netlist policy cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
