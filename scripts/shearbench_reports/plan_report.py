"""The planner's choice for every shipped scene, beside every measured alternative.

Usage: python3 -m shearbench_reports.plan_report [--shearbench SHEARBENCH] suite/scenes results/
(the program from --shearbench, else the environment variable SHEARBENCH)
Reads results/benchmarks.csv (the planner's data), runs `shearbench plan --json`
on each scene and writes results/scene_plans.md: the chosen kernel, thread count
and precision, and the measured particle-steps/s of every kernel and thread count
at the benchmark point the planner used, so the choice can be checked to be the
fastest of those valid at the scene's precision (the plan's kernel.chosen_among).
"""
import argparse
import csv
import glob
import json
import os
import subprocess

from shearbench_reports.files import atomic_write
from shearbench_reports.programs import add_program_argument, resolve_program


def main(shearbench, scenes, out_dir):
    table = os.path.join(out_dir, "benchmarks.csv")
    with open(table) as f:
        rows = [r for r in csv.DictReader(f) if r["mode"] == "full_step"]
    lines = [
        "# The planner's choices on the shipped scenes",
        "",
        f"Made by `python3 -m shearbench_reports.plan_report` from `{table}` (the main job's benchmarks). "
        "For each scene: the kernel and "
        "thread count `shearbench plan` chooses, the precision asked for (the scene's `run.precision`) and chosen, "
        "and the measured rate of every alternative at the benchmark point it used (nearest N and phi). \"Chosen is "
        "fastest\" compares it with the alternatives valid at that precision (with `auto`, float counts only when "
        "the scene allows it and it is measured more than 1.10x the fastest double kernel: suite/scenes/README.md).",
        "",
        "| scene | N | phi | chosen | precision (asked: chosen) | expected s/step | alternatives at that point "
        "(particle-steps/s) | chosen is fastest valid |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for path in sorted(glob.glob(os.path.join(scenes, "*.toml"))):
        plan = json.loads(subprocess.run([shearbench, "plan", path, "--json", "--benchmarks", table],
                                         check=True, capture_output=True, text=True).stdout)
        why = plan["kernel"]["why"]
        # "... measured at N = 108, phi = 0.5: ..." names the point.
        point_n = point_phi = None
        if "measured at N = " in why:
            tail = why.split("measured at N = ")[1]
            point_n = int(tail.split(",")[0])
            point_phi = float(tail.split("phi = ")[1].split(":")[0])
        alternatives = sorted(((float(r["particle_steps_per_s"]), r["kernel"], int(r["threads"])) for r in rows
                               if point_n is not None and int(r["particles"]) == point_n
                               and abs(float(r["phi"]) - point_phi) < 1e-9), reverse=True)
        chosen = (plan["kernel"]["name"], plan["kernel"]["threads"])
        valid = [(k, t) for _, k, t in alternatives if k in plan["kernel"]["chosen_among"]]
        best = valid[0] if valid else None
        listing = ", ".join(f"{k}/{t}: {rate:.2e}" for rate, k, t in alternatives) or "no data"
        seconds = plan["expected_seconds_per_step"]
        n = phi = ""
        with open(path) as f:
            for line in f:
                if line.startswith("count"):
                    n = line.split("=")[1].split("#")[0].strip()
                if line.startswith("volume_fraction"):
                    phi = line.split("=")[1].split("#")[0].strip()
        precision = f"{plan['precision']['requested']}: {plan['precision']['name']}"
        lines.append(f"| {plan['scene']} | {n or 2} | {phi or '-'} | {chosen[0]} on {chosen[1]} | {precision} | "
                     f"{'' if seconds is None else f'{seconds:.2e}'} | {listing} | {'yes' if best == chosen else 'NO'} |")
    atomic_write(os.path.join(out_dir, "scene_plans.md"), "\n".join(lines) + "\n")
    print("\n".join(lines[4:]))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_program_argument(parser)
    parser.add_argument("scenes", help="the folder of scene files (*.toml)")
    parser.add_argument("out_dir", help="the folder with benchmarks.csv; scene_plans.md goes there")
    arguments = parser.parse_args()
    main(resolve_program(parser, arguments), arguments.scenes, arguments.out_dir)
