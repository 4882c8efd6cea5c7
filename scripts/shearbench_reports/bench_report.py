"""Tables and plot data from Google Benchmark JSON of shearbench_bench.

Usage: python3 -m shearbench_reports.bench_report results/benchmarks.json results/
       python3 -m shearbench_reports.bench_report --features results/feature_costs.json results/
The first writes results/benchmarks.md (table), results/benchmarks.csv (for
scripts/plot/benchmarks.gp and `shearbench plan`) and results/benchmarks_bound.csv
(the fastest force-only evaluation at each N, phi on one thread: the plot's
bound); the second results/feature_costs.md.

Every rate is the min, median and max of the repetitions (the JSON must keep
them: no --benchmark_report_aggregates_only; with aggregates only, the medians
are shown without ranges or ranks). Each table's header names the run's dates,
git revision, CPU and load average before and after (shearbench_reports.bench_stamp
adds the end of the run to the JSON). A rate whose repetitions spread by more than
15 % (max/min - 1) is marked too wide to rank, and two kernels whose ranges
overlap are not ranked against each other. Speedups, efficiencies and feature
costs are ratios of medians measured in the same run, with the range of the
ratios over all pairs of repetitions.
"""
import argparse
import json
import os

from shearbench_reports.bench_stats import (DEFAULT_MAX_SPREAD, machine_lines, overlaps, random_interleaving,
                                            ratio_range, summaries)
from shearbench_reports.files import atomic_write


def fmt_rate(value):
    return "" if value is None else f"{value:.3e}"


def spread_cell(summary, max_spread):
    if not summary.has_range:
        return "not kept"
    text = f"{summary.spread:.0%}"
    return f"{text} **too wide to rank**" if summary.spread > max_spread else text


def repetitions_line(data, rates):
    counts = sorted({s.count for s in rates.values() if s.count})
    count = "/".join(str(c) for c in counts) or "?"
    if not any(s.has_range for s in rates.values()):
        return (f"Medians of {count} repetitions; only Google Benchmark's aggregates were kept "
                "(--benchmark_report_aggregates_only), so there are no ranges and no ranking.")
    order = {True: "interleaved in random order (--benchmark_enable_random_interleaving)",
             False: "run one after another, not interleaved",
             None: "interleaving not recorded"}[random_interleaving(data["context"])]
    return f"Each rate: min, median and max of {count} repetitions, {order}."


def ranks(group):
    """kernel -> (rank text, the kernels it cannot be ranked against) within one benchmark point.

    A kernel's rank is the range of places it can take: 1 + the kernels certainly
    faster (their min above its max) to the count less those certainly slower.
    Two kernels whose ranges min..max overlap cannot be ranked against each other."""
    result = {}
    ranged = all(s.has_range for s in group.values())
    by_median = sorted(group, key=lambda k: -group[k].median)
    for kernel, s in group.items():
        if not ranged:
            result[kernel] = (f"{by_median.index(kernel) + 1} (by median; no ranges)", [])
            continue
        others = [k for k in group if k != kernel]
        faster = sum(1 for k in others if group[k].min > s.max)
        slower = sum(1 for k in others if group[k].max < s.min)
        best, worst = 1 + faster, len(group) - slower
        tied = sorted((k for k in others if overlaps(s, group[k])), key=lambda k: by_median.index(k))
        result[kernel] = (str(best) if best == worst else f"{best}-{worst}", tied)
    return result


def features(source, out_dir, max_spread=DEFAULT_MAX_SPREAD):
    with open(source) as f:
        data = json.load(f)
    rates = summaries(data, "particle_steps_per_s", source)
    groups = {}
    for name, s in rates.items():
        _, feature, variant, kernel, n = name.split("/")
        groups.setdefault((feature, kernel, n), []).append((variant, s))
    lines = [
        "# Cost of each feature, switched on and off",
        "",
        *machine_lines(data["context"]),
        repetitions_line(data, rates),
        "",
        "phi = 0.5, T_n/T_r = 0.3, shear rate 1e-2 / T_n, dt = T_n/50, 1 thread. `model` and `shear` compare "
        "force-only evaluation at the same positions (the code alone); `shear` runs the unsheared box with the mean "
        "flow taken out of the velocities, and `unsheared_via_sheared_code` is that box at a shear rate of 1e-200 / "
        "T_n (the same numbers, but through a kernel's Lees-Edwards code: against `unsheared`, the cost of that code "
        "alone; every kernel has an unsheared instantiation); `sampling` runs the whole harness step; "
        "`neighbours_N108` compares neighbour search strategies at N = 108 (full step). Relative: median over the "
        "first variant's median, with the range of the ratios over all pairs of repetitions; a variant whose range "
        "min..max overlaps the first's is not told apart from it, nor one whose spread (max/min - 1) exceeds "
        f"{max_spread:.0%}.",
        "",
        "| feature | kernel | N | variant | particle-steps/s: median | min | max | spread | relative to the first "
        "(range) | told apart from the first |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    # The baseline first whatever order the runs came in (random interleaving shuffles them).
    order = ["series", "parallel", "sheared", "unsheared", "unsheared_via_sheared_code", "every_step", "every_100",
             "all_pairs_every_step", "all_pairs_list", "list"]
    for (feature, kernel, n), variants in sorted(groups.items()):
        variants.sort(key=lambda v: order.index(v[0]) if v[0] in order else len(order))
        base = variants[0][1]
        for index, (variant, s) in enumerate(variants):
            relative = f"{s.median / base.median:.2f}"
            apart = ""
            if index > 0 and s.has_range and base.has_range:
                low, high = ratio_range(base.values, s.values)
                relative += f" ({low:.2f}-{high:.2f})"
                if max(s.spread, base.spread) > max_spread:
                    apart = "no: spread too wide"
                else:
                    apart = "no: ranges overlap" if overlaps(s, base) else "yes"
            lines.append(f"| {feature} | {kernel} | {n.split('=')[1]} | {variant} | {fmt_rate(s.median)} | "
                         f"{fmt_rate(s.min)} | {fmt_rate(s.max)} | {spread_cell(s, max_spread)} | {relative} | "
                         f"{apart} |")
    atomic_write(os.path.join(out_dir, "feature_costs.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


def parse_key(name):
    mode, kernel, n, phi, threads = name.split("/")[:5]
    return mode, kernel, int(n.split("=")[1]), float(phi.split("=")[1]), int(threads.split("=")[1])


def bound_rows(rates):
    """The fastest force-only evaluation (forces over a fixed list, at fixed positions: no
    detection, no integration) at each N and phi on one thread, a bound the full step
    of the same run stays below."""
    best = {}
    for (mode, kernel, n, phi, threads), s in rates.items():
        if mode == "force_only" and threads == 1 and ((n, phi) not in best or s.median > best[(n, phi)][1].median):
            best[(n, phi)] = (kernel, s)
    rows = ["particles,phi,kernel,particle_steps_per_s,particle_steps_per_s_min,particle_steps_per_s_max"]
    for (n, phi), (kernel, s) in sorted(best.items(), key=lambda item: (item[0][1], item[0][0])):
        rows.append(f"{n},{phi},{kernel},{s.median:.6e},{'' if s.min is None else f'{s.min:.6e}'},"
                    f"{'' if s.max is None else f'{s.max:.6e}'}")
    return rows


def main(source, out_dir, max_spread=DEFAULT_MAX_SPREAD):
    with open(source) as f:
        data = json.load(f)
    rates = {parse_key(name): s for name, s in summaries(data, "particle_steps_per_s", source).items()}
    counters = {counter: {parse_key(name): s.median for name, s in summaries(data, counter, source).items()}
                for counter in ("time_per_contact", "contacts_per_particle", "rebuilds_per_1000_steps")}
    # The kernels at one benchmark point (mode, N, phi, threads), to rank them.
    points = {}
    for key, s in rates.items():
        mode, kernel, n, phi, threads = key
        points.setdefault((mode, n, phi, threads), {})[kernel] = s
    ranking = {}
    for (mode, n, phi, threads), group in points.items():
        for kernel, rank in ranks(group).items():
            ranking[(mode, kernel, n, phi, threads)] = rank
    lines = [
        "# Kernel performance",
        "",
        *machine_lines(data["context"]),
        f"Scene: {data['context'].get('scene')}.",
        repetitions_line(data, rates),
        "",
        "Spread = max/min - 1 of the repetitions; above "
        f"{max_spread:.0%} it is marked too wide to rank. Rank: among the kernels at the same mode, N, phi and "
        "thread count, the places a kernel can take given the ranges min..max (`1-2`: it cannot be told from "
        "another); the kernels whose ranges overlap its own are named, and it cannot be ranked against them. "
        "Speedup: the 2-thread over the 1-thread median in the same run, with the range of the ratios over all "
        "pairs of repetitions; efficiency = speedup / threads. ns/contact, contacts/particle and rebuilds: medians.",
        "",
        "| mode | kernel | N | phi | threads | particle-steps/s: median | min | max | spread | rank | cannot be "
        "ranked against | ns/contact | contacts/particle | rebuilds/1000 steps | speedup (range) | efficiency |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    csv = ["mode,kernel,particles,phi,threads,particle_steps_per_s,ns_per_contact,speedup,"
           "particle_steps_per_s_min,particle_steps_per_s_max,repetitions,speedup_min,speedup_max"]
    wide = 0
    # By mode, kernel, phi, threads, then N: each line of the plot is one run of consecutive rows.
    for key in sorted(rates, key=lambda k: (k[0], k[1], k[3], k[4], k[2])):
        mode, kernel, n, phi, threads = key
        s = rates[key]
        wide += bool(s.has_range and s.spread > max_spread)
        one = rates.get((mode, kernel, n, phi, 1))
        speedup = low = high = None
        if one and threads == 2:
            speedup = s.median / one.median
            if s.has_range and one.has_range:
                low, high = ratio_range(one.values, s.values)
        speedup_cell = "" if speedup is None else f"{speedup:.2f}" + (
            "" if low is None else f" ({low:.2f}-{high:.2f})")
        rank, tied = ranking[key]
        ns = counters["time_per_contact"].get(key, float("nan")) * 1e9
        lines.append(
            f"| {mode} | {kernel} | {n} | {phi} | {threads} | {fmt_rate(s.median)} | {fmt_rate(s.min)} | "
            f"{fmt_rate(s.max)} | {spread_cell(s, max_spread)} | {rank} | {', '.join(tied)} | {ns:.1f} | "
            f"{counters['contacts_per_particle'].get(key, float('nan')):.2f} | "
            f"{counters['rebuilds_per_1000_steps'].get(key, float('nan')):.1f} | {speedup_cell} | "
            f"{'' if speedup is None else f'{speedup / threads:.0%}'} |")
        csv.append(f"{mode},{kernel},{n},{phi},{threads},{s.median:.6e},{ns:.3f},"
                   f"{'' if speedup is None else f'{speedup:.4f}'},"
                   f"{'' if s.min is None else f'{s.min:.6e}'},{'' if s.max is None else f'{s.max:.6e}'},"
                   f"{s.count or ''},{'' if low is None else f'{low:.4f}'},{'' if high is None else f'{high:.4f}'}")
    if wide:
        lines += ["", f"{wide} of {len(rates)} rows spread wider than {max_spread:.0%}: their ranks are not "
                  "to be trusted; rerun on a quiet machine."]
    atomic_write(os.path.join(out_dir, "benchmarks.md"), "\n".join(lines) + "\n")
    atomic_write(os.path.join(out_dir, "benchmarks.csv"), "\n".join(csv) + "\n")
    atomic_write(os.path.join(out_dir, "benchmarks_bound.csv"), "\n".join(bound_rows(rates)) + "\n")
    print("\n".join(lines))

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--features", action="store_true",
                        help="SOURCE is `shearbench_bench --features` output: write OUT_DIR/feature_costs.md")
    parser.add_argument("source", help="Google Benchmark JSON of shearbench_bench (repetitions kept)")
    parser.add_argument("out_dir", help="the folder the tables go to")
    arguments = parser.parse_args()
    (features if arguments.features else main)(arguments.source, arguments.out_dir)
