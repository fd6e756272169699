#!/usr/bin/env bash
# cvd's DEM engine against LAMMPS on the same scene, in one run: a square box
# of N lattice constants, L layers, friction MU, STEPS steps from rest on the
# lattice. cvd runs on THREADS OpenMP threads, LAMMPS as `mpirun -np THREADS
# lmp` (the same deck `cvd lammps --steps` writes). Both figures are the
# integration loop only (LAMMPS' "Loop time", cvd's timed run), in
# particle-steps per second; the last line is the ratio cvd / LAMMPS.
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
(cd "$WORK/deck" && OMP_NUM_THREADS=1 mpirun --oversubscribe -np "$THREADS" lmp -in in.cvd \
   -log log.lammps -screen none)
loop=$(grep -m1 '^Loop time of' "$WORK/deck/log.lammps")
lmp_seconds=$(echo "$loop" | awk '{print $4}')
atoms=$(echo "$loop" | awk '{print $(NF-1)}')
lmp_rate=$(awk -v n="$atoms" -v s="$STEPS" -v t="$lmp_seconds" 'BEGIN{printf "%.4g", n*s/t}')
echo "lammps: $atoms particles, $STEPS steps, $THREADS MPI ranks: $lmp_seconds s, $lmp_rate particle-steps/s"

cvd_line=$(OMP_NUM_THREADS=$THREADS "$BIN/dem_throughput" "$N" "$LAYERS" "$MU" "$STEPS" "$THREADS")
echo "$cvd_line"
cvd_rate=$(echo "$cvd_line" | sed -E 's/.* ([0-9.e+]+) particle-steps\/s.*/\1/')
awk -v a="$cvd_rate" -v b="$lmp_rate" 'BEGIN{printf "ratio cvd/lammps: %.3g\n", a/b}'
