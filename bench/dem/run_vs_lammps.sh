#!/usr/bin/env bash
# cvd's DEM engine against LAMMPS on the same scene, in one run: a square box
# of N lattice constants, L layers, friction MU, STEPS steps from rest on the
# lattice. cvd runs on THREADS OpenMP threads, LAMMPS as `mpirun -np THREADS
# lmp` (the same deck `cvd lammps --steps` writes). Both figures are the
# integration loop only (LAMMPS' "Loop time", cvd's timed run), in
# particle-steps per second; the last line is the ratio cvd / LAMMPS. Before
# it (unless PER_CORE=0 or THREADS=1) the same for 1 thread against 1 rank.
#
#   bench/dem/run_vs_lammps.sh [N=14] [LAYERS=14] [MU=1] [STEPS=20000] [THREADS=2]
#
# Needs the build in build/ (cvd, dem_throughput), lmp and mpirun on PATH.
set -euo pipefail
N=${1:-14}; LAYERS=${2:-14}; MU=${3:-1}; STEPS=${4:-20000}; THREADS=${5:-2}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${CVD_BUILD:-$ROOT/build}/bin
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
printf '[box]\nn = %s\nlayers = %s\n[contact]\nmu = %s\n' "$N" "$LAYERS" "$MU" > "$WORK/scene.toml"

"$BIN/cvd" lammps "$WORK/scene.toml" -o "$WORK/deck" --steps "$STEPS" > /dev/null
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# lammps RANKS: run the deck, print its line, set lmp_rate.
lammps() {
  (cd "$WORK/deck" && OMP_NUM_THREADS=1 mpirun --oversubscribe -np "$1" lmp -in in.cvd \
     -log log.lammps -screen none)
  local loop seconds atoms
  loop=$(grep -m1 '^Loop time of' "$WORK/deck/log.lammps")
  seconds=$(echo "$loop" | awk '{print $4}')
  atoms=$(echo "$loop" | awk '{print $(NF-1)}')
  lmp_rate=$(awk -v n="$atoms" -v s="$STEPS" -v t="$seconds" 'BEGIN{printf "%.4g", n*s/t}')
  echo "lammps: $atoms particles, $STEPS steps, $1 MPI ranks: $seconds s, $lmp_rate particle-steps/s"
}
# cvd THREADS: run the engine, print its line, set cvd_rate.
cvd() {
  local line
  line=$(OMP_NUM_THREADS=$1 "$BIN/dem_throughput" "$N" "$LAYERS" "$MU" "$STEPS" "$1")
  echo "$line"
  cvd_rate=$(echo "$line" | sed -E 's/.* ([0-9.e+]+) particle-steps\/s.*/\1/')
}

# Per core first (1 thread against 1 rank; PER_CORE=0 skips it), then the
# comparison asked for, whose ratio is the last line.
if [ "${PER_CORE:-1}" != 0 ] && [ "$THREADS" != 1 ]; then
  lammps 1
  cvd 1
  awk -v a="$cvd_rate" -v b="$lmp_rate" 'BEGIN{printf "per core (1 thread / 1 rank): %.3g\n", a/b}'
fi
lammps "$THREADS"
cvd "$THREADS"
awk -v a="$cvd_rate" -v b="$lmp_rate" 'BEGIN{printf "ratio cvd/lammps: %.3g\n", a/b}'
