"""Adds the machine state at the end of a benchmark run to its Google Benchmark JSON.

Usage: python3 -m shearbench_reports.bench_stamp FILE.json   (run right after shearbench_bench wrote it)

Google Benchmark records the load average only when a run starts (context
`load_avg`), and a benchmark cannot add context after it has run, so the main
job calls this at once after each run. It adds to the context `finished` (UTC,
ISO 8601), `load_avg_after` (/proc/loadavg: 1, 5 and 15 minutes), `cpu_model`
(/proc/cpuinfo's first `model name`) and `online_cores` (os.cpu_count()), and
rewrites the file atomically. shearbench_reports.bench_report prints them in each table's header.
"""
import argparse
import json
import os
import sys

from shearbench_reports.files import atomic_write
from shearbench_reports.provenance import cpu_model, load_average, utc_timestamp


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
    context["finished"] = utc_timestamp()
    context["load_avg_after"] = load_average()
    context["cpu_model"] = cpu_model()
    context["online_cores"] = os.cpu_count()
    atomic_write(path, json.dumps(data, indent=2) + "\n")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("file", help="the Google Benchmark JSON file to stamp (rewritten in place)")
    main(parser.parse_args().file)
