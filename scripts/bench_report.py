#!/usr/bin/env python3
"""Tables and plot data from Google Benchmark JSON of shearbench_bench.

Usage: scripts/bench_report.py results/benchmarks.json results/
       scripts/bench_report.py --features results/feature_costs.json results/
The first writes results/benchmarks.md (table) and results/benchmarks.csv (for
scripts/plot/benchmarks.gp); the second results/feature_costs.md. Uses the
median aggregate of each benchmark when repetitions were run, else the single
run. Speedups, efficiencies and feature costs are ratios of medians measured
in the same run.
"""
import json
import os
import sys
import tempfile


def atomic_write(path, text):
    directory = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    with os.fdopen(handle, "w") as out:
        out.write(text)
    os.replace(temporary, path)


def medians(data):
    """Benchmark name -> its median row (or its only row)."""
    rows = {}
    for b in data["benchmarks"]:
        if b.get("error_occurred"):
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"]).split("/min_time")[0].split("/real_time")[0]
        if name in rows and b.get("aggregate_name") != "median":
            continue
        rows[name] = b
    return rows


def features(source, out_dir):
    with open(source) as f:
        data = json.load(f)
    rows = medians(data)
    groups = {}
    for name, b in rows.items():
        _, feature, variant, kernel, n = name.split("/")
        groups.setdefault((feature, kernel, n), []).append((variant, b["particle_steps_per_s"]))
    lines = [
        "# Cost of each feature, switched on and off",
        "",
        f"git {data['context'].get('git_revision')}; {data['context'].get('compiler')}. Medians; phi = 0.5, "
        "T_n/T_r = 0.3, shear rate 1e-2 / T_n, dt = T_n/50, 1 thread. `model` and `shear` compare force-only "
        "evaluation at the same positions (the code alone); `shear` runs the unsheared box with the mean flow "
        "taken out of the velocities, and `unsheared_via_sheared_code` is that box at a shear rate of 1e-200 / T_n "
        "(the same numbers, but through a kernel's Lees-Edwards code: against `unsheared`, the cost of that code "
        "alone; every kernel has an unsheared instantiation); "
        "`sampling` runs the whole harness step; `neighbours_N108` compares neighbour search strategies at N = 108 "
        "(full step).",
        "",
        "| feature | kernel | N | variant | particle-steps/s | relative to the first |",
        "|---|---|---|---|---|---|",
    ]
    # The baseline first whatever order the runs came in (random interleaving shuffles them).
    order = ["series", "parallel", "sheared", "unsheared", "unsheared_via_sheared_code", "every_step", "every_100",
             "all_pairs_every_step", "all_pairs_list", "list"]
    for (feature, kernel, n), variants in sorted(groups.items()):
        variants.sort(key=lambda v: order.index(v[0]) if v[0] in order else len(order))
        base = variants[0][1]
        for variant, rate in variants:
            lines.append(f"| {feature} | {kernel} | {n.split('=')[1]} | {variant} | {rate:.3e} | {rate / base:.2f} |")
    atomic_write(os.path.join(out_dir, "feature_costs.md"), "\n".join(lines) + "\n")
    print("\n".join(lines[5:]))


def main(source, out_dir):
    with open(source) as f:
        data = json.load(f)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("error_occurred"):
            continue
        aggregate = b.get("aggregate_name")
        if b.get("run_type") == "aggregate" and aggregate != "median":
            continue
        name = b.get("run_name", b["name"])
        mode, kernel, n, phi, threads = name.split("/")[:5]
        key = (mode, kernel, int(n.split("=")[1]), float(phi.split("=")[1]), int(threads.split("=")[1]))
        # A median overrides a single iteration row of the same benchmark.
        if key in rows and aggregate != "median":
            continue
        rows[key] = b
    lines = [
        "# Kernel performance",
        "",
        f"Machine: {data['context'].get('num_cpus')} CPUs at {data['context'].get('mhz_per_cpu')} MHz; "
        f"git {data['context'].get('git_revision')}; {data['context'].get('compiler')}; "
        f"flags `{data['context'].get('cxx_flags', '').strip()}`.",
        f"Scene: {data['context'].get('scene')}.",
        "Medians of repetitions; speedup = 2-thread over 1-thread particle-steps/s in the same run.",
        "",
        "| mode | kernel | N | phi | threads | particle-steps/s | ns/contact | contacts/particle | rebuilds/1000 steps | speedup | efficiency |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    csv = ["mode,kernel,particles,phi,threads,particle_steps_per_s,ns_per_contact,speedup"]
    for key in sorted(rows, key=lambda k: (k[0], k[1], k[2], k[3], k[4])):
        mode, kernel, n, phi, threads = key
        b = rows[key]
        rate = b["particle_steps_per_s"]
        one = rows.get((mode, kernel, n, phi, 1))
        speedup = rate / one["particle_steps_per_s"] if one and threads == 2 else None
        lines.append(
            f"| {mode} | {kernel} | {n} | {phi} | {threads} | {rate:.3e} | {b['time_per_contact'] * 1e9:.1f} | "
            f"{b['contacts_per_particle']:.2f} | {b['rebuilds_per_1000_steps']:.1f} | "
            f"{'' if speedup is None else f'{speedup:.2f}'} | {'' if speedup is None else f'{speedup / threads:.0%}'} |")
        csv.append(f"{mode},{kernel},{n},{phi},{threads},{rate:.6e},{b['time_per_contact'] * 1e9:.3f},"
                   f"{'' if speedup is None else f'{speedup:.4f}'}")
    atomic_write(os.path.join(out_dir, "benchmarks.md"), "\n".join(lines) + "\n")
    atomic_write(os.path.join(out_dir, "benchmarks.csv"), "\n".join(csv) + "\n")
    print("\n".join(lines[7:]))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--features":
        features(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 3:
        main(sys.argv[1], sys.argv[2])
    else:
        sys.exit(__doc__)
