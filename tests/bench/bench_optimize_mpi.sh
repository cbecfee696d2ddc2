#!/usr/bin/env bash
# The optimiser's driver and circuit tiers on 1 and 2 MPI ranks, one after the other in one run:
# wall times, speedup and parallel efficiency (speedup / ranks). Usage:
#   tests/bench/bench_optimize_mpi.sh BUILD_DIR [SCENE]   (default tests/bench/optimize-driver.ini)
set -u
build=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
scene=${2:-$here/optimize-driver.ini}
# yield_when_idle: a waiting rank gives its core back instead of polling (the machine is shared).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_mpi_yield_when_idle=1
declare -A wall
for np in 1 2; do
  out=$(mpirun -np "$np" "$build/tests/bench_optimize" "$scene" 0) || exit 1
  echo "$out" | sed "s/^/np $np: /"
  wall[$np]=$(echo "$out" | sed -n 's/.*wall \([0-9.]*\) s.*/\1/p')
done
awk -v a="${wall[1]}" -v b="${wall[2]}" 'BEGIN { printf "speedup at 2 ranks %.2f, efficiency %.0f %%\n", a / b, 50 * a / b }'
