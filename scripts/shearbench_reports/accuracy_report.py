"""The speed-versus-accuracy trade of the contact schemes.

Usage: python3 -m shearbench_reports.accuracy_report results/ [--shearbench SHEARBENCH]

Joins results/accuracy_by_step.csv and accuracy_step_orders.csv (`shearbench
accuracy`: worst relative e error over T_n/T_r in [0, 0.5] and random touch
phases, per scheme, precision and dt, and its fitted order) with results/scheme_costs.json (`shearbench_bench --schemes`: full-step
particle-steps/s of every kernel and scheme it implements, N = 10976,
phi = 0.6, one thread, dt = T_n/50). Writes results/accuracy_pareto.csv (every
choice with its cost and whether it is on its kernel's Pareto front),
results/accuracy.md (tables) and prints the cheapest choice per kernel for e
errors of 1e-2, 1e-3 and 1e-4. Kernels are listed in the registry's display
order and their precision is the registry's, both read from `SHEARBENCH kernels
--json` (the program from --shearbench, else the environment variable SHEARBENCH).

Cost of a choice = time to advance one particle by one T_n = (seconds per
particle-step) / (dt / T_n). The cost per step is measured at dt = T_n/50 and
taken as independent of dt (the contact work per step does not depend on it;
list rebuilds per step scale with dt, a few percent of a step here).
"""
import argparse
import csv
import json
import math
import os
import sys

from shearbench_reports.bench_stats import DEFAULT_MAX_SPREAD, machine_lines, medians, summaries
from shearbench_reports.files import atomic_write
from shearbench_reports.kernel_facts import kernel_facts
from shearbench_reports.programs import add_program_argument, resolve_program

TARGETS = (1e-2, 1e-3, 1e-4)
PLAIN = "exp-touch"
GOAL_SCHEME = "exp-event"
GOAL_DT = 0.02


def read_orders(path):
    """(scheme, precision) -> observed order of the worst e error, as `shearbench accuracy` fitted it."""
    orders = {}
    with open(path) as f:
        f.readline()
        for scheme, precision, order in csv.reader(f):
            orders[(scheme, precision)] = float(order)
    return orders


def read_errors(path):
    errors = {}  # (scheme, precision) -> {dt: worst e error}
    with open(path) as f:
        header = f.readline()
        assert header.startswith("scheme,precision,dt,"), header
        for row in csv.reader(f):
            scheme, precision, dt, worst = row[0], row[1], float(row[2]), float(row[3])
            errors.setdefault((scheme, precision), {})[dt] = worst
    return errors


def read_costs(path):
    with open(path) as f:
        data = json.load(f)
    costs = {}  # (kernel, scheme) -> particle-steps/s
    for name, b in medians(data).items():
        _, kernel, scheme = name.split("/")[:3]
        costs[(kernel, scheme)] = b["particle_steps_per_s"]
    return data, costs


def main(out_dir, shearbench):
    facts = {k["name"]: k for k in kernel_facts(shearbench)}
    errors = read_errors(os.path.join(out_dir, "accuracy_by_step.csv"))
    orders = read_orders(os.path.join(out_dir, "accuracy_step_orders.csv"))
    data, costs = read_costs(os.path.join(out_dir, "scheme_costs.json"))
    unknown = sorted({kernel for kernel, _ in costs} - facts.keys())
    if unknown:
        sys.exit(f"scheme_costs.json has kernels that {shearbench} does not register: {', '.join(unknown)}")
    # The registry's display order; the JSON's order is shuffled by random interleaving.
    kernels = sorted({kernel for kernel, _ in costs}, key=lambda k: facts[k]["display_order"])

    choices = []  # (kernel, scheme, precision, dt, error, cost)
    for (kernel, scheme), rate in costs.items():
        precision = facts[kernel]["precision"]
        for dt, error in sorted(errors.get((scheme, precision), {}).items()):
            cost = 1e9 / rate / dt  # ns per particle per T_n
            choices.append([kernel, scheme, precision, dt, error, cost, False])
    for kernel in kernels:
        own = sorted((c for c in choices if c[0] == kernel), key=lambda c: (c[5], c[4]))
        best = math.inf
        for c in own:  # cheapest first: on the front when more accurate than everything cheaper
            if c[4] < best:
                c[6] = True
                best = c[4]

    lines = ["kernel,scheme,precision,dt,restitution_error_worst,cost_ns_per_particle_per_Tn,pareto"]
    # Each kernel's front first, cheapest first, so a plot can draw it as one line.
    for c in sorted(choices, key=lambda c: (c[0], not c[6], c[5])):
        lines.append(f"{c[0]},{c[1]},{c[2]},{c[3]},{c[4]:.6e},{c[5]:.6g},{int(c[6])}")
    atomic_write(os.path.join(out_dir, "accuracy_pareto.csv"), "\n".join(lines) + "\n")

    md = [
        "# Speed against accuracy of the contact schemes",
        "",
        "Made by `python3 -m shearbench_reports.accuracy_report results` from `accuracy_by_step.csv` "
        "(`shearbench accuracy --out "
        "results`) and `scheme_costs.json` (`shearbench_bench --schemes`, git "
        f"{data['context'].get('git_revision')}, medians, N = 10976, phi = 0.6, 1 thread, dt = T_n/50). "
        "Error: the worst relative error of e over T_n/T_r in [0, 0.5] and 32 random touch phases. Cost: ns to "
        "advance one particle by one T_n (seconds per particle-step over dt/T_n; the cost of a step measured at "
        "dt = T_n/50). The machine is shared: cost ratios are of medians measured in one run.",
        "",
        "## Observed order of the worst e error (dt <= 0.05 T_n)",
        "",
        "| scheme | double: e error at T_n/50 | double: order | float: e error at T_n/50 | float: order |",
        "|---|---|---|---|---|",
    ]
    for scheme in sorted({s for s, _ in errors}):
        cells = []
        for precision in ("double", "float"):
            at = errors.get((scheme, precision), {}).get(GOAL_DT)
            order = orders.get((scheme, precision), math.nan)
            cells += [f"{at:.2e}" if at is not None else "-", "-" if math.isnan(order) else f"{order:.2f}"]
        md.append(f"| {scheme} | " + " | ".join(cells) + " |")
    md += [
        "",
        "Float's e error stops falling near 1e-4 and grows as dt shrinks (round-off of the float force history "
        "accumulates over more steps), so its fitted order describes that floor, not the scheme.",
        "",
        "## Cost of each scheme on each kernel (particle-steps/s, relative to the plain exp-touch)",
        "",
        *machine_lines(data["context"]),
        "",
        "Each cell: the median of the repetitions, [min-max] where they were kept (marked too wide to rank where "
        f"max/min - 1 exceeds {DEFAULT_MAX_SPREAD:.0%}), and (x) the cost relative to exp-touch on the same kernel.",
        "",
        "| kernel | " + " | ".join(s for s in sorted({s for _, s in costs})) + " |",
        "|---|" + "---|" * len({s for _, s in costs}),
    ]
    ranges = {tuple(name.split("/")[1:3]): r for name, r in summaries(data, "particle_steps_per_s").items()}
    for kernel in kernels:
        cells = []
        plain = costs.get((kernel, PLAIN))
        for scheme in sorted({s for _, s in costs}):
            rate = costs.get((kernel, scheme))
            if rate is None:
                cells.append("-")
                continue
            cell = f"{rate:.3g}"
            measured = ranges.get((kernel, scheme))
            if measured is not None and measured.has_range:
                cell += f" [{measured.min:.3g}-{measured.max:.3g}]"
                if measured.spread > DEFAULT_MAX_SPREAD:
                    cell += " **too wide to rank**"
            cells.append(f"{cell} ({plain / rate:.2f}x)" if plain else cell)
        md.append(f"| {kernel} | " + " | ".join(cells) + " |")
    md += ["", "(x) is the cost relative to exp-touch on the same kernel: time per step of the scheme over plain's.", ""]

    summary = []
    md += ["## Cheapest choice per kernel for a target e error", "",
           "| kernel | " + " | ".join(f"e error <= {t:g}" for t in TARGETS) + " |",
           "|---|" + "---|" * len(TARGETS)]
    for kernel in kernels:
        cells = []
        for target in TARGETS:
            ok = [c for c in choices if c[0] == kernel and c[4] <= target]
            if not ok:
                cells.append("none on the grid")
                continue
            c = min(ok, key=lambda c: c[5])
            cells.append(f"{c[1]}, dt = T_n/{1 / c[3]:.0f}: {c[5]:.3g} ns (error {c[4]:.1e})")
        md.append(f"| {kernel} | " + " | ".join(cells) + " |")
        summary.append(f"  {kernel:<15} " + "; ".join(f"<= {t:g}: {cell}" for t, cell in zip(TARGETS, cells)))

    goal = errors.get((GOAL_SCHEME, "double"), {})
    goal_line = (f"goal ({GOAL_SCHEME}, double): worst e error at dt = T_n/50 = {goal.get(GOAL_DT, math.nan):.2e} "
                 f"(target <= 1e-3), observed order {orders[(GOAL_SCHEME, 'double')]:.2f} (target 2), cost "
                 + ", ".join(f"{k} {costs[(k, PLAIN)] / costs[(k, GOAL_SCHEME)]:.2f}x"
                             for k in kernels if (k, GOAL_SCHEME) in costs and (k, PLAIN) in costs)
                 + " the plain scheme's (target <= 1.2x)")
    shear_path = os.path.join(out_dir, "accuracy_shear.csv")
    if os.path.exists(shear_path):
        with open(shear_path) as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(out_dir, "accuracy_shear.json")) as f:
            s = json.load(f)
        scene = (f"N = {s['n']}, phi = {s['phi']}, T_n/T_r = {s['ratio']:g}, shear rate {s['shear_rate']} / T_n, "
                 f"strain {s['strain']:g} (first {s['warmup_strain']:g} left out), kernel {s['kernel']}; reference "
                 f"{s['reference_scheme']} at dt = {s['reference_dt']}")
        md += ["", "## Sheared box: mean stresses against the reference run", "",
               f"`shearbench accuracy --shear` ({scene}). Relative difference from the reference +- its standard "
               "error (block means of each run, combined); a difference is resolved only where it exceeds about "
               "twice that.", "",
               "| scheme | dt | sigma_xz | p | wall s |", "|---|---|---|---|---|"]
        for r in rows:
            dt = float(r["dt"])
            if r["reference"] == "1":
                md.append(f"| {r['scheme']} (reference) | T_n/{1 / dt:.0f} | {float(r['shear_stress']):.4e} +- "
                          f"{float(r['shear_stress_se']):.1e} | {float(r['pressure']):.4e} +- "
                          f"{float(r['pressure_se']):.1e} | {float(r['wall_seconds']):.0f} |")
                continue
            cells = []
            for key in ("shear_stress", "pressure"):
                d, se = float(r[key + "_difference"]), float(r[key + "_difference_se"])
                flag = " **resolved**" if abs(d) > 2 * se else ""
                cells.append(f"{100 * d:+.2f}% +- {100 * se:.2f}%{flag}")
            md.append(f"| {r['scheme']} | T_n/{1 / dt:.0f} | {cells[0]} | {cells[1]} | {float(r['wall_seconds']):.0f} |")
    md += ["", "## The goal", "", goal_line, ""]
    atomic_write(os.path.join(out_dir, "accuracy.md"), "\n".join(md))
    print("speed against accuracy (results/accuracy.md): cheapest choice for a worst-case e error of")
    print("\n".join(summary))
    print(goal_line)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir", help="the folder with accuracy_by_step.csv, accuracy_step_orders.csv and "
                                        "scheme_costs.json; the tables go there too")
    add_program_argument(parser)
    arguments = parser.parse_args()
    main(arguments.out_dir, resolve_program(parser, arguments))
