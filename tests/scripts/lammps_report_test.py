#!/usr/bin/python3
"""shearbench_reports.lammps_report on synthetic comparison JSON: each block names the suite's
git revision, the CPU and the load average before and after its measurements, and
every row gives the range of its repeats; JSON from before these were recorded says so."""

import json
import os
import subprocess
import sys
import tempfile

MODULE = ["-m", "shearbench_reports.lammps_report"]  # PYTHONPATH=scripts (tests/CMakeLists.txt sets it)


def comparison(machine, revision=None):
    data = {"scene": {"n": 10976, "phi": 0.6, "ratio_Tn_over_Tr": 0.3, "shear_rate_gamma_Tn": 0.01,
                      "dt_over_Tn": 0.02, "steps": 2000},
            "machine": machine, "measured_at": "2026-12-17T10:00:00+0000", "repeat": 3,
            "rows": [{"engine": "lammps", "style": "gran/hooke", "ranks": 1, "particle_steps_per_second": 5.0e6,
                      "all_particle_steps_per_second": [4.5e6, 5.0e6, 4.8e6], "ratio_to_lammps_hooke_1_rank": 1.0},
                     {"engine": "suite", "style": "soa", "threads": 1, "particle_steps_per_second": 3.0e7,
                      "all_particle_steps_per_second": [2.9e7, 3.0e7, 2.7e7], "ratio_to_lammps_hooke_1_rank": 6.0}]}
    if revision:
        data["git_revision"] = revision
    return data


def report(data):
    with tempfile.TemporaryDirectory() as folder:
        source = os.path.join(folder, "lammps_comparison.json")
        with open(source, "w") as out:
            json.dump(data, out)
        result = subprocess.run([sys.executable, *MODULE, source, folder], capture_output=True, text=True)
        if result.returncode != 0:
            raise AssertionError(f"lammps_report failed: {result.stderr}")
        with open(os.path.join(folder, "lammps_comparison.md")) as f:
            return f.read()


def main():
    text = report(comparison({"cpu": "Synthetic CPU 9000", "cores": 2, "load_avg_before": [0.1, 0.2, 0.3],
                              "load_avg_after": [1.9, 1.0, 0.5]}, "abc123def456"))
    expected = ("git abc123def456; Synthetic CPU 9000, 2 cores; load average (1, 5, 15 min) before 0.10, 0.20, "
                "0.30, after 1.90, 1.00, 0.50.")
    assert expected in text, text
    assert "| suite | soa | 1 thread(s) | 3.000e+07 | 2.700e+07-3.000e+07 | 6.00 |" in text, text
    old = report(comparison({"cpu": "Synthetic CPU 9000", "cores": 2}))
    assert "git not recorded" in old and "before not recorded, after not recorded" in old, old
    print("lammps_report: 3 checks passed")


if __name__ == "__main__":
    main()
