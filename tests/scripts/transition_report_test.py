#!/usr/bin/python3
"""shearbench_reports.transition_report on synthetic C2 series whose answer is known: a
step from 1 to 10 at strain 50 with Gaussian noise is found to leave the lower
branch (the trailing one-strain running mean above 3 L) at strain 50 + 2/9 and
to cross the midpoint 5.5 at strain 50.5, with both levels recovered; a series
without a step reads "none"; a step too late for the upper level to be measured
reads "began"; a rise before the lower window ends reads "early"; and a whole synthetic study folder gives the tables with the
points at phi = 0.521 in the Fig. 12 series, the others only in the waiting-time
table."""

import csv
import json
import os
import tempfile

import numpy as np

from shearbench_reports import transition_report  # PYTHONPATH=scripts (tests/CMakeLists.txt sets it)

SAMPLE_STRAIN = 0.01
END_STRAIN = 120.0


def step_series(step_at, lower=1.0, upper=10.0, noise=0.3, seed=1):
    strain = np.arange(1, int(round(END_STRAIN / SAMPLE_STRAIN)) + 1) * SAMPLE_STRAIN
    rng = np.random.default_rng(seed)
    c2 = np.where(strain > step_at, upper, lower) + noise * rng.standard_normal(len(strain))
    return strain, c2


def check(condition, message):
    if not condition:
        raise SystemExit(f"FAILED: {message}")


def test_step():
    strain, c2 = step_series(50.0)
    r = transition_report.detect_jump(strain, c2)
    check(r["status"] == "jumped", f"status {r['status']}")
    # The levels are means of 600 and 3000 samples (standard errors 0.012, 0.005). The running
    # mean's noise is 0.3 / sqrt(100) = 0.03, so its crossings sit within a few
    # hundredths of the noiseless ones (the running mean rises by 0.09 per 0.01 strain there).
    check(abs(r["onset_strain"] - (50.0 + 2.0 / 9.0)) < 0.05, f"onset at {r['onset_strain']}, not 50.22")
    check(abs(r["jump_strain"] - 50.5) < 0.05, f"jump at {r['jump_strain']}, not 50.5")
    check(abs(r["lower"] - 1.0) < 0.05, f"lower level {r['lower']}")
    check(abs(r["upper"] - 10.0) < 0.05, f"upper level {r['upper']}")
    check(r["upper_from"] == 90.0, f"upper level from strain {r['upper_from']}")


def test_no_step():
    strain, c2 = step_series(1e9)
    r = transition_report.detect_jump(strain, c2)
    check(r["status"] == "none" and r["onset_strain"] is None and r["jump_strain"] is None, f"no step read as {r}")


def test_late_step():
    # Onset at ~105: the upper window max(90, 105 + 20) = 125 is past the end.
    strain, c2 = step_series(105.0)
    r = transition_report.detect_jump(strain, c2)
    check(r["status"] == "began", f"late step read as {r['status']}")
    check(abs(r["onset_strain"] - (105.0 + 2.0 / 9.0)) < 0.05, f"late onset at {r['onset_strain']}")
    check(r["jump_strain"] is None, "a jump strain without an upper level")


def test_early_step():
    # A rise from 1 to 10 over strain 3 to 7: the lower window [2, 8] averages part of it, so L is
    # no lower-branch level; the point reads "early" with no waiting time.
    strain, c2 = step_series(1e9)
    c2 = c2 + np.clip((strain - 3.0) / 4.0, 0.0, 1.0) * 9.0
    r = transition_report.detect_jump(strain, c2)
    check(r["status"] == "early" and r["onset_strain"] is None and r["jump_strain"] is None, f"early rise read as {r}")


def test_short_series_refused():
    strain, c2 = step_series(50.0)
    keep = strain < 60.0
    try:
        transition_report.detect_jump(strain[keep], c2[keep])
    except ValueError as error:
        check("60" in str(error) or "59" in str(error), f"the refusal does not name the end strain: {error}")
        return
    raise SystemExit("FAILED: a series ending at strain 60 was accepted")


def write_point(study, phi, rate, seed, step_at):
    name = f"phi{phi}-e0.8-g{rate}-s{seed}"
    os.makedirs(os.path.join(study, name))
    with open(os.path.join(study, name, "summary.json"), "w") as out:
        json.dump({"parameters": {"phi": phi, "shear_rate_times_Tn": rate, "seed": seed}}, out)
    strain, c2 = step_series(step_at, lower=1e-4 * rate / 7.5e-4, upper=1e-2, noise=2e-5, seed=seed)
    with open(os.path.join(study, name, "series.csv"), "w") as out:
        out.write("step,strain,C2\n")
        for k, (s, c) in enumerate(zip(strain, c2)):
            out.write(f"{k},{s:.10g},{c:.10g}\n")
    return name


def test_study_folder():
    with tempfile.TemporaryDirectory() as study:
        jumped = write_point(study, 0.521, 7.5e-4, 1, 40.0)
        never = write_point(study, 0.521, 7.5e-4, 2, 1e9)
        other = write_point(study, 0.53, 1.5e-3, 1, 20.0)
        os.makedirs(os.path.join(study, "phi0.56-e0.8-g0.0015-s1"))  # a point still running: no summary
        transition_report.main([study])
        with open(os.path.join(study, "waiting_time.csv")) as f:
            rows = {r["point"]: r for r in csv.DictReader(f)}
        check(set(rows) == {jumped, never, other}, f"waiting-time rows {sorted(rows)}")
        check(rows[jumped]["status"] == "jumped" and abs(float(rows[jumped]["jump_strain"]) - 40.5) < 0.05,
              f"row {rows[jumped]}")
        # The paper's time unit 200 T_n: strain / (200 gamma T_n).
        check(abs(float(rows[jumped]["jump_time_200Tn"]) - float(rows[jumped]["jump_strain"]) / 0.15) < 0.01,
              "the jump time is not strain / (200 gamma T_n)")
        check(rows[never]["status"] == "none" and rows[never]["jump_strain"] == "", f"row {rows[never]}")
        with open(os.path.join(study, "fig12_C2_series.csv")) as f:
            series = list(csv.DictReader(f))
        per_point = {}
        for r in series:
            per_point[r["point"]] = per_point.get(r["point"], 0) + 1
        check(set(per_point) == {jumped, never}, f"Fig. 12 points {sorted(per_point)}")
        check(all(250 <= n <= 310 for n in per_point.values()), f"rows per point {per_point}")
        check(os.path.getsize(os.path.join(study, "fig12_C2_series.png")) > 1000, "no PNG")
        with open(os.path.join(study, "waiting_time.md")) as f:
            md = f.read()
        check(never in md.split("no onset by the end of their run:")[1].split("\n")[0],
              "the point that never jumped is not listed as such")


if __name__ == "__main__":
    test_step()
    test_no_step()
    test_late_step()
    test_early_step()
    test_short_series_refused()
    test_study_folder()
    print("transition_report: all checks passed")
