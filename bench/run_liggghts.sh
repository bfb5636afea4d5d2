#!/usr/bin/env bash
# run_liggghts.sh -- run the LIGGGHTS peer benchmark (pour_pile.in) on this machine.
#
# Thin wrapper around bench/liggghts/run_bench.sh (a verbatim copy of the shared peer
# driver) that writes into a writable OUTDIR and keeps each run's init and final dumps
# under OUTDIR/runs/<variant>_N<N>_np<P>/.
#
# Environment (defaults in brackets):
#   OUTDIR   [target/bench/liggghts]   where results.csv, results_detail.csv, aor.csv,
#                                      machine.txt and runs/ go
#   NS       ["8000"]    particle counts        e.g. NS="2000 8000 20000"
#   NPROCS   ["1"]       MPI ranks              e.g. NPROCS="1 2"
#   VARIANTS ["plain"]   plain | cohesive
#   STEPS [30000] RELEASE [10000] AOR_NS [= NS]
#   PYTHON   [/usr/bin/python3]  a python3 with numpy (bench/install_peer.sh installs one)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
export OUTDIR="${OUTDIR:-$ROOT/target/bench/liggghts}"
export NS="${NS:-8000}"
export NPROCS="${NPROCS:-1}"
export VARIANTS="${VARIANTS:-plain}"
export STEPS="${STEPS:-30000}"
export RELEASE="${RELEASE:-10000}"
export AOR_NS="${AOR_NS:-$NS}"
PYTHON="${PYTHON:-/usr/bin/python3}"

command -v liggghts >/dev/null || { echo "liggghts missing: run bench/install_peer.sh"; exit 1; }
"$PYTHON" -c 'import numpy' 2>/dev/null || { echo "$PYTHON has no numpy: run bench/install_peer.sh"; exit 1; }

mkdir -p "$OUTDIR"
OUTDIR="$(cd "$OUTDIR" && pwd)"; export OUTDIR
# run_bench.sh calls `python3`: make it the one with numpy
SHIM="$OUTDIR/.pyshim"; mkdir -p "$SHIM"; ln -sf "$PYTHON" "$SHIM/python3"
export PATH="$SHIM:$PATH"

bash "$HERE/liggghts/run_bench.sh"
echo "run_liggghts: outputs in $OUTDIR"
