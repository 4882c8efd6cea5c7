"""The table of scripts/bench_under_load.sh: from its folder of Google Benchmark
JSON files (LOAD-SETTING-ROUND.json, LOAD alone or loaded), for every kernel,
load and OpenMP setting, the 1-thread and 2-thread particle-steps/s and whether
2 threads are slower (bench_compare's medians, ratio range and U
test: a = 1 thread, b = 2 threads); then each setting against the program's
defaults, per kernel, load and thread count. The OpenMP settings each case ran
with (the JSON context's "openmp") are listed, so a table never hides which
environment it measured.

Usage: /usr/bin/python3 -m shearbench_reports.bench_under_load_report FOLDER [--out FILE.md] [--alpha A]
                                                                        [--max-spread S]
(Debian's python3: bench_compare's U test needs python3-scipy.)
"""

import argparse
import glob
import json
import os
import re
import sys

from shearbench_reports.bench_compare import compare_rows, load_values
from shearbench_reports.bench_stats import load_average
from shearbench_reports.files import atomic_write

COUNTER = "particle_steps_per_s"
FILE_NAME = re.compile(r"^(alone|loaded)-(.+)-(\d+)\.json$")
BENCHMARK = re.compile(r"^full_step/([^/]+)/(N=[^/]+/phi=[^/]+)/threads=(\d+)")


def cases(folder):
    """(load, setting) -> list of JSON paths, in round order."""
    found = {}
    for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
        match = FILE_NAME.match(os.path.basename(path))
        if match:
            found.setdefault((match.group(1), match.group(2)), []).append((int(match.group(3)), path))
    if not found:
        raise SystemExit(f"{folder}: no LOAD-SETTING-ROUND.json files (run scripts/bench_under_load.sh)")
    return {key: [path for _, path in sorted(paths)] for key, paths in found.items()}


def by_kernel(values):
    """(kernel, box, threads) -> values, from run_name -> values."""
    table = {}
    for name, series in values.items():
        match = BENCHMARK.match(name)
        if match:
            table[(match.group(1), match.group(2), int(match.group(3)))] = series
    return table


def context_of(paths, key):
    """The distinct values of one context entry over the runs, joined."""
    values = set()
    for path in paths:
        with open(path) as handle:
            values.add(str(json.load(handle).get("context", {}).get(key, "not recorded")))
    return "; ".join(sorted(values))


def openmp_of(paths):
    return context_of(paths, "openmp")


def machine_lines(paths):
    """When the runs ran and how busy the machine was: the first start and the
    last end (bench_stamp's `finished`), the CPU, and the 1-minute
    load average at each run's start (Google Benchmark's `load_avg`) and end
    (`load_avg_after`), as ranges over the runs."""
    contexts = []
    for path in paths:
        with open(path) as handle:
            contexts.append(json.load(handle).get("context", {}))

    def one_minute(key):
        values = [load[0] for load in (load_average(c, key) for c in contexts) if load]
        return f"{min(values):.2f} to {max(values):.2f}" if values else "not recorded"

    starts = sorted(str(c["date"]) for c in contexts if c.get("date"))
    ends = sorted(str(c["finished"]) for c in contexts if c.get("finished"))
    cpus = sorted({str(c["cpu_model"]) for c in contexts if c.get("cpu_model")})
    return [f"Runs from {starts[0] if starts else 'not recorded'} to {ends[-1] if ends else 'not recorded'}; "
            f"CPU {', '.join(cpus) if cpus else 'not recorded'}; 1-minute load average at the start of each run "
            f"{one_minute('load_avg')}, at its end {one_minute('load_avg_after')} (the benchmark's own threads "
            f"count, and the busy loop of a loaded run, which the 1-minute average still holds at the start of "
            f"the alone run after it)."]


def report(folder, alpha, max_spread):
    found = cases(folder)
    values = {key: by_kernel(load_values(paths, COUNTER)[0]) for key, paths in found.items()}
    settings = sorted({setting for _, setting in found}, key=lambda s: (s != "defaults", s))
    lines = [f"# Two threads against one, alone and under load ({COUNTER}, higher is better)", ""]
    every = [path for paths in found.values() for path in paths]
    lines.append(f"Benchmark build: git {context_of(every, 'git_revision')}; the kernels' team: "
                 f"{context_of(every, 'team')} (`--team`; not recorded before the adaptive team existed).")
    lines.append("")
    lines += machine_lines(every)
    lines.append("")
    lines.append("OpenMP settings each case ran with (from the benchmark context):")
    lines.append("")
    for (load, setting), paths in sorted(found.items()):
        lines.append(f"- {load}, {setting} ({len(paths)} rounds): {openmp_of(paths)}")
    lines += ["", "## 2 threads (b) against 1 thread (a)", ""]
    pairs = []
    for load in ("alone", "loaded"):
        for setting in settings:
            table = values.get((load, setting), {})
            for kernel, box, threads in sorted(table):
                if threads == 1 and (kernel, box, 2) in table:
                    pairs.append((f"{kernel} {box} {load} {setting}", table[(kernel, box, 1)], table[(kernel, box, 2)]))
    if pairs:
        lines += compare_rows(pairs, alpha, max_spread)[0]
    else:
        lines.append("no kernel has both thread counts")
    lines += ["", "## each setting (b) against the program's defaults (a)", ""]
    pairs = []
    for load in ("alone", "loaded"):
        base = values.get((load, "defaults"), {})
        for setting in settings:
            if setting == "defaults":
                continue
            table = values.get((load, setting), {})
            for key in sorted(base):
                if key in table:
                    kernel, box, threads = key
                    pairs.append((f"{kernel} {box} threads={threads} {load} {setting}", base[key], table[key]))
    if pairs:
        lines += compare_rows(pairs, alpha, max_spread)[0]
    else:
        lines.append("no setting besides the defaults was measured")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder")
    parser.add_argument("--out")
    parser.add_argument("--alpha", type=float, default=0.05)
    parser.add_argument("--max-spread", type=float, default=0.15)
    args = parser.parse_args()
    text = report(args.folder, args.alpha, args.max_spread)
    if args.out:
        atomic_write(args.out, text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
