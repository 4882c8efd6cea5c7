#!/usr/bin/python3
"""shearbench_reports.bench_compare on synthetic Google Benchmark JSON whose answer is known:
a 5 % gap in one benchmark is found (both directions), equal sides are not told apart,
and a noisy side is flagged rather than ranked."""

import json
import os
import random
import subprocess
import sys
import tempfile

MODULE = ["-m", "shearbench_reports.bench_compare"]  # PYTHONPATH=scripts (tests/CMakeLists.txt sets it)


def write_side(folder, side, factors, rounds=7, noise=0.01, seed=0):
    paths = []
    generator = random.Random(seed)
    for r in range(rounds):
        rows = []
        for name, factor in factors.items():
            value = 2e7 * factor * (1 + noise * generator.uniform(-1, 1))
            rows.append({"name": name, "run_name": name, "run_type": "iteration", "particle_steps_per_s": value})
        path = os.path.join(folder, f"{side}{r}.json")
        with open(path, "w") as out:
            json.dump({"context": {"load_avg": [0.3, 0.3, 0.3]}, "benchmarks": rows}, out)
        paths.append(path)
    return paths


def compare(*args):
    result = subprocess.run([sys.executable, *MODULE, "compare", *args], capture_output=True, text=True)
    if result.returncode != 0:
        raise AssertionError(f"bench_compare failed: {result.stderr}")
    return {line.split("|")[1].strip(): line.split("|")[-2].strip()
            for line in result.stdout.splitlines() if line.startswith("| full_step")}


def main():
    faster = "full_step/soa/N=10976/phi=0.6/threads=1/real_time"
    same = "full_step/simd/N=10976/phi=0.6/threads=1/real_time"
    with tempfile.TemporaryDirectory() as folder:
        a = write_side(folder, "a", {faster: 1.0, same: 1.0}, seed=1)
        b = write_side(folder, "b", {faster: 1.05, same: 1.0}, seed=2)
        verdicts = compare("--a", *a, "--b", *b)
        assert verdicts[faster].startswith("b faster by"), verdicts
        assert verdicts[same] == "no significant difference", verdicts
        reverse = compare("--a", *b, "--b", *a)
        assert reverse[faster].startswith("b slower by"), reverse
        noisy = write_side(folder, "n", {faster: 1.0, same: 1.0}, noise=0.3, seed=3)
        flagged = compare("--a", *a, "--b", *noisy)
        assert all(v.startswith("too noisy") for v in flagged.values()), flagged
        few = compare("--a", *a[:2], "--b", *b[:2])
        assert all(v == "too few repetitions for the test" for v in few.values()), few
        kernels = compare("--kernels", "soa", "simd", *b)
        assert list(kernels.values())[0].startswith("b slower by"), kernels  # simd is 5 % below soa in b
    print("bench_compare: 6 checks passed")


if __name__ == "__main__":
    main()
