"""Statistics of Google Benchmark JSON shared by the benchmark reports.

bench_report (the main job's tables), bench_compare (side-by-side comparisons)
and the reports built on them read repetitions, medians, spreads, ratio ranges,
overlaps and the machine state from here, so that all say the same thing about
the same numbers. No third-party imports: the main job's python3 may lack scipy.
(The suite's time-series statistics, ported from C++, are suite_statistics.)
"""

import statistics

from shearbench_reports.provenance import format_load

# Max/min - 1 above which a benchmark's repetitions spread too wide to rank it
# against another (bench_compare's --max-spread default).
DEFAULT_MAX_SPREAD = 0.15


def base_name(row):
    """The benchmark's name without Google Benchmark's suffixes (/min_time:..., /real_time, _median)."""
    name = row.get("run_name", row["name"])
    return name.split("/min_time")[0].split("/real_time")[0]


def medians(data):
    """Benchmark name -> its median row (or its only row)."""
    rows = {}
    for b in data["benchmarks"]:
        if b.get("error_occurred"):
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = base_name(b)
        if name in rows and b.get("aggregate_name") != "median":
            continue
        rows[name] = b
    return rows


def iteration_values(data, counter, source="benchmark JSON", key=base_name):
    """key(row) -> the list of per-repetition values of `counter` (iteration rows only, errors skipped)."""
    values = {}
    for row in data.get("benchmarks", []):
        if row.get("run_type", "iteration") != "iteration" or row.get("error_occurred"):
            continue
        if counter not in row:
            raise SystemExit(f"{source}: benchmark {row.get('run_name', row['name'])} has no counter '{counter}'")
        values.setdefault(key(row), []).append(float(row[counter]))
    return values


def random_interleaving(context):
    """Whether the run interleaved its repetitions in random order, from the flags that
    kernel_bench.cpp records in the context (`benchmark_arguments`); None when not recorded.
    Google Benchmark writes a benchmark's repetitions together either way, so the
    output's order cannot tell. A flag's value is read as the library reads it
    (empty, or anything but 0/f/n/false/no/off, is true); the last one given counts."""
    arguments = context.get("benchmark_arguments")
    if arguments is None:
        return None
    enabled = False
    for argument in arguments.split():
        flag, _, value = argument.partition("=")
        if flag == "--benchmark_enable_random_interleaving":
            enabled = value.lower() not in ("0", "f", "n", "false", "no", "off")
    return enabled


class Summary:
    """min, median and max of one benchmark's repetitions; min and max are None
    when only a median aggregate was kept (--benchmark_report_aggregates_only)."""

    def __init__(self, values=None, median=None, count=None):
        if values:
            self.values = sorted(values)
            self.count = len(values)
            self.min, self.median, self.max = self.values[0], statistics.median(values), self.values[-1]
        else:
            self.values = []
            self.count = count
            self.min = self.max = None
            self.median = median

    @property
    def has_range(self):
        return self.min is not None

    @property
    def spread(self):
        return spread(self.values) if self.has_range else None


def summaries(data, counter, source="benchmark JSON"):
    """Benchmark name -> Summary of `counter`: from the repetitions where they were
    kept, else from the median aggregate (or the only row) without a range."""
    values = iteration_values(data, counter, source)
    result = {name: Summary(v) for name, v in values.items() if len(v) > 1}
    for row in data.get("benchmarks", []):
        name = base_name(row)
        if name in result or row.get("error_occurred") or counter not in row:
            continue
        if row.get("run_type") == "aggregate":
            if row.get("aggregate_name") == "median":
                result[name] = Summary(median=float(row[counter]), count=row.get("repetitions"))
        elif name in values:  # a single repetition: its value is the median, there is no range
            result[name] = Summary(median=values[name][0], count=1)
    return result


def spread(values):
    """max/min - 1 of positive values: how far the repetitions disagree."""
    return max(values) / min(values) - 1.0


def ratio_range(a, b):
    """The smallest and largest b/a over all pairs of values of the two sides."""
    return min(b) / max(a), max(b) / min(a)


def overlaps(a, b):
    """Whether the ranges min..max of two Summaries overlap (then neither can be ranked above the other)."""
    return a.min <= b.max and b.min <= a.max


def load_average(context, key="load_avg"):
    """The (1, 5, 15 minute) load averages of a context entry, or None."""
    load = context.get(key)
    return [float(x) for x in load] if load else None


def machine_lines(context):
    """Markdown sentences naming when, what and on which machine state a run was made.

    The benchmark's own context gives the start date, the load average at the
    start, the CPU count and the git revision (kernel_bench.cpp adds it);
    bench_stamp adds the end date, the load average at the end, the CPU model
    and the online cores."""
    def loads(key):
        return format_load(load_average(context, key))

    online = f" ({context['online_cores']} online)" if context.get("online_cores") is not None else ""
    lines = [
        f"Run started {context.get('date', 'unknown')}, finished {context.get('finished', 'not recorded')}; "
        f"git {context.get('git_revision', 'not recorded')}; {context.get('compiler', 'compiler not recorded')}; "
        f"flags `{context.get('cxx_flags', '').strip()}`.",
        f"Machine: {context.get('cpu_model', 'CPU model not recorded')}, {context.get('num_cpus')} CPUs{online} at "
        f"{context.get('mhz_per_cpu')} MHz; "
        f"load average (1, 5, 15 min) before the run {loads('load_avg')}, after it {loads('load_avg_after')} "
        "(the load after includes the benchmark's own threads).",
    ]
    if context.get("benchmark_arguments") is not None:
        lines.append(f"Benchmark flags: `{context['benchmark_arguments']}`.")
    # The 1-minute average decays over minutes, so it still counts the main job's step before
    # the run (and counts niced background work): only more runnable work than CPUs is flagged.
    before = load_average(context, "load_avg")
    cpus = context.get("num_cpus") or 1
    if before and before[0] > cpus:
        lines.append(f"**The machine was not idle**: the 1-minute load average was {before[0]:.2f} on {cpus} CPUs "
                     "when the run started, so other work shared the cores and the rates are below a quiet "
                     "machine's.")
    return lines
