#!/usr/bin/env bash
# The main job: set up and build, then reproduce the paper's Figs. 1 and 2
# (analytic curves, simulated points of every kernel, convergence with dt) as
# CSV and PNG in results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/setup.sh

shearbench=build/release/suite/cli/shearbench
"$shearbench" figures --out results
kernels=$("$shearbench" kernels | awk '{print $1}' | tr '\n' ' ')
gnuplot -e "dir='results'; kernels='${kernels}'" scripts/plot/figures.gp


# Kernel performance on 1 and 2 threads: Google Benchmark JSON, then a table and
# a plot made from it (rerun the last two lines on any benchmarks.json).
build/release/suite/bench/shearbench_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out=results/benchmarks.json.tmp --benchmark_out_format=json
mv results/benchmarks.json.tmp results/benchmarks.json
python3 scripts/bench_report.py results/benchmarks.json results
gnuplot -e "dir='results'; kernels='${kernels}'" scripts/plot/benchmarks.gp
echo "main job: results/ holds the files listed in results/README.md"
