#!/usr/bin/python3
"""shearbench_reports.mu_of_i_report on synthetic studies whose answer is known: points on
mu = 0.1 + 1.2 I and phi = 0.64 - 0.4 I give mu_0 = 0.1 and phi_c = 0.64 in the
linear form (and chi2/dof above 3 in the sqrt form); points above the I cut and a rate
with fewer than three points below it are left out; bad input exits with status 2
and writes nothing."""

import csv
import os
import subprocess
import sys
import tempfile

MODULE = ["-m", "shearbench_reports.mu_of_i_report"]  # PYTHONPATH=scripts (tests/CMakeLists.txt sets it)
FIELDS = ["point", "phi", "shear_rate_Tn", "inertial_number", "mu", "mu_se"]


def check(condition, message):
    if not condition:
        raise SystemExit(f"FAILED: {message}")


def write_study(folder, rows):
    with open(os.path.join(folder, "points.csv"), "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def run(*args):
    return subprocess.run([sys.executable, *MODULE, *args], capture_output=True, text=True)


def main():
    with tempfile.TemporaryDirectory() as folder:
        rows = []
        for k, inertial in enumerate([0.01, 0.02, 0.04, 0.07, 0.3]):
            mu = 0.1 + 1.2 * inertial + (0.5 if inertial > 0.1 else 0.0)  # the last one is off the law
            rows.append({"point": f"p{k}", "phi": 0.64 - 0.4 * inertial, "shear_rate_Tn": 1e-3,
                         "inertial_number": inertial, "mu": mu, "mu_se": 0.002})
        rows += [{"point": f"q{k}", "phi": 0.6, "shear_rate_Tn": 1e-4, "inertial_number": i, "mu": 0.2,
                  "mu_se": 0.01} for k, i in enumerate([0.05, 0.2])]
        write_study(folder, rows)
        done = run(folder)
        check(done.returncode == 0, f"exit {done.returncode}: {done.stderr}")
        with open(os.path.join(folder, "mu_of_I.csv")) as handle:
            fits = list(csv.DictReader(handle))
        check(len(fits) == 2, f"one rate, two forms expected, got {len(fits)} rows")
        linear = next(f for f in fits if f["form"] == "linear")
        root = next(f for f in fits if f["form"] == "sqrt")
        check(float(linear["shear_rate_Tn"]) == 1e-3, "the rate with two points below the cut must be left out")
        check(int(linear["points"]) == 4, f"the point above the I cut must be left out: {linear['points']}")
        check(abs(float(linear["mu_0"]) - 0.1) < 1e-9, f"mu_0 {linear['mu_0']}")
        check(abs(float(linear["mu_slope"]) - 1.2) < 1e-9, f"mu slope {linear['mu_slope']}")
        check(abs(float(linear["phi_c"]) - 0.64) < 1e-9, f"phi_c {linear['phi_c']}")
        check(float(root["mu_chi2_per_dof"]) > 3.0, f"the sqrt form must fit a straight line in I badly: {root}")
        check(os.path.isfile(os.path.join(folder, "mu_of_I.md")), "the Markdown table")

    with tempfile.TemporaryDirectory() as folder:
        write_study(folder, [])
        bad = run(folder, "--max-inertial=0")
        check(bad.returncode == 2 and "--max-inertial=0" in bad.stderr, f"bad cut: {bad.returncode} {bad.stderr}")
        check(sorted(os.listdir(folder)) == ["points.csv"], "a refused run must write nothing")
        missing = run(os.path.join(folder, "none"))
        check(missing.returncode == 2, "a folder without points.csv")
    print("mu_of_i_report: all checks passed")


if __name__ == "__main__":
    main()
