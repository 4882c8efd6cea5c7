#!/usr/bin/python3
"""shearbench_reports.bench_under_load_report on synthetic Google Benchmark JSON whose answer
is known: under load with active waiting, 2 threads at a third of 1 thread's rate
are reported slower; with the defaults, 2 threads at 1.6x are reported faster; the
active setting is reported slower than the defaults under load; and the OpenMP
settings each case ran with, the dates and the load averages appear in the table."""

import json
import os
import random
import subprocess
import sys
import tempfile

MODULE = ["-m", "shearbench_reports.bench_under_load_report"]  # PYTHONPATH=scripts (tests/CMakeLists.txt sets it)
BOX = "N=10976/phi=0.6"


def write_case(folder, load, setting, rates, openmp, rounds=6, seed=0):
    """rates: threads -> particle-steps/s; one file per round, 1 % noise."""
    generator = random.Random(seed)
    for r in range(rounds):
        rows = []
        for threads, rate in rates.items():
            name = f"full_step/simd/{BOX}/threads={threads}/real_time"
            value = rate * (1 + 0.01 * generator.uniform(-1, 1))
            rows.append({"name": name, "run_name": name, "run_type": "iteration", "particle_steps_per_s": value})
        with open(os.path.join(folder, f"{load}-{setting}-{r}.json"), "w") as out:
            context = {"openmp": openmp, "date": f"2026-01-0{r + 1}T00:00:00", "finished": f"2026-01-0{r + 1}T00:01:00",
                       "load_avg": [1.0 + r, 1.0, 1.0], "load_avg_after": [2.0 + r, 1.0, 1.0], "cpu_model": "Test CPU"}
            json.dump({"context": context, "benchmarks": rows}, out)


def row(text, label):
    for line in text.splitlines():
        if line.startswith(f"| {label} |"):
            return line.split("|")[-2].strip()
    raise AssertionError(f"no row '{label}' in:\n{text}")


def main():
    with tempfile.TemporaryDirectory() as folder:
        defaults = "OMP_WAIT_POLICY=passive (default)"
        active = "OMP_WAIT_POLICY=active (user)"
        write_case(folder, "alone", "defaults", {1: 2.4e7, 2: 4.0e7}, defaults, seed=1)
        write_case(folder, "loaded", "defaults", {1: 2.4e7, 2: 3.8e7}, defaults, seed=2)
        write_case(folder, "alone", "active", {1: 2.4e7, 2: 4.0e7}, active, seed=3)
        write_case(folder, "loaded", "active", {1: 2.4e7, 2: 0.8e7}, active, seed=4)
        result = subprocess.run([sys.executable, *MODULE, folder, "--out", os.path.join(folder, "t.md")],
                                capture_output=True, text=True)
        if result.returncode != 0:
            raise AssertionError(f"bench_under_load_report failed: {result.stderr}")
        text = result.stdout
        assert row(text, f"simd {BOX} loaded active").startswith("b slower"), text
        assert row(text, f"simd {BOX} loaded defaults").startswith("b faster"), text
        assert row(text, f"simd {BOX} threads=2 loaded active").startswith("b slower"), text
        assert row(text, f"simd {BOX} threads=1 loaded active") == "no significant difference", text
        assert f"- loaded, active (6 rounds): {active}" in text, text
        # The machine's state over the runs: first start, last end, load ranges.
        assert ("Runs from 2026-01-01T00:00:00 to 2026-01-06T00:01:00; CPU Test CPU; 1-minute load average at the "
                "start of each run 1.00 to 6.00, at its end 2.00 to 7.00") in text, text
        with open(os.path.join(folder, "t.md")) as written:
            assert written.read() == text
        # A folder without the script's files is refused, naming it.
        with tempfile.TemporaryDirectory() as empty:
            refused = subprocess.run([sys.executable, *MODULE, empty], capture_output=True, text=True)
            assert refused.returncode != 0 and empty in refused.stderr, refused.stderr
    print("ok")


if __name__ == "__main__":
    main()
