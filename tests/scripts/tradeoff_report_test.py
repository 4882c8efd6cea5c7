#!/usr/bin/python3
"""shearbench_reports.tradeoff_report on synthetic point summaries whose answer is known:
seeds are combined with the standard error of their scatter, a variant whose C2
sits 10 combined standard errors off the reference is resolved (and not
recommended) while a variant equal to the reference up to noise is not (and is
the default the md gives, being the cheapest such), a study without the
reference variant is refused, and so is a run that names no shearbench (neither
--shearbench nor SHEARBENCH: status 2, both named). The program, which gives
each kernel's precision, comes from the environment variable SHEARBENCH
(tests/CMakeLists.txt sets it, and PYTHONPATH=scripts)."""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile

MODULE = ["-m", "shearbench_reports.tradeoff_report"]

# Four seeds' offsets: mean 0, sample variance 10/3, so the
# standard error of the mean of (x + offset x spread) is sqrt(5/6) x spread.
OFFSETS = (-2.0, -1.0, 1.0, 2.0)
SPREAD = 1e-4


def write_point(folder, dt, scheme, kernel, seed, c2):
    name = f"phi0.5-dt{dt}-{scheme}-{kernel}-s{seed}"
    os.makedirs(os.path.join(folder, name))
    summary = {
        "parameters": {"phi": 0.5, "dt": dt, "scheme": scheme, "kernel": kernel, "seed": seed, "restitution": 0.8,
                       "shear_rate_times_Tn": 2.5e-3, "n": 108, "strain": 20.0},
        "effective_viscosity": {"C2": c2, "standard_error": SPREAD},
        "dimensionless": {"pressure": 3.0 + c2, "shear_stress": 20.0},
        "anisotropy": {"N1_over_p": -0.2, "N2_over_p": -0.1},
        "steady_state": {"from_strain": 2.0},
        "cost": {"particle_steps": 108 * 20.0 / (2.5e-3 * dt), "wall_seconds": 1.0},
    }
    with open(os.path.join(folder, name, "summary.json"), "w") as out:
        json.dump(summary, out)


def run(folder, env=None):
    return subprocess.run([sys.executable, *MODULE, folder], capture_output=True, text=True, env=env)


def main():
    se = SPREAD * math.sqrt(5.0 / 6.0)
    with tempfile.TemporaryDirectory() as folder:
        variants = {(0.01, "exp-event", "soa"): 0.02,         # the reference
                    (0.02, "exp-touch", "soa"): 0.02,         # the same up to noise
                    (0.04, "exp-touch", "simd-float"): 0.02 + 10 * math.sqrt(2) * se}  # 10 combined SE off
        for (dt, scheme, kernel), c2 in variants.items():
            for seed, offset in enumerate(OFFSETS, start=1):
                # Seed-dependent noise in a different order per variant, so
                # equal means do not come from equal series.
                shift = OFFSETS[(seed + int(dt * 100)) % len(OFFSETS)] if scheme == "exp-touch" else offset
                write_point(folder, dt, scheme, kernel, seed, c2 + shift * SPREAD)
        result = run(folder)
        assert result.returncode == 0, result.stderr
        with open(os.path.join(folder, "tradeoff.csv")) as f:
            rows = {(float(r["dt"]), r["scheme"], r["precision"]): r for r in csv.DictReader(f)}
        ref = rows[(0.01, "exp-event", "double")]
        assert ref["reference"] == "1", ref
        assert math.isclose(float(ref["C2"]), 0.02, rel_tol=1e-9), ref["C2"]
        assert math.isclose(float(ref["C2_se"]), se, rel_tol=1e-6), (ref["C2_se"], se)
        same = rows[(0.02, "exp-touch", "double")]
        assert abs(float(same["C2_z"])) < 1e-6, same["C2_z"]
        assert math.isclose(float(same["cost_relative_to_reference"]), 0.5), same["cost_relative_to_reference"]
        off = rows[(0.04, "exp-touch", "float")]
        assert math.isclose(float(off["C2_z"]), 10.0, rel_tol=1e-6), off["C2_z"]
        with open(os.path.join(folder, "tradeoff.md")) as f:
            md = f.read()
        clean = md.split("largest dt first:")[1]
        assert "T_n/50 exp-touch double" in clean, md
        assert "T_n/25 exp-touch float" not in clean, md
        assert "T_n/25 exp-touch float: C2 +" in md, md
        # The cheapest variant not resolved from the reference is the default.
        assert "**dt = T_n/50, exp-touch, double**" in md, md

        for name in os.listdir(folder):
            if name.startswith("phi0.5-dt0.01-"):
                os.remove(os.path.join(folder, name, "summary.json"))
        refused = run(folder)
        assert refused.returncode != 0 and "reference variant" in refused.stderr, refused.stderr

        unnamed = run(folder, env={k: v for k, v in os.environ.items() if k != "SHEARBENCH"})
        assert unnamed.returncode == 2, (unnamed.returncode, unnamed.stderr)
        assert "--shearbench" in unnamed.stderr and "SHEARBENCH" in unnamed.stderr, unnamed.stderr
    print("tradeoff_report: seeds combined, a 10-SE difference resolved, an equal variant not, no reference refused, "
          "no program refused")


if __name__ == "__main__":
    main()
