"""The paper's Fig. 12 and the waiting time before the jump, from a rheology study.

Usage: /usr/bin/python3 -m shearbench_reports.transition_report STUDY_DIR [OUT_DIR] [--phi 0.521]

Reads every point folder of STUDY_DIR (`shearbench rheology
suite/studies/transition.toml`) that has both summary.json and series.csv (the
per-sample series: not committed, a rerun reproduces them) and writes, into
OUT_DIR (default STUDY_DIR), new files only:

  fig12_C2_series.csv   the C2 time series of the points at phi = --phi,
                        block-averaged to about 300 rows per point
  fig12_levels.csv      the lower- and upper-branch levels of those points, each
                        with the strain window it is the mean over (for the plot)
  waiting_time.csv      per point of every phi: the two branch levels, whether
  waiting_time.md       and when C2 left the lower branch, in strain and in the
                        paper's time unit, against the shear rate

then draws fig12_C2_series.png with gnuplot (scripts/plot/transition.gp).

Units. C2 = 2 a sigma_xz / (R gamma) (dimensionless, reference/PHYSICS.md
section 7); strain = gamma t; time in the paper's unit, 200 t_N with t_N = T_n
(the reading the transition study's shear rates use: the paper's 0.15 per unit
is gamma T_n = 7.5e-4), so time_200Tn = strain / (200 gamma T_n) and the
paper's shear rate is 200 gamma T_n per unit.

The rule (stated in waiting_time.md too), on the per-sample C2 of one point:
  lower level L  the mean of C2 over strain [2, 8] (after the start's transient,
                 before the earliest jump seen in the transition study, at
                 strain ~10 at the highest rate);
  running mean   the mean of C2 over the trailing strain unit (s - 1, s];
  onset          the first strain s >= 8 at which the running mean exceeds 3 L:
                 C2 has left the lower branch (the branches differ 5 to 50 fold
                 here; a lower branch's running mean stays below 3 L);
  upper level U  the mean of C2 over strain >= max(90, onset + 20) to the end
                 of the run (the paper's "after 600 units" at its 0.15 per unit
                 is strain 90; the rise after the onset takes 10 to 30 strain
                 units here), measured when that window spans at least 10;
  jump           the first strain s >= 8 at which the running mean exceeds the
                 midpoint (L + U) / 2;
  status         "jumped" (U measured, U >= 3 L), "began" (an onset too late
                 for U to be measured by the end of the run: no jump strain),
                 "early" (the mean over strain [5, 8] above 1.5 x that over
                 [2, 5), or U < 3 L although the running mean passed 3 L: C2 was
                 already rising at strain 2 to 8, so there is no lower-branch
                 level and no waiting time is given; the jump came before strain
                 8) or "none" (no onset by the end; U is then the mean over
                 strain >= 90). A point already on the upper branch at strain 2
                 to 8 reads "none" or "early": its L is then near the upper level
                 of the points beside it.
"""
import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd

from shearbench_reports import run_series
from shearbench_reports.files import atomic_write

LOWER_WINDOW = (2.0, 8.0)  # strain
UPPER_FROM = 90.0  # strain
RISE_STRAIN = 20.0  # strain the upper level starts after the onset (the rise takes 10 to 30 here)
MIN_UPPER_STRAIN = 10.0  # strain of the upper window at least, else the upper branch is not measured
RUNNING_STRAIN = 1.0  # strain of the trailing running mean
ONSET_FACTOR = 3.0  # the onset: the running mean above ONSET_FACTOR x L
EARLY_RISE = 1.5  # the lower window's second half above this x its first: C2 already rising
ROWS_PER_POINT = 300  # about this many rows per point in the Fig. 12 table
PAPER_TIME_UNIT_TN = 200.0  # the paper's time unit, 200 t_N, with t_N = T_n
PLOT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "plot", "transition.gp")


def running_mean(strain, values, width):
    """Mean of values over the trailing strain window (s - width, s], at every sample."""
    cumulative = np.concatenate(([0.0], np.cumsum(values)))
    start = np.searchsorted(strain, strain - width, side="right")
    end = np.arange(1, len(values) + 1)
    return (cumulative[end] - cumulative[start]) / (end - start)


def first_above(strain, running, threshold, after):
    """The first strain >= after at which the running mean exceeds threshold, or None."""
    hits = np.nonzero((strain >= after) & (running > threshold))[0]
    return float(strain[hits[0]]) if len(hits) else None


def detect_jump(strain, c2):
    """The rule of the module docstring on one point's series: a dict of the levels, onset, jump, status."""
    strain = np.asarray(strain, dtype=float)
    c2 = np.asarray(c2, dtype=float)
    lower_mask = (strain >= LOWER_WINDOW[0]) & (strain <= LOWER_WINDOW[1])
    if not lower_mask.any() or strain[-1] < UPPER_FROM:
        raise ValueError(f"the series ends at strain {strain[-1]:.4g}: the rule needs strain [{LOWER_WINDOW[0]}, "
                         f"{LOWER_WINDOW[1]}] and strain up to at least {UPPER_FROM}")
    lower = float(c2[lower_mask].mean())
    running = running_mean(strain, c2, RUNNING_STRAIN)
    onset = first_above(strain, running, ONSET_FACTOR * lower, LOWER_WINDOW[1])
    end = float(strain[-1])
    upper_from = UPPER_FROM if onset is None else max(UPPER_FROM, onset + RISE_STRAIN)
    upper, jump, status = float("nan"), None, "none"
    if onset is not None:
        status = "began"
        if end - upper_from >= MIN_UPPER_STRAIN:
            status = "jumped"
    if status != "began":
        upper = float(c2[strain >= upper_from].mean())
    middle = 0.5 * (LOWER_WINDOW[0] + LOWER_WINDOW[1])
    first_half = c2[(strain >= LOWER_WINDOW[0]) & (strain < middle)].mean()
    second_half = c2[(strain >= middle) & (strain <= LOWER_WINDOW[1])].mean()
    if second_half > EARLY_RISE * first_half or (status == "jumped" and upper < ONSET_FACTOR * lower):
        # C2 rises within the lower window (lower branches here change by a
        # factor 0.6 to 1.3 between its halves), or ends within 3 L of it: the
        # rise began before strain 8, so L is no lower-branch level.
        status, onset = "early", None
    if status == "jumped":
        jump = first_above(strain, running, 0.5 * (lower + upper), LOWER_WINDOW[1])
    return {"lower": lower, "upper": upper, "upper_from": upper_from, "onset_strain": onset, "jump_strain": jump,
            "status": status, "end_strain": end}


def read_points(study_dir):
    """Every point folder with summary.json and a stress series: (id, parameters, series) sorted by phi, rate, seed."""
    points = []
    for name in sorted(os.listdir(study_dir)):
        folder = os.path.join(study_dir, name)
        summary_path, series = os.path.join(folder, "summary.json"), run_series.series_path(folder)
        if not (os.path.isfile(summary_path) and series):
            continue
        with open(summary_path) as f:
            parameters = json.load(f)["parameters"]
        series = pd.read_csv(series, usecols=["strain", "C2"])
        points.append((name, parameters, series))
    if not points:
        raise SystemExit(f"{study_dir}: no point has both summary.json and a stress series (run `shearbench "
                         "rheology` first; the series are not in git)")
    points.sort(key=lambda p: (p[1]["phi"], p[1]["shear_rate_times_Tn"], p[1]["seed"]))
    return points


def paper_time(strain, rate_tn):
    return None if strain is None else strain / (PAPER_TIME_UNIT_TN * rate_tn)


def field(value, digits=6):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def block_average(series):
    """Consecutive blocks of about len/ROWS_PER_POINT samples: the mean strain and C2 of each, and its size."""
    block = max(1, math.ceil(len(series) / ROWS_PER_POINT))
    groups = series.groupby(np.arange(len(series)) // block)
    return groups["strain"].mean().to_numpy(), groups["C2"].mean().to_numpy(), groups.size().to_numpy()


def is_phi(value, phi):
    return abs(value - phi) <= 1e-9 * abs(phi)


def write_fig12(points, results, phi, out_dir):
    series_rows = ["point,phi,shear_rate_Tn,shear_rate_per_200Tn,seed,strain,time_200Tn,C2,samples"]
    level_rows = ["point,shear_rate_Tn,seed,branch,strain_from,strain_to,C2"]
    used = []
    for (name, p, series), r in zip(points, results):
        if not is_phi(p["phi"], phi):
            continue
        used.append(name)
        rate = p["shear_rate_times_Tn"]
        strain, c2, sizes = block_average(series)
        for s, c, n in zip(strain, c2, sizes):
            series_rows.append(",".join([name, field(p["phi"]), field(rate), field(PAPER_TIME_UNIT_TN * rate),
                                         str(p["seed"]), field(s), field(paper_time(s, rate)), field(c), str(n)]))
        level_rows.append(f"{name},{field(rate)},{p['seed']},lower,{LOWER_WINDOW[0]},{LOWER_WINDOW[1]},"
                          f"{field(r['lower'])}")
        if not math.isnan(r["upper"]):
            level_rows.append(f"{name},{field(rate)},{p['seed']},upper,{field(r['upper_from'])},"
                              f"{field(r['end_strain'])},{field(r['upper'])}")
    if not used:
        raise SystemExit(f"no point at phi = {phi} has a series.csv")
    atomic_write(os.path.join(out_dir, "fig12_C2_series.csv"), "\n".join(series_rows) + "\n")
    atomic_write(os.path.join(out_dir, "fig12_levels.csv"), "\n".join(level_rows) + "\n")
    return used


WAITING_COLUMNS = ("point,phi,shear_rate_Tn,shear_rate_per_200Tn,seed,end_strain,C2_lower,C2_upper,upper_from_strain,"
                   "upper_over_lower,"
                   "status,onset_strain,onset_time_200Tn,jump_strain,jump_time_200Tn")


def waiting_rows(points, results):
    rows = []
    for (name, p, _), r in zip(points, results):
        rate = p["shear_rate_times_Tn"]
        rows.append([name, field(p["phi"]), field(rate), field(PAPER_TIME_UNIT_TN * rate), str(p["seed"]),
                     field(r["end_strain"]), field(r["lower"]), field(r["upper"]),
                     field(r["upper_from"], 4) if r["status"] != "began" else "", field(r["upper"] / r["lower"], 3),
                     r["status"], field(r["onset_strain"], 4), field(paper_time(r["onset_strain"], rate), 4),
                     field(r["jump_strain"], 4), field(paper_time(r["jump_strain"], rate), 4)])
    return rows


def markdown(rows, used, phi):
    lines = [
        "# Waiting time before the jump to the upper branch",
        "",
        "Made by `python3 -m shearbench_reports.transition_report STUDY_DIR` from each point's series.csv. C2 = 2 a sigma_xz / (R gamma);",
        "strain = gamma t; time in the paper's unit 200 T_n (t_N = T_n), i.e. strain / (200 gamma T_n).",
        "",
        f"Rule: lower level L = mean C2 over strain [{LOWER_WINDOW[0]:g}, {LOWER_WINDOW[1]:g}]; running mean over the "
        f"trailing {RUNNING_STRAIN:g} strain unit. **Onset**: the first strain >= {LOWER_WINDOW[1]:g} at which the "
        f"running mean exceeds {ONSET_FACTOR:g} L (C2 has left the lower branch). Upper level U = mean over strain >= "
        f"max({UPPER_FROM:g}, onset + {RISE_STRAIN:g}) to the end, measured when that spans at least "
        f"{MIN_UPPER_STRAIN:g} strain units. **Jump**: the first strain >= {LOWER_WINDOW[1]:g} at which the running "
        f"mean exceeds (L + U) / 2. Status: `jumped` (U measured, U >= {ONSET_FACTOR:g} L), `began` (an onset too "
        f"late to measure U by the end of the run), `early` (the mean over the second half of the lower window above "
        f"{EARLY_RISE:g} x that over its first, or U < {ONSET_FACTOR:g} L: C2 was already rising at strain "
        f"{LOWER_WINDOW[0]:g} to {LOWER_WINDOW[1]:g}, so L is no lower-branch level and the jump came before strain "
        f"{LOWER_WINDOW[1]:g}; no waiting time given), `none` (no onset by the end; U is then the mean over strain >= "
        f"{UPPER_FROM:g}).",
        "",
        "| phi | gamma T_n | per 200 T_n | seed | L | U | U from strain | U/L | status | onset strain | onset time "
        "| jump strain | jump time |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append("| " + " | ".join(r[1:5] + r[6:]) + " |")
    never = [r[0] for r in rows if r[10] == "none"]
    began = [r[0] for r in rows if r[10] == "began"]
    early = [r[0] for r in rows if r[10] == "early"]
    lines += ["", f"Points with no onset by the end of their run: {', '.join(never) if never else 'none'}.",
              f"Points already rising at strain {LOWER_WINDOW[0]:g} to {LOWER_WINDOW[1]:g} (jump before strain "
              f"{LOWER_WINDOW[1]:g}, no waiting time measured): {', '.join(early) if early else 'none'}.",
              f"Points whose jump began but did not reach the upper branch: {', '.join(began) if began else 'none'}.",
              "", f"The Fig. 12 series (fig12_C2_series.csv, .png) are those of phi = {phi:g}: {', '.join(used)}.", ""]
    return "\n".join(lines)


def plot(out_dir):
    env = dict(os.environ)
    subprocess.run(["gnuplot", "-e", f"dir='{out_dir}'", PLOT], check=True, env=env)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study_dir", help="the transition study's output folder")
    parser.add_argument("out_dir", nargs="?", help="where the new files go (default: the study folder)")
    parser.add_argument("--phi", type=float, default=0.521, help="the volume fraction of the Fig. 12 series")
    arguments = parser.parse_args(argv)
    study_dir, phi = arguments.study_dir, arguments.phi
    out_dir = arguments.out_dir or study_dir
    if not os.path.isdir(out_dir):
        raise SystemExit(f"{out_dir}: no such folder")
    points = read_points(study_dir)
    results = []
    for name, _, series in points:
        try:
            results.append(detect_jump(series["strain"], series["C2"]))
        except ValueError as error:
            raise SystemExit(f"{name}: {error}")
    used = write_fig12(points, results, phi, out_dir)
    rows = waiting_rows(points, results)
    atomic_write(os.path.join(out_dir, "waiting_time.csv"),
                 WAITING_COLUMNS + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
    atomic_write(os.path.join(out_dir, "waiting_time.md"), markdown(rows, used, phi))
    plot(out_dir)
    print(f"{len(points)} points read, {len(used)} at phi = {phi:g} in the Fig. 12 series; "
          f"tables and fig12_C2_series.png in {out_dir}")


if __name__ == "__main__":
    main(sys.argv[1:])
