"""LAMMPS beside this suite's kernels on one exported scene: throughput rows.

    python3 -m shearbench_reports.lammps_comparison --shearbench PATH --shearbench-lammps PATH [--n 10976]
        [--steps 2000] [--scale-n 1000188] [--out results/lammps_comparison.json]

The two programs (suite/cli/shearbench and suite/lammps/shearbench-lammps of one
build) come from the flags or, without them, from the environment variables
SHEARBENCH and SHEARBENCH_LAMMPS_DRIVER.

Exports the scene with `shearbench export-lammps`, runs it through shearbench-lammps
with LAMMPS's gran/hooke and with gran/series on 1 and 2 MPI ranks, and runs the same
scene with every registered suite kernel (except the all-pairs oracle) on 1 and 2
threads, all from the same packing for the same steps, in this one invocation (so on
one machine). Throughput is particle-steps per second of the stepping loop: LAMMPS's
"Loop time", the suite's wall_seconds (packing excluded), the best of --repeat runs
(all are kept in the JSON: on a shared machine the best is the least disturbed).
Ratios are to LAMMPS gran/hooke on 1 rank.

With --scale-n N (e.g. 1000188 = 4 * 63^3) it also runs a sheared box of N particles
through shearbench-lammps (gran/series) on 2 ranks: --scale-warmup steps, then
--scale-steps timed steps in a second `run`; it records the time per step, LAMMPS's
memory per rank and each rank's peak resident memory (/usr/bin/time), per particle.
That takes minutes at N = 10^6 on two cores. Without --scale-n, a scale_run already in
the output file is kept.
"""

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile

from shearbench_reports.files import atomic_write
from shearbench_reports.programs import SHEARBENCH, SHEARBENCH_LAMMPS, add_program_argument, resolve_program
from shearbench_reports.provenance import cpu_model, git_revision, load_average, local_timestamp


def mpi_environment():
    """This environment, with Open MPI allowed to run as root (as in a container)."""
    env = dict(os.environ)
    if os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


def mpirun_prefix(ranks):
    return [] if ranks == 1 else ["mpirun", "--oversubscribe", "-np", str(ranks)]


def last_thermo_row(text):
    """The last thermo row of the last run in a LAMMPS log, by column name."""
    names, row, in_table = [], {}, False
    for line in text.splitlines():
        if line.startswith("Step "):
            names, in_table = line.split(), True
        elif line.startswith("Loop time"):
            in_table = False
        elif in_table:
            values = line.split()
            if len(values) == len(names):
                try:
                    row = dict(zip(names, map(float, values)))
                except ValueError:
                    pass
    return row


def run_lammps(driver, folder, pair, ranks, steps):
    log = os.path.join(folder, f"log_{pair}_{ranks}.txt")
    command = mpirun_prefix(ranks) + [driver, "-in", "scene.in", "-log", log, "-screen", "none",
                                      "-var", "pair", pair, "-var", "steps", str(steps),
                                      "-var", "stress_file", f"stress_{pair}_{ranks}.txt"]
    if ranks == 2:
        command += ["-var", "px", "2", "-var", "py", "1", "-var", "pz", "1"]
    subprocess.run(command, cwd=folder, check=True, env=mpi_environment())
    text = open(log).read()
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    builds = re.search(r"Neighbor list builds = (\d+)", text)
    seconds, procs, done, atoms = float(loop.group(1)), int(loop.group(2)), int(loop.group(3)), int(loop.group(4))
    # Two history records per contact, one on each atom: records / N = 2 contacts / N.
    records = last_thermo_row(text).get("f_SHEARBENCH_CONTACT_HISTORY[3]")
    contacts = records / atoms if records is not None else None
    return {
        "engine": "lammps",
        "style": "gran/hooke (normal terms only)" if pair == "hooke" else "gran/series (series model)",
        "ranks": procs,
        "steps": done,
        "wall_seconds": seconds,
        "particle_steps_per_second": atoms * done / seconds,
        "neighbour_builds": int(builds.group(1)) if builds else None,
        "contacts_per_particle_at_end": contacts,
    }


def run_scale(shearbench, driver, args):
    folder = tempfile.mkdtemp(prefix="lammps_scale_")
    try:
        scene = ["--n", str(args.scale_n), "--phi", str(args.phi), "--ratio", str(args.ratio),
                 "--shear-rate", str(args.shear_rate), "--dt", str(args.dt), "--skin", str(args.skin),
                 "--packing-sweeps", "20", "--sample-every", "100"]
        subprocess.run([shearbench, "export-lammps", "--out", folder] + scene, check=True, capture_output=True)
        deck = open(os.path.join(folder, "scene.in")).read()
        deck = deck.replace("run             ${steps}\n", "run ${steps}\nrun ${timed_steps}\n")
        open(os.path.join(folder, "scene.in"), "w").write(deck)
        timer = ["/usr/bin/time", "-f", "peak_rss_kB %M"] if os.access("/usr/bin/time", os.X_OK) else []
        command = mpirun_prefix(2) + timer + [driver, "-in", "scene.in", "-log", "log.txt", "-screen", "none",
                                              "-var", "steps", str(args.scale_warmup),
                                              "-var", "timed_steps", str(args.scale_steps),
                                              "-var", "thermo_every", "100", "-var", "px", "2", "-var", "py", "1",
                                              "-var", "pz", "1"]
        done = subprocess.run(command, cwd=folder, check=True, env=mpi_environment(), capture_output=True,
                              text=True)
        text = open(os.path.join(folder, "log.txt")).read()
        loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
        memory = re.findall(r"Per MPI rank memory allocation \(min/avg/max\) = ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+)", text)
        builds = re.findall(r"Neighbor list builds = (\d+)", text)
        rss = [int(k) for k in re.findall(r"peak_rss_kB (\d+)", done.stdout + done.stderr)]
        seconds, ranks, steps, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2]), int(loops[-1][3])
        records = last_thermo_row(text).get("f_SHEARBENCH_CONTACT_HISTORY[3]")
        lammps_megabytes = float(memory[-1][1]) * ranks
        return {
            "engine": "lammps", "style": "gran/series (series model)", "ranks": ranks, "particles": atoms,
            "warmup_steps": args.scale_warmup, "timed_steps": steps, "seconds_per_step": seconds / steps,
            "particle_steps_per_second": atoms * steps / seconds,
            "neighbour_builds_in_timed_steps": int(builds[-1]) if builds else None,
            "contacts_per_particle_at_end": records / atoms if records is not None else None,
            "lammps_memory_bytes_per_particle": lammps_megabytes * 2**20 / atoms,
            "peak_resident_bytes_per_particle": sum(rss) * 1024 / atoms if len(rss) == ranks else None,
        }
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def run_suite(shearbench, scene_args, kernel, threads):
    command = [shearbench, "shear", "--json", "--quiet", "--kernel", kernel, "--threads", str(threads)] + scene_args
    result = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)
    return {
        "engine": "shearbench",
        "style": f"kernel {kernel} (series model)",
        "threads": threads,
        "steps": result["parameters"]["steps"],
        "wall_seconds": result["wall_seconds"],
        "particle_steps_per_second": result["particle_steps_per_second"],
        "neighbour_builds": result.get("rebuilds"),
        "mean_contacts_per_particle": result.get("mean_contacts_per_particle"),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_program_argument(parser, SHEARBENCH)
    add_program_argument(parser, SHEARBENCH_LAMMPS)
    parser.add_argument("--n", type=int, default=10976, help="particles (4 n^3 fills the fcc lattice)")
    parser.add_argument("--phi", type=float, default=0.6)
    parser.add_argument("--ratio", type=float, default=0.3, help="T_n/T_r")
    parser.add_argument("--shear-rate", type=float, default=0.01, help="gamma T_n")
    parser.add_argument("--dt", type=float, default=0.02, help="dt / T_n")
    parser.add_argument("--skin", type=float, default=0.4)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--out", default="results/lammps_comparison.json")
    parser.add_argument("--repeat", type=int, default=3, help="runs per row; the fastest is reported")
    parser.add_argument("--scale-n", type=int, default=0, help="also time a 2-rank run of this many particles")
    parser.add_argument("--scale-warmup", type=int, default=300)
    parser.add_argument("--scale-steps", type=int, default=200)
    args = parser.parse_args()
    shearbench = resolve_program(parser, args, SHEARBENCH)
    driver = resolve_program(parser, args, SHEARBENCH_LAMMPS)  # built where LAMMPS is installed: scripts/setup.sh
    load_before = load_average()  # the machine's state when the measurements start
    scene_args = ["--n", str(args.n), "--phi", str(args.phi), "--ratio", str(args.ratio),
                  "--shear-rate", str(args.shear_rate), "--dt", str(args.dt), "--steps", str(args.steps),
                  "--skin", str(args.skin), "--packing-sweeps", "100", "--sample-every", "10"]
    kernels = subprocess.run([shearbench, "kernels"], check=True, capture_output=True, text=True).stdout.split("\n")
    kernel_threads = []
    for line in kernels:
        words = line.split()
        if len(words) >= 3 and words[0] != "oracle":
            highest = int(words[2].split("..")[-1])
            kernel_threads += [(words[0], t) for t in (1, 2) if t <= highest]

    folder = tempfile.mkdtemp(prefix="lammps_comparison_")
    try:
        subprocess.run([shearbench, "export-lammps", "--out", folder] + scene_args, check=True, capture_output=True)
        def best_of(measure):
            runs = [measure() for _ in range(max(1, args.repeat))]
            best = max(runs, key=lambda row: row["particle_steps_per_second"])
            best["all_particle_steps_per_second"] = [row["particle_steps_per_second"] for row in runs]
            return best

        rows = []
        for pair in ("hooke", "series"):
            for ranks in (1, 2):
                print(f"lammps_comparison: LAMMPS {pair} on {ranks} rank(s)", file=sys.stderr)
                rows.append(best_of(lambda: run_lammps(os.path.abspath(driver), folder, pair, ranks, args.steps)))
        for kernel, threads in kernel_threads:
            print(f"lammps_comparison: kernel {kernel} on {threads} thread(s)", file=sys.stderr)
            rows.append(best_of(lambda: run_suite(shearbench, scene_args, kernel, threads)))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    scale = None
    if args.scale_n:
        print(f"lammps_comparison: {args.scale_n} particles on 2 ranks (minutes)", file=sys.stderr)
        scale = run_scale(shearbench, os.path.abspath(driver), args)
        scale["measured_at"] = local_timestamp()
    elif os.path.exists(args.out):
        try:
            scale = json.load(open(args.out)).get("scale_run")
        except (OSError, ValueError):
            scale = None

    baseline = rows[0]["particle_steps_per_second"]
    for row in rows:
        row["ratio_to_lammps_hooke_1_rank"] = row["particle_steps_per_second"] / baseline
    report = {
        "what": "throughput of LAMMPS (gran/hooke, gran/series through shearbench-lammps) and of this suite's "
                "kernels on the same exported scene, same packing, same steps, measured in one run",
        "scene": {"n": args.n, "phi": args.phi, "ratio_Tn_over_Tr": args.ratio, "shear_rate_gamma_Tn": args.shear_rate,
                  "dt_over_Tn": args.dt, "skin": args.skin, "steps": args.steps, "packing_sweeps": 100,
                  "start": "fresh packing, affine velocities, no contacts"},
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count(), "python": platform.python_version(),
                    "load_avg_before": load_before, "load_avg_after": load_average()},
        "git_revision": git_revision(shearbench),
        "measured_at": local_timestamp(),
        "repeat": args.repeat,
        "units": "particle_steps_per_second = N * steps / wall_seconds of the stepping loop",
        "rows": rows,
    }
    if scale:
        report["scale_run"] = scale
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    atomic_write(args.out, json.dumps(report, indent=2) + "\n")
    for row in rows:
        who = f"{row['engine']} {row['style']}"
        where = f"{row.get('ranks', row.get('threads'))} {'rank(s)' if 'ranks' in row else 'thread(s)'}"
        print(f"{who:55s} {where:12s} {row['particle_steps_per_second']:12.4g} particle-steps/s  "
              f"x{row['ratio_to_lammps_hooke_1_rank']:.2f}")
    if scale:
        print(f"scale: {scale['particles']} particles on {scale['ranks']} ranks: {scale['seconds_per_step']:.3g} s/step, "
              f"{scale['lammps_memory_bytes_per_particle']:.0f} B/particle (LAMMPS), "
              f"{scale['peak_resident_bytes_per_particle'] or float('nan'):.0f} B/particle (peak RSS)")


if __name__ == "__main__":
    main()
