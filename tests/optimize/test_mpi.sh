#!/usr/bin/env bash
# The same optimisation serially, on 1 MPI rank and on 2 ranks: history, populations and the best
# design must be identical byte for byte (the summary differs only in wall_s and ranks). Then a
# search with the driver and circuit tiers, each rank with its own ngspice: serial against 2 ranks.
# Usage: test_mpi.sh HASELSIM_BINARY SOURCE_DIR MPIEXEC
set -u
bin=$1
src=$2
mpiexec=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
# Open MPI refuses root unless told; oversubscribe: CI machines may have fewer cores than ranks.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
cat >scene.ini <<INI
[scene]
name = mpi
analysis = optimize
[fibre]
design = $src/models/designs/paper-optimum.ini
[optimize]
parameters = width, alpha0, thickness, voltage
mu = 40
lambda = 17
generations = 12
seed = 7
[output]
plots = none
INI
fail=0
"$bin" run scene.ini --out serial -q || { echo "FAIL: serial run"; fail=1; }
for np in 1 2; do
  "$mpiexec" -np "$np" "$bin" run scene.ini --out "np$np" -q || { echo "FAIL: mpirun -np $np"; fail=1; continue; }
  for f in history.csv population-initial.csv population-final.csv best-design.ini; do
    cmp -s "serial/$f" "np$np/$f" || { echo "FAIL: $f differs between the serial run and $np ranks"; fail=1; }
  done
  grep -q "\"ranks\":[[:space:]]*$np" "np$np/summary.json" || { echo "FAIL: summary.json does not record $np ranks"; fail=1; }
done
cat >circuit.ini <<INI
[scene]
name = mpi-circuit
analysis = optimize
[fibre]
design = $src/models/designs/paper-optimum.ini
[drive]
kind = netlist
netlist = $src/netlists/ideal-ramp.cir
[load]
force = 1
mass = 10m
[solver]
t_end = 120m
[optimize]
mu = 3
lambda = 2
generations = 1
circuit_top_k = 2
circuit_voltage_param = vmax
max_charge_time = 45m
driver_levels = 3
[output]
plots = none
INI
"$bin" run circuit.ini --out circuit-serial -q || { echo "FAIL: serial circuit run"; fail=1; }
"$mpiexec" -np 2 "$bin" run circuit.ini --out circuit-np2 -q || { echo "FAIL: mpirun -np 2, circuit tier"; fail=1; }
for f in history.csv population-final.csv best-design.ini; do
  cmp -s "circuit-serial/$f" "circuit-np2/$f" || { echo "FAIL: circuit tier: $f differs between 1 and 2 ranks"; fail=1; }
done
grep -q '"circuit_evaluations":[[:space:]]*4' circuit-np2/summary.json || { echo "FAIL: circuit tier: 4 circuit runs expected"; fail=1; }
# The driver tier ran on every candidate (3 + 2) and the scene's design, its 3 levels split over the ranks.
grep -q '"driver_evaluations":[[:space:]]*6' circuit-np2/summary.json || { echo "FAIL: driver tier: 6 runs expected"; fail=1; }
[ "$fail" -eq 0 ] && echo "mpi: serial, 1 and 2 ranks identical (quasi-static, driver and circuit tiers)"
exit "$fail"
