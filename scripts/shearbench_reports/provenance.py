"""Where and when a measurement was made, for the reports' headers and JSON.

One place for what the reports record about a run: the git revision the
shearbench binary was built from (its `--version`), the machine's load average
now, the CPU model, the time, and the load triple as the tables print it.
"""

import datetime
import os
import platform
import subprocess
import time


def version_lines(shearbench):
    """The lines of `shearbench --version` (program, git revision, build type, compiler, flags, openmp)."""
    return subprocess.run([shearbench, "--version"], check=True, capture_output=True, text=True).stdout.splitlines()


def git_revision(shearbench):
    """The revision the suite was built from, as `shearbench --version` names it ("unknown" if it does not)."""
    for line in version_lines(shearbench):
        if line.startswith("git revision "):
            return line.split()[-1]
    return "unknown"


def load_average():
    """The (1, 5, 15 minute) load averages now, as a list, or None where the platform has none."""
    try:
        return list(os.getloadavg())
    except OSError:
        return None


def cpu_model(cpuinfo="/proc/cpuinfo"):
    """The first `model name` of /proc/cpuinfo, else what the platform names, else "unknown"."""
    try:
        with open(cpuinfo) as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def utc_timestamp():
    """Now in UTC, ISO 8601 to the second (2026-12-17T10:30:00+00:00)."""
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def local_timestamp():
    """Now in local time with its offset (2026-12-17T10:30:00+0000)."""
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def format_load(values, missing="not recorded"):
    """A load triple as the tables print it ("0.20, 0.30, 0.40"), or `missing` when there is none."""
    return ", ".join(f"{x:.2f}" for x in values) if values else missing
