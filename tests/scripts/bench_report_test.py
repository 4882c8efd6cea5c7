#!/usr/bin/python3
"""shearbench_reports.bench_report and shearbench_reports.bench_stamp on synthetic Google Benchmark JSON
whose statistics are known: min, median and max of interleaved repetitions, the spread
flag, the ranks of kernels whose ranges overlap or not, the 2-thread speedup with its
range, the machine state in the header, and the fallback when only aggregates were kept."""

import csv
import json
import os
import subprocess
import sys
import tempfile

from shearbench_reports.bench_stats import random_interleaving  # PYTHONPATH=scripts (tests/CMakeLists.txt)

REPORT = ["-m", "shearbench_reports.bench_report"]
STAMP = ["-m", "shearbench_reports.bench_stamp"]
POINT = "N=10976/phi=0.6"

# Five repetitions each (particle-steps/s / 1e7). soa and simd overlap (3.35 to 3.4);
# aos is below both; oracle spreads 100 %, too wide to rank, and lies below aos.
RATES = {
    ("full_step", "soa", 1): [3.2, 3.0, 3.4, 3.1, 3.3],
    ("full_step", "simd", 1): [3.6, 3.35, 3.8, 3.5, 3.7],
    ("full_step", "aos", 1): [2.1, 2.0, 2.2, 2.05, 2.15],
    ("full_step", "oracle", 1): [0.7, 0.5, 1.0, 0.6, 0.8],
    ("full_step", "soa", 2): [5.4, 5.1, 5.8, 5.2, 5.6],
    ("force_only", "soa", 1): [6.0, 6.1, 6.2, 6.3, 6.4],
    ("force_only", "simd", 1): [7.0, 7.1, 7.2, 7.3, 7.4],
}
CONTEXT = {"date": "2026-12-17T10:00:00+00:00", "finished": "2026-12-17T10:30:00+00:00", "num_cpus": 2,
           "mhz_per_cpu": 2600, "load_avg": [0.2, 0.3, 0.4], "load_avg_after": [1.5, 1.25, 1.0],
           "git_revision": "abc123def456", "cpu_model": "Synthetic CPU 9000", "online_cores": 2,
           "compiler": "g++ 12.2.0", "cxx_flags": "", "scene": "synthetic",
           "benchmark_arguments": "--benchmark_repetitions=5 --benchmark_enable_random_interleaving=true "
                                  "--benchmark_out=benchmarks.json.tmp --benchmark_out_format=json"}


def name(mode, kernel, threads):
    return f"{mode}/{kernel}/{POINT}/threads={threads}/min_time:0.300/real_time"


def row(run_name, rate, run_type="iteration", aggregate=None):
    result = {"name": run_name if aggregate is None else f"{run_name}_{aggregate}", "run_name": run_name,
              "run_type": run_type, "particle_steps_per_s": rate * 1e7, "time_per_contact": 2e-8,
              "contacts_per_particle": 2.3, "rebuilds_per_1000_steps": 150.0}
    if aggregate:
        result.update(aggregate_name=aggregate, repetitions=5)
    return result


def kernel_json(aggregates_only=False, context=CONTEXT):
    rows = []
    # Each benchmark's repetitions, then its aggregates, as Google Benchmark writes them
    # (interleaved or not); a median aggregate far from the repetitions' shows which one the table used.
    for key, values in RATES.items():
        if not aggregates_only:
            rows += [row(name(*key), value) for value in values]
        median = sorted(values)[2]
        rows.append(row(name(*key), median if aggregates_only else 99.0, "aggregate", "median"))
        rows.append(row(name(*key), 0.1, "aggregate", "stddev"))
    return {"context": dict(context), "benchmarks": rows}


def run(*args, expect=0):
    result = subprocess.run([sys.executable, *args], capture_output=True, text=True)
    if result.returncode != expect:
        raise AssertionError(f"{args} exited with {result.returncode}, not {expect}: {result.stderr}")
    return result


def table_rows(markdown):
    """(mode, kernel, threads) -> the cells of that row of benchmarks.md."""
    rows = {}
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 16 and cells[0] in ("full_step", "force_only"):
            rows[(cells[0], cells[1], int(cells[4]))] = cells
    return rows


def check(condition, what):
    if not condition:
        raise AssertionError(what)


def main():
    checks = 0
    with tempfile.TemporaryDirectory() as folder:
        source = os.path.join(folder, "benchmarks.json")
        with open(source, "w") as out:
            json.dump(kernel_json(), out)
        run(*REPORT, source, folder)
        with open(os.path.join(folder, "benchmarks.md")) as f:
            markdown = f.read()
        rows = table_rows(markdown)
        soa, simd, aos, oracle = (rows[("full_step", k, 1)] for k in ("soa", "simd", "aos", "oracle"))
        # min, median, max of the repetitions, not the (deliberately wrong) median aggregate.
        check(soa[5:8] == ["3.200e+07", "3.000e+07", "3.400e+07"], f"soa median/min/max: {soa[5:8]}")
        check(simd[5:8] == ["3.600e+07", "3.350e+07", "3.800e+07"], f"simd median/min/max: {simd[5:8]}")
        checks += 1
        check(soa[8] == "13%" and oracle[8] == "100% **too wide to rank**", f"spreads: {soa[8]}, {oracle[8]}")
        checks += 1
        # soa and simd overlap: both take places 1-2 and name each other; aos and oracle are ranked.
        check(soa[9] == "1-2" and simd[9] == "1-2" and soa[10] == "simd" and simd[10] == "soa",
              f"overlapping ranks: {soa[9:11]}, {simd[9:11]}")
        check(aos[9] == "3" and aos[10] == "" and oracle[9] == "4" and oracle[10] == "",
              f"separate ranks: {aos[9:11]}, {oracle[9:11]}")
        checks += 1
        # Speedup 5.4 / 3.2 with the range 5.1 / 3.4 to 5.8 / 3.0.
        two = rows[("full_step", "soa", 2)]
        check(two[14] == "1.69 (1.50-1.93)" and two[15] == "84%", f"speedup: {two[14:16]}")
        checks += 1
        check("before the run 0.20, 0.30, 0.40, after it 1.50, 1.25, 1.00" in markdown, "load before and after")
        check("git abc123def456" in markdown and "Synthetic CPU 9000, 2 CPUs (2 online)" in markdown
              and "Run started 2026-12-17T10:00:00+00:00, finished 2026-12-17T10:30:00+00:00" in markdown,
              "revision, CPU and dates in the header")
        check("interleaved in random order" in markdown and "min, median and max of 5 repetitions" in markdown,
              "repetitions and interleaving named")
        check("not idle" not in markdown, "a quiet start is not flagged")
        check("1 of 7 rows spread wider than 15%" in markdown, "the count of too-wide rows")
        checks += 1
        with open(os.path.join(folder, "benchmarks.csv")) as f:
            table = {(r["mode"], r["kernel"], int(r["threads"])): r for r in csv.DictReader(f)}
        soa2 = table[("full_step", "soa", 2)]
        check(abs(float(soa2["particle_steps_per_s_min"]) - 5.1e7) < 1 and
              abs(float(soa2["particle_steps_per_s_max"]) - 5.8e7) < 1 and soa2["repetitions"] == "5" and
              abs(float(soa2["speedup_min"]) - 5.1 / 3.4) < 1e-4 and abs(float(soa2["speedup_max"]) - 5.8 / 3.0) < 1e-4,
              f"csv: {soa2}")
        checks += 1
        with open(os.path.join(folder, "benchmarks_bound.csv")) as f:
            bound = list(csv.DictReader(f))
        check(len(bound) == 1 and bound[0]["kernel"] == "simd" and abs(float(bound[0]["particle_steps_per_s"]) - 7.2e7) < 1,
              f"bound: the fastest force-only kernel on one thread: {bound}")
        checks += 1

        # A busy start is flagged; with aggregates only the medians come without ranges or ranks.
        busy = dict(CONTEXT, load_avg=[2.1, 2.9, 3.5])
        with open(source, "w") as out:
            json.dump(kernel_json(aggregates_only=True, context=busy), out)
        run(*REPORT, source, folder)
        with open(os.path.join(folder, "benchmarks.md")) as f:
            markdown = f.read()
        rows = table_rows(markdown)
        soa = rows[("full_step", "soa", 1)]
        check(soa[5:9] == ["3.200e+07", "", "", "not kept"] and soa[9] == "2 (by median; no ranges)",
              f"aggregates only: {soa[5:10]}")
        check("**The machine was not idle**: the 1-minute load average was 2.10 on 2 CPUs" in markdown, "busy flag")
        check("only Google Benchmark's aggregates were kept" in markdown, "aggregates-only named")
        checks += 1

        # Feature costs: a variant whose range overlaps the baseline's is not told apart; one clear of it is.
        features = {"series": [7.0, 7.1, 7.2, 7.3, 7.4], "parallel": [7.3, 7.4, 7.5, 7.6, 7.7]}
        clear = {"sheared": [5.0, 5.1, 5.2, 5.3, 5.4], "unsheared": [6.0, 6.1, 6.2, 6.3, 6.4]}
        rows = []
        for repetition in range(5):
            rows += [row(f"feature/model/{v}/soa/N=2048/min_time:0.300/real_time", x[repetition])
                     for v, x in features.items()]
            rows += [row(f"feature/shear/{v}/soa/N=10976/min_time:0.300/real_time", x[repetition])
                     for v, x in clear.items()]
        feature_source = os.path.join(folder, "feature_costs.json")
        with open(feature_source, "w") as out:
            json.dump({"context": CONTEXT, "benchmarks": rows}, out)
        run(*REPORT, "--features", feature_source, folder)
        with open(os.path.join(folder, "feature_costs.md")) as f:
            feature_md = f.read()
        check("| model | soa | 2048 | parallel | 7.500e+07 | 7.300e+07 | 7.700e+07 | 5% | 1.04 (0.99-1.10) | "
              "no: ranges overlap |" in feature_md, feature_md)
        check("| shear | soa | 10976 | unsheared | 6.200e+07 | 6.000e+07 | 6.400e+07 | 7% | 1.19 (1.11-1.28) | yes |"
              in feature_md, feature_md)
        check("after it 1.50, 1.25, 1.00" in feature_md, "feature costs: load after")
        checks += 1

        # bench_stamp adds the end of the run; a file that is not benchmark JSON exits 2, untouched.
        with open(source, "w") as out:
            json.dump({"context": {"date": "x"}, "benchmarks": []}, out)
        run(*STAMP, source)
        with open(source) as f:
            stamped = json.load(f)["context"]
        check(len(stamped["load_avg_after"]) == 3 and all(x >= 0 for x in stamped["load_avg_after"])
              and stamped["finished"].endswith("+00:00") and stamped["cpu_model"] and stamped["online_cores"] >= 1
              and stamped["date"] == "x", f"stamped context: {stamped}")
        broken = os.path.join(folder, "broken.json")
        with open(broken, "w") as out:
            out.write("[1, 2")
        result = run(*STAMP, broken, expect=2)
        with open(broken) as f:
            check(f.read() == "[1, 2" and "broken.json" in result.stderr, "bad input: named, file untouched")
        checks += 1
        check("min, median and max of 5 repetitions, interleaved in random order" in feature_md,
              "feature costs: repetitions and interleaving named")
        checks += 1

    # The interleaving is read from the recorded flags as Google Benchmark reads them.
    flags = {"--benchmark_enable_random_interleaving": True, "--benchmark_enable_random_interleaving=false": False,
             "--benchmark_enable_random_interleaving=1 --benchmark_enable_random_interleaving=no": False,
             "--benchmark_repetitions=5": False}
    for arguments, expected in flags.items():
        check(random_interleaving({"benchmark_arguments": arguments}) is expected, f"interleaving of {arguments}")
    check(random_interleaving({}) is None, "interleaving not recorded")
    checks += 1
    print(f"bench_report: {checks} checks passed")


if __name__ == "__main__":
    main()
