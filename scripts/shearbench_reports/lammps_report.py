"""The LAMMPS-versus-suite comparison as one table.

Usage: python3 -m shearbench_reports.lammps_report results/lammps_comparison.json [more.json ...] results/
Each JSON (shearbench_reports.lammps_comparison) holds rows measured in one
invocation on one exported scene; the table lists them per scene with the ratio
to LAMMPS gran/hooke on one rank of the same invocation, and the 10^6-particle
2-rank run when present. Writes results/lammps_comparison.md.
"""
import argparse
import json
import os

from shearbench_reports.files import atomic_write
from shearbench_reports.provenance import format_load


def machine_line(data):
    """The revision and machine state of one invocation (older JSON lacks some: said so)."""
    machine = data.get("machine", {})

    def load(key):
        return format_load(machine.get(key))

    return (f"git {data.get('git_revision', 'not recorded')}; {machine.get('cpu', 'CPU not recorded')}, "
            f"{machine.get('cores', '?')} cores; load average (1, 5, 15 min) before {load('load_avg_before')}, "
            f"after {load('load_avg_after')}.")


def main(sources, out_dir):
    lines = ["# LAMMPS beside the suite's kernels", "",
             "Each block was measured in one invocation of `python3 -m shearbench_reports.lammps_comparison` "
             "(the main job) on one "
             "exported scene: particle-steps/s of the stepping loop, best of the repeats, and the ratio to LAMMPS "
             "gran/hooke on one rank of the same block. Ranks for LAMMPS (MPI), threads for the suite (OpenMP).", ""]
    scale = None
    for source in sources:
        with open(source) as f:
            data = json.load(f)
        s = data["scene"]
        lines += [f"## N = {s['n']}, phi = {s['phi']}, T_n/T_r = {s['ratio_Tn_over_Tr']}, "
                  f"gamma T_n = {s['shear_rate_gamma_Tn']}, dt = {s['dt_over_Tn']} T_n, {s['steps']} steps "
                  f"(best of {data['repeat']}; {data['measured_at']})", "",
                  machine_line(data), "",
                  "| engine | style | ranks or threads | particle-steps/s | all repeats (min-max) | ratio | "
                  "neighbour builds |",
                  "|---|---|---|---|---|---|---|"]
        for row in data["rows"]:
            where = f"{row['ranks']} rank(s)" if "ranks" in row else f"{row['threads']} thread(s)"
            repeats = row.get("all_particle_steps_per_second") or []
            span = f"{min(repeats):.3e}-{max(repeats):.3e}" if repeats else ""
            lines.append(f"| {row['engine']} | {row['style']} | {where} | {row['particle_steps_per_second']:.3e} | "
                         f"{span} | {row['ratio_to_lammps_hooke_1_rank']:.2f} | {row.get('neighbour_builds', '')} |")
        lines.append("")
        scale = scale or data.get("scale_run")
    if scale:
        lines += ["## Scale run through shearbench-lammps", "",
                  f"{scale['particles']} particles, {scale['style']}, {scale['ranks']} ranks: "
                  f"{scale['seconds_per_step']:.3f} s per step ({scale['particle_steps_per_second']:.3e} "
                  f"particle-steps/s) after {scale['warmup_steps']} steps of shear, "
                  f"{scale['lammps_memory_bytes_per_particle']:.0f} bytes per particle by LAMMPS's count, "
                  f"{scale['peak_resident_bytes_per_particle']:.0f} by peak resident memory.", ""]
    atomic_write(os.path.join(out_dir, "lammps_comparison.md"), "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sources", nargs="+", metavar="JSON", help="lammps_comparison output, one or more")
    parser.add_argument("out_dir", help="the folder lammps_comparison.md goes to")
    arguments = parser.parse_args()
    main(arguments.sources, arguments.out_dir)
