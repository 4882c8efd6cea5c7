#!/usr/bin/python3
"""shearbench_reports.lammps_observables on synthetic runs (`--from`): both engines' files are
written from known correlated series (AR(1) about known means, after a known transient), in
each engine's own convention (the suite's stress_series.csv tension positive, LAMMPS's stress
file the momentum flux, compression positive, with its step-0 row). Checks: the means come
back with the suite's sign convention on both sides; the blocking error matches the AR(1)'s
exact one; the transient is cut and both sides averaged over the same steps; z is the
difference over the combined error; a known offset on one component is found in exactly the
observables that contain it; runs that share their first half are reported as tracking until
the step where they part; a slow drift is found between the window's halves; bad input exits
with status 2 and writes nothing. And the statistics it uses
(shearbench_reports.suite_statistics, through `shearbench analyse`) give known answers on
constructed series and, on a small rheology point's stress series, the numbers of that
point's summary.json (argument: the shearbench program). PYTHONPATH=scripts (tests/CMakeLists.txt sets it)."""

import json
import math
import os
import random
import subprocess
import sys
import tempfile

from shearbench_reports import run_series, suite_statistics

MODULE = ["-m", "shearbench_reports.lammps_observables"]

SAMPLES, EVERY, TRANSIENT = 2000, 10, 200  # samples, steps between them, transient (samples)
RHO = 0.8  # AR(1) coefficient: tau = (1 + rho) / (2 (1 - rho)) = 4.5 samples
# Tension-positive means (xx yy zz xy xz yz) of the collisional and streaming parts.
COLLISIONAL = [-2.5e-3, -2.0e-3, -2.3e-3, 0.0, 2.0e-3, 0.0]
STREAMING = [-7.0e-4, -5.0e-4, -6.0e-4, 0.0, 1.7e-4, 0.0]
NOISE = 0.05  # standard deviation of every component, relative to its part's largest mean
SCENE = {"n": 108000, "phi": 0.5, "model": "series", "ratio_Tn_over_Tr": 0.3, "shear_rate_gamma_Tn": 0.1,
         "shear_rate": 0.1, "dt_over_Tn": 0.02, "dt": 0.02, "steps": SAMPLES * EVERY, "strain": 40.0,
         "sample_every": EVERY, "skin": 0.4, "seed": 1, "packing_sweeps": 100, "radius": 1.0, "mass": 1.0,
         "stiffness": 1.0, "dashpot": 1.0 / 0.3, "start": "synthetic"}
RUN = {"commands": {"lammps": "synthetic", "suite": "synthetic"},
       "lammps": {"style": "gran/series", "ranks": 2, "process_wall_seconds": 1.0, "loop_line": "synthetic"},
       "suite": {"kernel": "soa", "threads": 2, "process_wall_seconds": 1.0, "stepping_wall_seconds": 1.0},
       "load_avg_before": [0.1, 0.2, 0.3], "load_avg_after": [0.4, 0.5, 0.6], "measured_at": "synthetic"}


def ar1(rng, n, sigma):
    x, out = rng.gauss(0.0, 1.0), []
    for _ in range(n):
        x = RHO * x + math.sqrt(1.0 - RHO * RHO) * rng.gauss(0.0, 1.0)
        out.append(sigma * x)
    return out


def synthetic_run(seed, offset=None, ramp=0.0):
    """{step: (sigma_c[6], sigma_s[6])}: AR(1) noise about the means, plus a transient that decays
    over the first TRANSIENT samples (the stresses start at zero). offset = (part, component, value)."""
    rng = random.Random(seed)
    noise = {}
    for part, means in ((0, COLLISIONAL), (1, STREAMING)):
        scale = NOISE * max(abs(m) for m in means)
        noise[part] = [ar1(rng, SAMPLES, scale) for _ in range(6)]
    samples = {}
    for k in range(SAMPLES):
        rows = []
        for part, means in ((0, COLLISIONAL), (1, STREAMING)):
            start = max(0.0, 1.0 - k / TRANSIENT) ** 2  # the stress grows from 0 over the transient
            rows.append([m * (1.0 - start) + noise[part][c][k] for c, m in enumerate(means)])
        if offset:
            rows[offset[0]][offset[1]] += offset[2]
        rows[0][4] += ramp * k / SAMPLES  # a slow drift of the collisional sigma_xz
        samples[(k + 1) * EVERY] = (rows[0], rows[1])
    return samples


def write_run(folder, lammps, suite):
    os.makedirs(os.path.join(folder, "lammps"))
    os.makedirs(os.path.join(folder, "suite"))
    with open(os.path.join(folder, "run.json"), "w") as out:
        json.dump({"scene": SCENE, "git_revision": "abc123def456", "run": RUN}, out)
    with open(os.path.join(folder, "lammps", "stress.txt"), "w") as out:
        out.write("# Time-averaged data for fix stress\n# TimeStep c_pvir[1] ...\n")
        out.write("0" + " 0" * 12 + "\n")  # fix ave/time writes the start too
        for step, (c, s) in sorted(lammps.items()):
            out.write(f"{step}" + "".join(f" {-v:.17g}" for v in c + s) + "\n")  # momentum flux: -sigma
    with open(os.path.join(folder, "suite", "stress_series.csv"), "w") as out:
        out.write("step,time,strain,contacts_per_particle," + ",".join(
            f"{p}_{c}" for p in "cs" for c in ("xx", "yy", "zz", "xy", "xz", "yz")) + "\n")
        for step, (c, s) in sorted(suite.items()):
            out.write(f"{step},{step * 0.02:.10g},{step * 0.002:.10g},1.5," + ",".join(f"{v:.10g}" for v in c + s)
                      + "\n")


def analyse(lammps, suite):
    with tempfile.TemporaryDirectory() as folder:
        source = os.path.join(folder, "runs")
        write_run(source, lammps, suite)
        out = os.path.join(folder, "out", "observables.json")
        result = subprocess.run([sys.executable, *MODULE, "--from", source, "--out", out], capture_output=True,
                                text=True)
        if result.returncode != 0:
            raise AssertionError(f"lammps_observables failed: {result.stderr}")
        with open(os.path.join(folder, "out", "observables.md")) as f:
            md = f.read()
        with open(out) as f:
            return json.load(f), md


def rows_of(report):
    return {r["observable"]: r for r in report["rows"]}


def check_independent_runs():
    # A known offset on LAMMPS's collisional sigma_xx only: 1e-4, about 8 combined errors.
    delta = 1e-4
    report, md = analyse(synthetic_run(1, offset=(0, 0, delta)), synthetic_run(2))
    rows = rows_of(report)
    window = report["steady_window"]
    # MSER cuts where the transient's remaining bias sinks below the noise (here 3 % of the mean).
    assert TRANSIENT * EVERY * 0.6 <= window["from_step"] <= SAMPLES * EVERY / 2, window
    assert window["samples"] == SAMPLES - window["from_step"] // EVERY + 1, window
    # Means with the suite's sign on both sides (a lost sign on LAMMPS's side fails here).
    for name, expected in (("sigma_xz", COLLISIONAL[4] + STREAMING[4]), ("sigma_yy", COLLISIONAL[1] + STREAMING[1]),
                           ("sigma_zz (streaming)", STREAMING[2])):
        for side in ("lammps", "suite"):
            e = rows[name][side]
            assert abs(e["mean"] - expected) < 4 * e["standard_error"], (name, side, e, expected)
    # The blocking error against the AR(1)'s exact one: var(mean) = s^2 (1 + rho) / ((1 - rho) n).
    n = window["samples"]
    sigma = NOISE * max(abs(m) for m in COLLISIONAL)
    exact = sigma * math.sqrt((1 + RHO) / ((1 - RHO) * n))
    se = rows["sigma_xz (collisional)"]["suite"]["standard_error"]
    assert 0.7 * exact < se < 1.3 * exact, (se, exact)
    tau = rows["sigma_xz (collisional)"]["suite"]["autocorrelation_time"]
    assert 0.6 * 4.5 < tau < 1.4 * 4.5, tau
    # z is the difference over the combined error.
    for r in report["rows"]:
        a, b = r["lammps"], r["suite"]
        combined = math.hypot(a["standard_error"], b["standard_error"])
        assert math.isclose(r["z"], (a["mean"] - b["mean"]) / combined, rel_tol=1e-9), r
        assert r["agree_within_2_se"] == (abs(r["z"]) < 2.0), r
    # The offset is found where it enters (collisional and total sigma_xx, the pressures, P_xx,
    # N1/p), at about its size, and nowhere else.
    touched = {"sigma_xx", "sigma_xx (collisional)", "pressure", "pressure (collisional)",
               "P_xx / (rho_p d^2 gamma^2)", "p / (rho_p d^2 gamma^2)", "N1 / p = (sigma_xx - sigma_zz) / p"}
    z_offset = rows["sigma_xx (collisional)"]["z"]
    expected_z = delta / rows["sigma_xx (collisional)"]["combined_standard_error"]
    assert abs(z_offset - expected_z) < 3.0 and expected_z > 5.0, (z_offset, expected_z)
    assert math.isclose(rows["sigma_xx (collisional)"]["difference"], delta, rel_tol=0.5), rows["sigma_xx (collisional)"]
    for name, r in rows.items():
        if name in touched:
            assert not r["agree_within_2_se"], r
        elif name not in ("sigma_xz / p",):  # the ratio to p carries a small share of the offset
            assert abs(r["z"]) < 4.0, r
    # Independent runs: uncorrelated, the paired error about the combined one.
    assert abs(report["trajectories"]["window_correlation_sigma_xz"]) < 0.2, report["trajectories"]
    paired = rows["sigma_xz"]["paired"]["standard_error"] / rows["sigma_xz"]["combined_standard_error"]
    assert 0.7 < paired < 1.3, paired
    assert "sigma_xx (collisional)" in report["verdict"] and "| sigma_xx (collisional) |" in md, report["verdict"]
    # Stationary series: no drift between the window's halves.
    for engine in ("lammps", "suite"):
        for name, drift in window["stationarity"][engine].items():
            assert abs(drift["z"]) < 3.0, (engine, name, drift)
    assert "git abc123def456" in md and "before 0.10, 0.20, 0.30, after 0.40, 0.50, 0.60" in md, md


def check_tracking_runs():
    # LAMMPS follows the suite's trajectory to round-off for the first half, then its own.
    suite, other = synthetic_run(3), synthetic_run(4)
    parting = (SAMPLES // 2 + 1) * EVERY
    lammps = {}
    for step, (c, s) in suite.items():
        if step < parting:
            lammps[step] = ([v * (1 + 1e-13) for v in c], [v * (1 + 1e-13) for v in s])
        else:
            lammps[step] = other[step]
    report, _ = analyse(lammps, suite)
    tracking = report["trajectories"]
    assert tracking["first_step_apart_1e-6"] == parting == tracking["first_step_apart_0.1"], tracking
    assert 0.2 < tracking["window_correlation_sigma_xz"] < 0.8, tracking
    rows = rows_of(report)
    # Correlated runs: the paired error is below the combined one, which assumes independence.
    assert rows["sigma_xz"]["paired"]["standard_error"] < 0.9 * rows["sigma_xz"]["combined_standard_error"], rows
    assert all(r["agree_within_2_se"] for r in report["rows"]), [r["observable"] for r in report["rows"]]


def check_drift():
    # A ramp of 10 % of sigma_xz over the run on LAMMPS's side: found as a drift there only.
    report, md = analyse(synthetic_run(5, ramp=2e-4), synthetic_run(6))
    drift = report["steady_window"]["stationarity"]
    assert drift["lammps"]["sigma_xz"]["z"] > 4.0, drift
    assert abs(drift["suite"]["sigma_xz"]["z"]) < 3.0, drift
    assert "drift (|z| >= 2) in lammps sigma_xz" in md, md


def check_statistics_port():
    # The suite's rules (through `shearbench analyse`) on small series whose answers follow from the definitions.
    assert suite_statistics.steady_state_start([10.0] * 20 + [1.0, 2.0] * 40) == 20
    constant = suite_statistics.estimate_mean([3.0] * 16)
    assert constant["standard_error"] == 0.0 and constant["converged"] and constant["block_length"] == 1
    white = suite_statistics.estimate_mean([1.0, -1.0] * 4)  # anticorrelated: blocks of 2 are constant
    assert [round(x, 12) for x in (white["mean"], white["variance"])] == [0.0, round(8 / 7, 12)], white
    for bad in ([1.0] * 7, [1.0] * 7 + [math.nan]):
        try:
            suite_statistics.estimate_mean(bad)
        except ValueError:
            continue
        raise AssertionError(f"estimate_mean accepted {bad}")


STUDY = """name = "port-check"
kind = "shear"
[particles]
count = 108
volume_fraction = 0.3
packing_sweeps = 100
[contact]
model = "series"
stiffness = 1.0
restitution = 0.6
[flow]
shear_rate = 0.1
[time]
dt = 0.02
steps = 100
[sampling]
profile_bins = 9
[run]
kernel = "soa"
threads = 1
output = "out"
[study]
volume_fractions = [0.3]
restitutions = [0.6]
shear_rates = [0.1]
seeds = [1]
strain = 20.0
sample_strain = 0.02
window_strain = 5.0
"""


def check_port_against_the_suite(shearbench):
    # One small rheology point (N = 108, strain 20, under a second): the statistics, applied to the
    # point's stress series, must give the suite's own steady-state cut, means, blocking errors,
    # convergence flags and autocorrelation times in its summary.json.
    with tempfile.TemporaryDirectory() as folder:
        study = os.path.join(folder, "study.toml")
        with open(study, "w") as out:
            out.write(STUDY)
        subprocess.run([shearbench, "rheology", study, "--out", os.path.join(folder, "out")], check=True,
                       capture_output=True)
        point = os.path.join(folder, "out", "phi0.3-e0.6-g0.1-s1")
        with open(os.path.join(point, "summary.json")) as f:
            summary = json.load(f)
        series = run_series.read_series(point)
    assert summary["band"]["onset_strain"] is None, summary["band"]  # the averages run to the end
    cut = suite_statistics.steady_state_start(list(series["sigma_xz"]))
    assert math.isclose(series["strain"][cut], summary["steady_state"]["from_strain"], rel_tol=1e-9), cut
    assert len(series["strain"]) - cut == summary["steady_state"]["samples"], (cut, summary["steady_state"])
    compared = 0
    for part, prefix in (("total", "sigma"), ("collisional", "c"), ("streaming", "s")):
        for component in ("xx", "yy", "zz", "xz"):
            mine = suite_statistics.estimate_mean(list(series[f"{prefix}_{component}"][cut:]))
            theirs = summary["stress"][part][component]
            # The series holds 10 significant digits.
            assert math.isclose(mine["mean"], theirs["mean"], rel_tol=1e-7), (part, component, mine, theirs)
            assert math.isclose(mine["standard_error"], theirs["standard_error"], rel_tol=1e-5), (part, component,
                                                                                                 mine, theirs)
            assert mine["converged"] == theirs["converged"], (part, component)
            assert math.isclose(mine["autocorrelation_time"], theirs["autocorrelation_time_samples"],
                                rel_tol=1e-5), (part, component, mine, theirs)
            compared += 1
    assert compared == 12


def check_bad_input(shearbench):
    # Each refusal names its cause; a run without the programs names the flag and the variable
    # it could have come from (no build folder is assumed).
    others = {k: v for k, v in os.environ.items() if k not in ("SHEARBENCH", "SHEARBENCH_LAMMPS_DRIVER")}
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "out", "observables.json")
        for arguments, env, words in (
                (["--from", os.path.join(folder, "absent")], None, ["holds no run.json"]),
                (["--phi", "0.9"], None, ["--phi 0.9 is out of range"]),
                (["--steps", "100"], None, ["--steps 100 is out of range"]),
                (["--out", os.path.join(folder, "table.md")], None, ["must name a .json file"]),
                ([], others, ["--shearbench PATH", "SHEARBENCH "]),
                (["--shearbench", shearbench], others, ["--shearbench-lammps PATH", "SHEARBENCH_LAMMPS_DRIVER"])):
            result = subprocess.run([sys.executable, *MODULE, "--out", out] + arguments, capture_output=True,
                                    text=True, env=env)
            assert result.returncode == 2, (arguments, result.returncode, result.stderr)
            assert all(w in result.stderr for w in words), (arguments, words, result.stderr)
            assert not os.path.exists(os.path.join(folder, "out")), arguments


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: lammps_observables_test.py SHEARBENCH (the built program)")
    suite_statistics.use_program(sys.argv[1])
    check_statistics_port()
    check_port_against_the_suite(sys.argv[1])
    check_independent_runs()
    check_tracking_runs()
    check_drift()
    check_bad_input(sys.argv[1])
    print("lammps_observables: 6 checks passed")


if __name__ == "__main__":
    main()
