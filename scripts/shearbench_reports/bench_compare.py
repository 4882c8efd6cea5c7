"""Side-by-side comparison of Google Benchmark results with a significance test.

Two uses:

  python3 -m shearbench_reports.bench_compare run --a OLD_BENCH --b NEW_BENCH --rounds 7 --out DIR
      [--filter REGEX] [-- BENCH_ARGS...]
      Runs the two benchmark executables alternately, one repetition of every
      selected benchmark per executable per round, in a random order within each
      round (so that a slow spell of a shared machine hits both sides alike), and
      writes DIR/a-ROUND.json, DIR/b-ROUND.json and the comparison DIR/compare.md.

  python3 -m shearbench_reports.bench_compare compare --a A.json [A2.json ...] --b B.json [...] [--counter NAME]
  python3 -m shearbench_reports.bench_compare compare --kernels K1 K2 FILE.json [...]
      Compares the per-repetition values of one counter (default
      particle_steps_per_s, higher is better) of every benchmark present on both
      sides: two builds, or two kernels of the same run (names that differ only
      in the kernel).

For every pair it prints the median of each side, the ratio of medians B/A
with the range of the ratios over all pairs of values, and the two-sided Mann-Whitney U test's
p-value (scipy.stats.mannwhitneyu, the test Google Benchmark's own compare tool
uses). A difference counts only where p < alpha (default 0.05); with fewer than
4 values a side, the test cannot reach that and the row says so. The load
average before and after each run (from each JSON's context) is reported, and
a side whose values spread by more than --max-spread (max/min - 1, default
0.15) is flagged as too noisy to rank. Needs scipy: Debian's /usr/bin/python3
with python3-scipy (scripts/setup.sh).
"""

import argparse
import json
import os
import random
import statistics
import subprocess
import sys

from shearbench_reports.bench_stamp import main as stamp
from shearbench_reports.bench_stats import DEFAULT_MAX_SPREAD, iteration_values, load_average, ratio_range, spread
from shearbench_reports.files import atomic_write

try:
    from scipy.stats import mannwhitneyu
except ImportError:  # scripts/setup.sh installs python3-scipy
    sys.exit("bench_compare.py needs scipy (Debian package python3-scipy)")


def load_values(paths, counter):
    """run_name -> list of per-repetition values of `counter`; plus the load averages."""
    values, loads = {}, []
    for path in paths:
        with open(path) as handle:
            data = json.load(handle)
        before = load_average(data.get("context", {}))
        after = load_average(data.get("context", {}), "load_avg_after")
        if before:
            loads.append(f"{before[0]:.2f}" + (f" to {after[0]:.2f}" if after else ""))
        for name, found in iteration_values(data, counter, path, key=lambda row: row["run_name"]).items():
            values.setdefault(name, []).extend(found)
    return values, loads


def kernel_of(name):
    parts = name.split("/")
    return parts[1] if len(parts) > 1 else ""


def with_kernel(name, kernel):
    parts = name.split("/")
    parts[1] = kernel
    return "/".join(parts)


def compare_rows(pairs, alpha, max_spread):
    """pairs: list of (label, a_values, b_values). Returns the markdown table lines and a summary."""
    lines = [
        "| benchmark | n a/b | median a | median b | b/a (median) | b/a range | p (U test) | verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    verdicts = {}
    for label, a, b in pairs:
        med_a, med_b = statistics.median(a), statistics.median(b)
        ratio = med_b / med_a
        lowest, highest = ratio_range(a, b)
        spread_a, spread_b = spread(a), spread(b)
        if min(len(a), len(b)) < 2:
            p = float("nan")
        else:
            p = mannwhitneyu(a, b, alternative="two-sided").pvalue
        if max(spread_a, spread_b) > max_spread:
            verdict = f"too noisy to rank (spread {max(spread_a, spread_b):.0%})"
        elif min(len(a), len(b)) < 4:
            verdict = "too few repetitions for the test"
        elif p < alpha:
            verdict = f"b {'faster' if ratio > 1 else 'slower'} by {abs(ratio - 1):.1%}"
        else:
            verdict = "no significant difference"
        verdicts[label] = (ratio, p, verdict)
        lines.append(
            f"| {label} | {len(a)}/{len(b)} | {med_a:.4g} | {med_b:.4g} | {ratio:.3f} | "
            f"{lowest:.3f} to {highest:.3f} | {p:.3g} | {verdict} |"
        )
    return lines, verdicts


def command_compare(args):
    if args.kernels:
        first, second = args.kernels
        values, loads = load_values(args.files, args.counter)
        pairs = []
        for name, a in sorted(values.items()):
            if kernel_of(name) != first:
                continue
            other = with_kernel(name, second)
            if other in values:
                pairs.append((name.replace(f"/{first}/", f"/{first} vs {second}/"), a, values[other]))
        loads_a = loads_b = loads
    else:
        values_a, loads_a = load_values(args.a, args.counter)
        values_b, loads_b = load_values(args.b, args.counter)
        pairs = [(name, values_a[name], values_b[name]) for name in sorted(values_a) if name in values_b]
    if not pairs:
        raise SystemExit("no benchmark is present on both sides")
    lines, _ = compare_rows(pairs, args.alpha, args.max_spread)
    header = [f"Counter: {args.counter} (higher is better); alpha = {args.alpha}."]
    if loads_a or loads_b:
        header.append(
            "Load average (1 min) at the start (to the end, where recorded) of each run: a "
            + ", ".join(loads_a)
            + "; b "
            + ", ".join(loads_b)
            + "."
        )
    text = "\n".join(header + [""] + lines) + "\n"
    if args.out:
        atomic_write(args.out, text)
    sys.stdout.write(text)


def command_run(args):
    os.makedirs(args.out, exist_ok=True)
    generator = random.Random(args.seed)
    files = {"a": [], "b": []}
    for round_index in range(args.rounds):
        order = ["a", "b"]
        generator.shuffle(order)
        for side in order:
            binary = args.a if side == "a" else args.b
            out = os.path.join(args.out, f"{side}-{round_index}.json")
            command = [binary, "--benchmark_repetitions=1", f"--benchmark_out={out}.tmp", "--benchmark_out_format=json"]
            if args.filter:
                command.append(f"--benchmark_filter={args.filter}")
            command += args.bench_args
            print(f"round {round_index + 1}/{args.rounds}: {side} = {binary}", file=sys.stderr, flush=True)
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
            stamp(f"{out}.tmp")  # the load average at the end, the CPU model
            os.replace(f"{out}.tmp", out)
            files[side].append(out)
    compare = argparse.Namespace(
        kernels=None, a=files["a"], b=files["b"], counter=args.counter, alpha=args.alpha,
        max_spread=args.max_spread, out=os.path.join(args.out, "compare.md"), files=None)
    command_compare(compare)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("run", "compare"):
        p = sub.add_parser(name)
        p.add_argument("--counter", default="particle_steps_per_s")
        p.add_argument("--alpha", type=float, default=0.05)
        p.add_argument("--max-spread", type=float, default=DEFAULT_MAX_SPREAD)
    run = sub.choices["run"]
    run.add_argument("--a", required=True, help="benchmark executable of side a (e.g. the old build)")
    run.add_argument("--b", required=True, help="benchmark executable of side b")
    run.add_argument("--rounds", type=int, default=7)
    run.add_argument("--filter", default="")
    run.add_argument("--seed", type=int, default=1)
    run.add_argument("--out", required=True)
    run.add_argument("bench_args", nargs="*", help="passed to both executables (after --)")
    compare = sub.choices["compare"]
    compare.add_argument("--a", nargs="+")
    compare.add_argument("--b", nargs="+")
    compare.add_argument("--kernels", nargs=2, metavar=("A", "B"))
    compare.add_argument("--out")
    compare.add_argument("files", nargs="*")
    args = parser.parse_args()
    if args.command == "run":
        if args.rounds < 1:
            parser.error(f"--rounds = {args.rounds}: it must be at least 1")
        command_run(args)
    else:
        if bool(args.kernels) == bool(args.a or args.b):
            parser.error("give either --a and --b, or --kernels A B with the files")
        if not args.kernels and not (args.a and args.b):
            parser.error("--a and --b both need files")
        command_compare(args)


if __name__ == "__main__":
    main()
