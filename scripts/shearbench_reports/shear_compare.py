"""Long runs of `shearbench shear` side by side: two builds, or two thread counts.

Usage (Debian's /usr/bin/python3, which has scipy for the U test):
  python3 -m shearbench_reports.shear_compare --a SHEARBENCH_A --b SHEARBENCH_B --checkpoint FILE
      [--a-threads T] [--b-threads T] [--kernels K1,K2,...] [--rounds R] [--steps S] [--loaded] -- SCENE_ARGS...

Every round resumes a copy of FILE (a checkpoint of `shear` with SCENE_ARGS)
once per kernel and side, in a random order within the round, to step S, and
reads the summary's `invocation_particle_steps_per_second`: this invocation's
own rate, from the checkpoint on (the part of a study a kernel runs). With
--loaded, one shell busy loop runs beside each run (one other CPU-bound
process). The benchmarks (`shearbench_bench`, shearbench_reports.bench_compare) time
a few hundred steps of a fresh kernel; this times thousands, as a study runs
them, with the kernel made once.

Prints bench_compare's table for each kernel: the medians, the
ratio of medians B/A with its range over all pairs of values, the two-sided
Mann-Whitney U test's p and the verdict (too noisy where a side spreads by
more than 15 %). Exits 2 on bad input.
"""

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile

from shearbench_reports.bench_compare import compare_rows
from shearbench_reports.bench_stats import DEFAULT_MAX_SPREAD

ALPHA = 0.05


def run_once(binary, scene, checkpoint, steps, kernel, threads, loaded):
    busy = subprocess.Popen(["bash", "-c", "while :; do :; done"]) if loaded else None
    try:
        done = subprocess.run([binary, "shear", *scene, "--steps", str(steps), "--kernel", kernel, "--threads",
                               str(threads), "--checkpoint", checkpoint, "--json", "--quiet"],
                              capture_output=True, text=True)
    finally:
        if busy:
            busy.kill()
            busy.wait()
    if done.returncode != 0:
        sys.exit(f"shear_compare.py: {binary} failed ({done.returncode}): {done.stderr.strip()}")
    rate = json.loads(done.stdout)["invocation_particle_steps_per_second"]
    if rate is None:
        sys.exit(f"shear_compare.py: {binary} took no steps: is --steps above the checkpoint's step?")
    return rate


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--a", required=True)
    parser.add_argument("--b", required=True)
    parser.add_argument("--checkpoint", required=True)
    parser.add_argument("--a-threads", type=int, default=2)
    parser.add_argument("--b-threads", type=int, default=2)
    parser.add_argument("--kernels", default="aos,soa,simd,simd-float,cells-coloured")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--loaded", action="store_true")
    parser.add_argument("scene", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    scene = args.scene[1:] if args.scene[:1] == ["--"] else args.scene
    for name, value, low in (("--rounds", args.rounds, 2), ("--steps", args.steps, 1), ("--a-threads", args.a_threads, 1),
                             ("--b-threads", args.b_threads, 1)):
        if value < low:
            parser.error(f"{name} = {value}: it must be at least {low}")
    for binary in (args.a, args.b):
        if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
            parser.error(f"{binary} is not an executable")
    if not os.path.isfile(args.checkpoint):
        parser.error(f"--checkpoint {args.checkpoint}: no such file")
    kernels = args.kernels.split(",")
    sides = {"a": (args.a, args.a_threads), "b": (args.b, args.b_threads)}
    rates = {(k, s): [] for k in kernels for s in sides}
    with tempfile.TemporaryDirectory() as work:
        copy = os.path.join(work, "resume.bin")
        for _ in range(args.rounds):
            cases = list(rates)
            random.shuffle(cases)
            for kernel, side in cases:
                shutil.copyfile(args.checkpoint, copy)
                binary, threads = sides[side]
                rates[(kernel, side)].append(run_once(binary, scene, copy, args.steps, kernel, threads, args.loaded))
    print(f"A: {args.a} on {args.a_threads} thread(s); B: {args.b} on {args.b_threads} thread(s); "
          f"{args.rounds} rounds, to step {args.steps}, {'beside one busy loop' if args.loaded else 'alone'}")
    pairs = [(kernel, rates[(kernel, "a")], rates[(kernel, "b")]) for kernel in kernels]
    print("\n".join(compare_rows(pairs, ALPHA, DEFAULT_MAX_SPREAD)[0]))


if __name__ == "__main__":
    main()
