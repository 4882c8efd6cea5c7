"""The suite's statistics of a time series, computed by the suite itself.

The rules `shearbench rheology` applies to a series (reference/PHYSICS.md
section 10): the MSER-5 steady-state cut (steady_state_start), and the mean with
its blocking standard error at the Lee-Kent-Towler block length and the
integrated autocorrelation time with Sokal's window (estimate_mean). Each call
runs `shearbench analyse` (suite/analysis/statistics.cpp) on the series, so the
reports and the suite cannot disagree: there is no second copy of the rules.
The program is the one named by SHEARBENCH, or by use_program() (a report's
--shearbench); bad series raise ValueError with the program's message.

_mean and _unbiased_variance are the plain sample mean and variance, for the
reports' own arithmetic (ratios, spreads); they are not a rule of the suite.
"""

import json
import os
import subprocess
import tempfile

MSER_BATCH = 5  # the batch length of the suite's MSER rule (statistics.hpp)

_program = None


def use_program(path):
    """The shearbench binary that computes the statistics (else $SHEARBENCH)."""
    global _program
    _program = path


def _shearbench():
    path = _program or os.environ.get("SHEARBENCH", "")
    if not path:
        raise RuntimeError("suite_statistics needs the shearbench program: call use_program(PATH) or set SHEARBENCH")
    return path


def _analyse(series, steady_state):
    with tempfile.NamedTemporaryFile("w", suffix=".csv", prefix="shearbench-analyse-", delete=False) as f:
        # repr: the shortest text that reads back as the same double.
        f.write("x\n" + "".join(f"{float(v)!r}\n" for v in series))
        path = f.name
    try:
        command = [_shearbench(), "analyse", path, "--json"] + (["--steady-state"] if steady_state else [])
        done = subprocess.run(command, capture_output=True, text=True)
    finally:
        os.unlink(path)
    if done.returncode == 2:
        raise ValueError(done.stderr.strip().replace(path, "the series"))
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.strip()}")
    return json.loads(done.stdout)["columns"]["x"]


def _mean(values):
    return sum(values) / len(values)


def _unbiased_variance(values, mean):
    return sum((v - mean) * (v - mean) for v in values) / (len(values) - 1)


def estimate_mean(series):
    """{samples, mean, variance, standard_error, block_length, converged, autocorrelation_time}."""
    return _analyse(series, steady_state=False)


def steady_state_start(series, batch=MSER_BATCH):
    """The MSER-5 cut: the index of the steady state's first sample."""
    if batch != MSER_BATCH:
        raise ValueError(f"the suite's MSER rule has batches of {MSER_BATCH}, not {batch}")
    return _analyse(series, steady_state=True)["steady_state_start"]
