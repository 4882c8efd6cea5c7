#!/usr/bin/env bash
# The main job: set up and build, then reproduce the paper's Figs. 1 and 2
# (analytic curves, simulated points of every kernel, convergence with dt) as
# CSV and PNG in results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/setup.sh
# The reports are modules of scripts/shearbench_reports (python3 -m shearbench_reports.NAME);
# each one that runs a program is given its path.
export PYTHONPATH="$PWD/scripts${PYTHONPATH:+:$PYTHONPATH}"

shearbench=build/release/suite/cli/shearbench
"$shearbench" figures --out results
kernels=$(python3 -m shearbench_reports.kernel_facts --shearbench "$shearbench")  # the registry's display order
gnuplot -e "dir='results'; kernels='${kernels}'" scripts/plot/figures.gp


# Kernel performance on 1 and 2 threads: Google Benchmark JSON, then a table and
# a plot made from it (rerun the last two lines on any benchmarks.json). Five
# repetitions of every benchmark in random order, each kept (the table gives
# min, median and max and ranks the kernels only where their ranges do not
# overlap); bench_stamp adds the end date, the load average at the end and
# the CPU model to the JSON's context (Google Benchmark records only the start).
build/release/suite/bench/shearbench_bench --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
  --benchmark_out=results/benchmarks.json.tmp --benchmark_out_format=json
python3 -m shearbench_reports.bench_stamp results/benchmarks.json.tmp
mv results/benchmarks.json.tmp results/benchmarks.json
python3 -m shearbench_reports.bench_report results/benchmarks.json results
gnuplot -e "dir='results'; kernels='${kernels}'" scripts/plot/benchmarks.gp

# The cost of each feature on and off, and the planner's choices on the shipped
# scenes against the measured alternatives.
build/release/suite/bench/shearbench_bench --features --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
  --benchmark_out=results/feature_costs.json.tmp --benchmark_out_format=json
python3 -m shearbench_reports.bench_stamp results/feature_costs.json.tmp
mv results/feature_costs.json.tmp results/feature_costs.json
python3 -m shearbench_reports.bench_report --features results/feature_costs.json results
python3 -m shearbench_reports.plan_report --shearbench "$shearbench" suite/scenes results

# LAMMPS (gran/hooke and the series style) beside the suite's kernels, measured in
# one invocation on the same exported scene, at N ~ 1e4 and 1e5.
lammps_driver=build/release/suite/lammps/shearbench-lammps
if [ -x "$lammps_driver" ]; then
  python3 -m shearbench_reports.lammps_comparison --shearbench "$shearbench" --shearbench-lammps "$lammps_driver" \
    --n 10976 --out results/lammps_comparison.json
  python3 -m shearbench_reports.lammps_comparison --shearbench "$shearbench" --shearbench-lammps "$lammps_driver" \
    --n 108000 --steps 400 --repeat 1 --out results/lammps_comparison_108000.json
  python3 -m shearbench_reports.lammps_report results/lammps_comparison.json results/lammps_comparison_108000.json \
    results
fi
# Speed against accuracy: binary-collision errors of every contact
# scheme and precision against dt, T_n/T_r and touch phase; the sheared box's
# mean stresses against a converged reference; the cost of each scheme on each
# kernel; then the Pareto table and plots, and the summary printed last.
"$shearbench" accuracy --out results
"$shearbench" accuracy --shear --out results --n 2000 --phi 0.3 --strain 60
build/release/suite/bench/shearbench_bench --schemes --benchmark_repetitions=9 --benchmark_enable_random_interleaving=true \
  --benchmark_out=results/scheme_costs.json.tmp --benchmark_out_format=json
python3 -m shearbench_reports.bench_stamp results/scheme_costs.json.tmp
mv results/scheme_costs.json.tmp results/scheme_costs.json
python3 -m shearbench_reports.accuracy_report --shearbench "$shearbench" results
gnuplot -e "dir='results'; kernels='${kernels}'" scripts/plot/accuracy.gp

# The rheology study of the paper's Section V (N = 108, both readings of its time
# unit), two points side by side; points already in results/rheology/paper are
# kept (a study resumes: delete the folder to recompute it), then the tables and
# figures are made from every point done.
"$shearbench" rheology suite/studies/paper.toml --jobs 2
gnuplot -e "dir='results/rheology/paper'" scripts/plot/rheology.gp

# The speed/accuracy trade on the study's own observables (one dilute and one
# dense point: dt, contact scheme and precision, eight seeds each; points
# already done are kept; about 3 minutes on two cores), then its tables against
# the most accurate variant (Debian's python3, which sees python3-scipy).
"$shearbench" rheology suite/studies/tradeoff.toml --jobs 2
/usr/bin/python3 -m shearbench_reports.tradeoff_report --shearbench "$shearbench" results/rheology/tradeoff \
  "$("$shearbench" --version | sed -n 's/^git revision /git /p')" >/dev/null
# Where a full step's time goes: each kernel's phases (rebuild, pair loop, net
# forces, integration, sampling, barrier wait) at the two benchmark sizes.
build/release/suite/bench/shearbench_bench --phases --sizes=10976,108000 --fractions=0.6 --benchmark_repetitions=3 \
  --benchmark_enable_random_interleaving=true --benchmark_out=results/phases.json.tmp --benchmark_out_format=json
python3 -m shearbench_reports.bench_stamp results/phases.json.tmp
mv results/phases.json.tmp results/phases.json
python3 -m shearbench_reports.phase_report results/phases.json results

# Two threads against one, alone and beside one shell busy loop (one other
# CPU-bound process on this 2-core machine), with the program's OpenMP defaults
# and with active waiting, three interleaved rounds: the kernels' adaptive team
# and the fixed one (--team=parallel), at N = 10976 and at the paper's N = 108.
under_load() {  # NAME N [BENCH_ARGS...]
  local name=$1 n=$2
  shift 2
  rm -rf "build/under_load/$name"
  bash scripts/bench_under_load.sh --out "build/under_load/$name" --bench build/release/suite/bench/shearbench_bench \
    --shearbench "$shearbench" --n "$n" --rounds 3 -- "$@" >/dev/null
  mkdir -p results/under_load
  mv "build/under_load/$name/under_load.md" "results/under_load/$name.md"
}
under_load adaptive_team_N10976 10976
under_load adaptive_team_N108 108
under_load fixed_team_N10976 10976 --team=parallel
under_load fixed_team_N108 108 --team=parallel
echo "main job: results/ holds the files listed in results/README.md"
