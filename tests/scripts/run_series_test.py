#!/usr/bin/python3
"""shearbench_reports.run_series reads a run folder's stress series in both
formats: format 2 (stress_series.csv, what every run writes now) and format 1
(series.csv of the rheology points written before it), under format-2 column
names; format 2 wins where a folder has both; an empty C2 reads as nan; a folder
with neither is an error naming it. Against the program too: a fresh
`shearbench shear --out` folder reads back with the columns the suite's
documents name. PYTHONPATH=scripts and SHEARBENCH (tests/CMakeLists.txt)."""

import math
import os
import subprocess
import tempfile

from shearbench_reports import run_series


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def main():
    with tempfile.TemporaryDirectory() as folder:
        write(os.path.join(folder, "series.csv"),
              "step,strain,sigma_total_xx,sigma_total_xz,sigma_collisional_xz,sigma_streaming_xz,contacts_per_particle,C2\n"
              "10,0.01,-1.5,0.25,0.2,0.05,3.5,7\n")
        old = run_series.read_series(folder)
        check(sorted(old) == sorted(["step", "strain", "sigma_xx", "sigma_xz", "c_xz", "s_xz", "contacts_per_particle",
                                     "C2"]), old)
        check(old["sigma_xz"] == [0.25] and old["c_xz"] == [0.2] and old["C2"] == [7.0], old)

        write(os.path.join(folder, "stress_series.csv"),
              "step,time,strain,contacts_per_particle,sigma_xz,c_xz,s_xz,C2\n10,0.2,0.02,3.5,0.5,0.4,0.1,\n")
        new = run_series.read_series(folder)
        check(new["strain"] == [0.02], f"format 2 is preferred: {new}")
        check(math.isnan(new["C2"][0]), f"an empty C2 is nan: {new}")

    with tempfile.TemporaryDirectory() as folder:
        try:
            run_series.read_series(folder)
        except FileNotFoundError as error:
            check(folder in str(error), error)
        else:
            raise AssertionError("read a folder without a series")

        out = os.path.join(folder, "run")
        subprocess.run([os.environ["SHEARBENCH"], "shear", "--n", "32", "--steps", "40", "--sample-every", "10",
                        "--kernel", "oracle", "--quiet", "--out", out], check=True, capture_output=True)
        series = run_series.read_series(out)
        for name in ["step", "time", "strain", "contacts_per_particle", "C2"] + [
                f"{p}_{c}" for p in ("sigma", "c", "s") for c in ("xx", "yy", "zz", "xy", "xz", "yz")]:
            check(name in series and len(series[name]) == 4, (name, sorted(series)))
        # The total is the sum of its parts, and C2 = 2 a sigma_xz / (R gamma) with the command line's
        # a = 1, R = 1 / ratio = 1 / 0.3 and gamma T_n = 0.01.
        for k in range(4):
            check(math.isclose(series["sigma_xz"][k], series["c_xz"][k] + series["s_xz"][k], rel_tol=1e-8,
                               abs_tol=1e-15), k)
            check(math.isclose(series["C2"][k], 2 * series["sigma_xz"][k] * 0.3 / 0.01, rel_tol=1e-8, abs_tol=1e-15),
                  k)
    print("run_series: both formats read; format 2 preferred; the program's series has every column")


if __name__ == "__main__":
    main()
