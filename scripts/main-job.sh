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
echo "main job: results/ holds the CSV and PNG files listed in results/README.md"
