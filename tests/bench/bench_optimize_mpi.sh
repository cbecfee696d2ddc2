#!/usr/bin/env bash
# The optimiser's driver and circuit tiers on 1 and 2 MPI ranks, alternating in one run (PAIRS
# pairs, default 2): each run's wall time and each rank's CPU time with its co-simulation children,
# then the speedup and parallel efficiency (speedup / ranks) of the smallest wall times, and the
# load average before and after (on a shared machine the wall time carries the others' work).
# Usage: tests/bench/bench_optimize_mpi.sh BUILD_DIR [SCENE] [PAIRS]
#        (default scene tests/bench/optimize-driver.ini)
set -u
build=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
scene=${2:-$here/optimize-driver.ini}
pairs=${3:-2}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# Unbound ranks: bound to one core each, a rank and its ngspice child cannot move to a core another
# process has left idle (docs/performance.md, "MPI").
bind=(--bind-to none)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A best=([1]=inf [2]=inf)
for ((p = 1; p <= pairs; ++p)); do
  for np in 1 2; do
    out=$(mpirun "${bind[@]}" -np "$np" "$build/tests/bench_optimize" "$scene" 0) || exit 1
    echo "$out" | grep -E '^(ranks|rank [0-9])' | sed "s/^/pair $p, np $np: /"
    w=$(echo "$out" | sed -n 's/^ranks .* wall \([0-9.]*\) s.*/\1/p')
    best[$np]=$(awk -v a="${best[$np]}" -v b="$w" 'BEGIN { print (a == "inf" || b < a) ? b : a }')
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
awk -v a="${best[1]}" -v b="${best[2]}" \
  'BEGIN { printf "smallest wall: 1 rank %.3f s, 2 ranks %.3f s; speedup at 2 ranks %.2f, efficiency %.0f %%\n", a, b, a / b, 50 * a / b }'
