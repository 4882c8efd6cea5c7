#!/usr/bin/env python3
"""Adds the machine state at the end of a benchmark run to its Google Benchmark JSON.

Usage: scripts/bench_stamp.py FILE.json   (run right after shearbench_bench wrote it)

Google Benchmark records the load average only when a run starts (context
`load_avg`), and a benchmark cannot add context after it has run, so the main
job calls this at once after each run. It adds to the context `finished` (UTC,
ISO 8601), `load_avg_after` (/proc/loadavg: 1, 5 and 15 minutes), `cpu_model`
(/proc/cpuinfo's first `model name`) and `online_cores` (os.cpu_count()), and
rewrites the file atomically. scripts/bench_report.py prints them in each table's header.
"""
import datetime
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_report import atomic_write  # noqa: E402


def cpu_model(cpuinfo="/proc/cpuinfo"):
    try:
        with open(cpuinfo) as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def load_average(loadavg="/proc/loadavg"):
    try:
        with open(loadavg) as f:
            return [float(x) for x in f.read().split()[:3]]
    except (OSError, ValueError):
        return None


def main(path):
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as error:
        print(f"bench_stamp.py: {path} is not a readable benchmark JSON: {error}", file=sys.stderr)
        sys.exit(2)
    if not isinstance(data, dict) or not isinstance(data.get("context"), dict):
        print(f"bench_stamp.py: {path} has no 'context' object: not Google Benchmark JSON", file=sys.stderr)
        sys.exit(2)
    context = data["context"]
    context["finished"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    context["load_avg_after"] = load_average()
    context["cpu_model"] = cpu_model()
    context["online_cores"] = os.cpu_count()
    atomic_write(path, json.dumps(data, indent=2) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
