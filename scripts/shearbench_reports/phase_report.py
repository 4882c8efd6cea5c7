"""Where a full step's time goes, per kernel, size and thread count.

Usage: python3 -m shearbench_reports.phase_report PHASES.json OUT_DIR

Reads the `phases/KERNEL/N=.../phi=.../threads=...` benchmarks of
`shearbench_bench --phases` (full steps with the kernels' phase timers on, a
stress sample every 10 steps; counters: each phase's seconds per step, mean over
the threads; kernels/include/shearbench/kernels/kernel.hpp defines the phases)
and writes OUT_DIR/phases.md and OUT_DIR/phases.csv: per row the step time
(N / particle-steps per second), each phase in microseconds per step and as a
fraction of the step, the rest (the step's time outside the timed phases:
the parallel region's start and end, the harness's loop), and the share of a
multi-thread kernel's steps that its adaptive team ran on one thread
(counter serial_step_share; its phases are then one thread's). Medians over the
repetitions.
"""
import argparse
import json
import os
import statistics

from shearbench_reports.bench_stats import iteration_values, machine_lines
from shearbench_reports.files import atomic_write

PHASES = ("rebuild", "pair_loop", "net_forces", "integration", "sampling", "barrier")


def rows_of(data):
    rate = iteration_values(data, "particle_steps_per_s")
    phase = {p: iteration_values(data, f"{p}_s") for p in PHASES}
    serial = iteration_values(data, "serial_step_share")
    rows = []
    for name, rates in rate.items():
        parts = name.split("/")
        if parts[0] != "phases":
            continue
        fields = dict(part.split("=", 1) for part in parts[2:] if "=" in part)
        n = int(fields["N"])
        step_us = n / statistics.median(rates) * 1e6
        per_phase = {p: statistics.median(phase[p][name]) * 1e6 for p in PHASES}
        rest = step_us - sum(per_phase.values())
        # None where not recorded (one thread, or a file made before the counter).
        share = statistics.median(serial[name]) if serial.get(name) else None
        rows.append((parts[1], n, fields["phi"], int(fields["threads"]), step_us, per_phase, rest, share))
    rows.sort(key=lambda r: (r[1], r[3], r[0]))
    return rows


def main(source, out_dir):
    with open(source) as f:
        data = json.load(f)
    rows = rows_of(data)
    if not rows:
        raise SystemExit(f"{source}: no phases/ benchmark (run shearbench_bench --phases)")
    header = ["kernel", "N", "phi", "threads", "step_us"] + [f"{p}_us" for p in PHASES] + ["rest_us",
                                                                                          "serial_step_share"]
    csv_lines = [",".join(header)]
    md = ["# Where a full step's time goes", ""] + machine_lines(data.get("context", {})) + [
        "",
        "Full steps with the phase timers on (`shearbench_bench --phases`), a stress sample every 10 steps; each "
        "phase is the mean over the threads of the time each spent in it, in microseconds per step and as a share "
        "of the step (medians over the repetitions); `rest` is the step's time outside the timed phases; `on one "
        "thread` is the share of the steps that the adaptive team of a 2-thread kernel ran as its threads' work in "
        "turn on one thread (kernels/README.md, \"The adaptive team\").",
        "",
        "| kernel | N | phi | threads | step (us) | " + " | ".join(PHASES) + " | rest | on one thread |",
        "|---|---|---|---|---|" + "---|" * (len(PHASES) + 2),
    ]
    for kernel, n, phi, threads, step_us, per_phase, rest, share in rows:
        recorded = share is not None and threads > 1
        csv_lines.append(",".join([kernel, str(n), phi, str(threads), f"{step_us:.4g}"] +
                                  [f"{per_phase[p]:.4g}" for p in PHASES] +
                                  [f"{rest:.4g}", f"{share:.4g}" if recorded else ""]))
        cells = [f"{per_phase[p]:.3g} ({per_phase[p] / step_us:.0%})" for p in PHASES]
        md.append(f"| {kernel} | {n} | {phi} | {threads} | {step_us:.4g} | " + " | ".join(cells) +
                  f" | {rest:.3g} ({rest / step_us:.0%}) | " + (f"{share:.0%}" if recorded else "-") + " |")
    atomic_write(os.path.join(out_dir, "phases.csv"), "\n".join(csv_lines) + "\n")
    atomic_write(os.path.join(out_dir, "phases.md"), "\n".join(md) + "\n")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("source", help="Google Benchmark JSON of `shearbench_bench --phases`")
    parser.add_argument("out_dir", help="the folder phases.md and phases.csv go to")
    arguments = parser.parse_args()
    main(arguments.source, arguments.out_dir)
