#!/bin/bash
# Full steps of the threaded kernels on 1 and 2 threads, alone and beside one
# other CPU-bound process, with the program's OpenMP defaults (passive waiting
# after a short spin) and with the user's environment overriding them to
# active waiting (OMP_WAIT_POLICY=active, the other candidate): does a second
# thread still pay when the machine is not idle? BENCH_ARGS --team=parallel
# measures the kernels' fixed team instead of their adaptive one.
#
# Usage: scripts/bench_under_load.sh --out DIR --bench PATH --shearbench PATH [--n N] [--phi PHI]
#                                    [--rounds R] [--setting 'LABEL=VAR=VALUE ...'] [-- BENCH_ARGS...]
#
#   --out DIR      where the Google Benchmark JSON files (CASE-ROUND.json) and
#                  the table (under_load.md) go; created if missing
#   --bench PATH   the benchmark binary (suite/bench/shearbench_bench of a build)
#   --shearbench PATH  the program, asked for the threaded kernels (suite/cli/shearbench of the same build)
#   --n N, --phi PHI   the box (default 10976, 0.6)
#   --rounds R     rounds (default 5); each round runs every case once, one
#                  repetition each, so that a slow spell of a shared machine
#                  hits all cases alike
#   --setting 'LABEL=ASSIGNMENTS'  a further OpenMP setting to measure, e.g.
#                  --setting 'spin100k=GOMP_SPINCOUNT=100000' (repeatable)
#   BENCH_ARGS     passed to every benchmark run (e.g. --benchmark_min_time=0.01s)
#
# Every case starts from an environment without OMP_WAIT_POLICY, GOMP_SPINCOUNT,
# OMP_PROC_BIND and the program's guard, so that "defaults" means the program's
# defaults (openmp_defaults.hpp) and each other setting exactly its assignments.
# The competitor is a shell busy loop, started before and killed after each
# loaded run (and on exit, however the script ends).
set -euo pipefail
# The reports are modules of the package beside this script (python3 -m shearbench_reports.NAME).
scripts_dir=$(cd "$(dirname "$0")" && pwd)
export PYTHONPATH="$scripts_dir${PYTHONPATH:+:$PYTHONPATH}"

out=""
bench=""
shearbench=""
n=10976
phi=0.6
rounds=5
labels=(defaults active)
assignments=("" "OMP_WAIT_POLICY=active")
bench_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --bench) bench="$2"; shift 2 ;;
    --shearbench) shearbench="$2"; shift 2 ;;
    --n) n="$2"; shift 2 ;;
    --phi) phi="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --setting)
      case "$2" in
        *=*=*) labels+=("${2%%=*}"); assignments+=("${2#*=}") ;;
        *) echo "bench_under_load.sh: --setting '$2': expected LABEL=VAR=VALUE ..." >&2; exit 2 ;;
      esac
      shift 2 ;;
    --) shift; bench_args=("$@"); break ;;
    *) echo "bench_under_load.sh: unknown argument '$1' (see the usage at the top of the script)" >&2; exit 2 ;;
  esac
done
if [ -z "$out" ]; then echo "bench_under_load.sh: --out DIR is required" >&2; exit 2; fi
if [ -z "$bench" ] || [ -z "$shearbench" ]; then
  echo "bench_under_load.sh: --bench PATH and --shearbench PATH are required (the two programs of one build)" >&2; exit 2
fi
if ! [[ "$rounds" =~ ^[1-9][0-9]*$ ]]; then
  echo "bench_under_load.sh: --rounds = $rounds: it must be a whole number of at least 1" >&2; exit 2
fi
for binary in "$bench" "$shearbench"; do
  if [ ! -x "$binary" ]; then echo "bench_under_load.sh: $binary is not an executable (build it first)" >&2; exit 2; fi
done

# The kernels that run on more than one thread, from the registry.
kernels=$("$shearbench" kernels --json | python3 -c '
import json, sys
print("|".join(k["name"] for k in json.load(sys.stdin)["kernels"] if k["max_threads"] >= 2))')
if [ -z "$kernels" ]; then echo "bench_under_load.sh: no threaded kernel is registered" >&2; exit 2; fi
filter="^full_step/(${kernels})/N=${n}/phi=${phi}/threads=[12](/|\$)"

competitor=""
stop_competitor() {
  if [ -n "$competitor" ]; then
    kill "$competitor" 2>/dev/null || true
    wait "$competitor" 2>/dev/null || true
    competitor=""
  fi
}
trap stop_competitor EXIT
trap 'stop_competitor; exit 130' INT TERM

mkdir -p "$out"
clean_env=(env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT -u OMP_PROC_BIND -u SHEARBENCH_OPENMP_DEFAULTS)
for ((round = 0; round < rounds; ++round)); do
  for load in alone loaded; do
    for index in "${!labels[@]}"; do
      case_name="${load}-${labels[$index]}"
      file="$out/${case_name}-${round}.json"
      echo "round $((round + 1))/$rounds: $case_name" >&2
      if [ "$load" = loaded ]; then
        (while :; do :; done) &
        competitor=$!
      fi
      # shellcheck disable=SC2086  # the assignments are words on purpose
      "${clean_env[@]}" ${assignments[$index]} "$bench" --sizes="$n" --fractions="$phi" \
        --benchmark_filter="$filter" --benchmark_repetitions=1 \
        --benchmark_out="$file.tmp" --benchmark_out_format=json "${bench_args[@]}" >/dev/null
      python3 -m shearbench_reports.bench_stamp "$file.tmp"  # the end date and load, beside the start's
      stop_competitor
      mv "$file.tmp" "$file"
    done
  done
done
# Debian's python3, which has python3-scipy for the U test.
/usr/bin/python3 -m shearbench_reports.bench_under_load_report --out "$out/under_load.md" "$out"
