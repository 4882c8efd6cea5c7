"""LAMMPS (gran/series, MPI ranks) against this suite (one kernel, OpenMP threads) on
one large sheared box: the steady-state mean stresses, each with a blocking standard
error, compared in combined standard errors.

    python3 -m shearbench_reports.lammps_observables --shearbench PATH --shearbench-lammps PATH
        [--n 108000] [--phi 0.5] [--ratio 0.3] [--shear-rate 0.1] [--dt 0.04] [--steps 5000]
        [--sample-every 10] [--seed 1] [--kernel simd] [--threads 2]
        [--ranks 2] [--keep DIR] [--out results/lammps_observables.json]
    python3 -m shearbench_reports.lammps_observables --shearbench PATH --from DIR [--out ...]   # analyse a kept DIR again

The two programs (suite/cli/shearbench and suite/lammps/shearbench-lammps of one
build) come from the flags or, without them, from the environment variables
SHEARBENCH and SHEARBENCH_LAMMPS_DRIVER; --from needs only shearbench (its
statistics: `shearbench analyse`).

The scene is exported once with `shearbench export-lammps` (scene.data: the packing
of the suite's initial_shear_state for this seed, affine velocities, no contacts) and
run through shearbench-lammps with `pair gran/series` (the suite's own contact law) on
--ranks MPI ranks; `shearbench shear` builds the same initial state from the same
scene flags and seed (the packing is deterministic; tests/lammps_stress_test.cpp
checks that both start alike to round-off) and runs it on --kernel with --threads.
Both run the same steps, so the same strain, and sample the stress every
--sample-every steps at the same steps. The trajectories part after some hundred
steps (the flow is chaotic): agreement means within statistical error.

Stresses are the suite's sigma, tension positive, m/(a T_n^2) (reference/PHYSICS.md
section 7): the deck's stress file holds LAMMPS's momentum fluxes c_pvir (contacts)
and c_pkin (streaming), compression positive, so sigma_c = -c_pvir, sigma_s = -c_pkin.

Statistics are those of the suite (suite/analysis/statistics.cpp, reference/PHYSICS.md
section 10), computed by the suite itself (`shearbench analyse`, through suite_statistics): the transient is cut by MSER-5 on each
engine's total sigma_xz (the rule of `shearbench rheology`); both engines are then
averaged over the same samples, from the later of the two cuts to the end; every
mean has the blocking standard error at the Lee-Kent-Towler block length (where no
block length qualifies, the largest of the scan, flagged as a lower bound), and the
integrated autocorrelation time. Ratios (sigma_xz/p, N1/p, N2/p) take the error of the
per-sample linearisation (num - r den) / mean(den). Dimensionless stresses as the
rheology study defines them: P* = P / (rho_p d^2 gamma^2), compression positive,
C2 = 2 a sigma_xz / (R gamma). For each observable z = (LAMMPS - suite) /
sqrt(se_LAMMPS^2 + se_suite^2); "agree" is |z| < 2.

Outputs (written atomically, only after both runs and the analysis succeeded): the
JSON at --out and a Markdown table beside it (same name, .md). --keep DIR keeps the
runs' raw files (the deck, LAMMPS's log and stress file, the suite's summary and
series, run.json) so that --from DIR recomputes the outputs without running. Bad
arguments exit with status 2 and a message, before anything runs or is written.
"""

import argparse
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from shearbench_reports.files import atomic_write
from shearbench_reports.lammps_comparison import mpi_environment, mpirun_prefix  # shared with the throughput rows
from shearbench_reports.programs import SHEARBENCH, SHEARBENCH_LAMMPS, add_program_argument, resolve_program
from shearbench_reports import run_series, suite_statistics
from shearbench_reports.provenance import format_load, git_revision, load_average, local_timestamp
from shearbench_reports.suite_statistics import (MSER_BATCH, _mean, _unbiased_variance, estimate_mean,
                                                 steady_state_start)

PHI_MAX = 0.7404804896930610  # fcc close packing pi / sqrt(18), the suite's bound
COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")  # the column order of both engines' files
AGREE_Z = 2.0


def fail(message):
    print(f"lammps_observables: {message}", file=sys.stderr)
    sys.exit(2)


# ---- The two engines' samples ---------------------------------------------

def read_suite_series(folder):
    """The stress series of `shearbench shear --out FOLDER` (run_series): {step: (sigma_c[6], sigma_s[6])}, tension
    positive."""
    series = run_series.read_series(folder)
    wanted = [f"c_{c}" for c in COMPONENTS] + [f"s_{c}" for c in COMPONENTS]
    missing = [w for w in ["step"] + wanted if w not in series]
    if missing:
        raise ValueError(f"{run_series.series_path(folder)}: no column(s) {', '.join(missing)} in its header")
    return {int(step): ([series[f"c_{c}"][k] for c in COMPONENTS], [series[f"s_{c}"][k] for c in COMPONENTS])
            for k, step in enumerate(series["step"])}


def read_lammps_stress(path):
    """The deck's stress file (fix ave/time: step, c_pvir[6], c_pkin[6], compression positive):
    {step: (sigma_c[6], sigma_s[6])} in the suite's convention, sigma = -P."""
    samples = {}
    with open(path) as f:
        for number, line in enumerate(f, 1):
            if not line.strip() or line.startswith("#"):
                continue
            values = line.split()
            if len(values) != 13:
                raise ValueError(f"{path}, line {number}: {len(values)} fields, expected 13 (step, pvir[6], pkin[6])")
            row = [-float(v) for v in values[1:]]
            samples[int(values[0])] = (row[:6], row[6:])
    return samples


def align(lammps, suite):
    """The steps both engines sampled, in order; LAMMPS's step-0 row (the start, before any
    step) has no suite sample and is left out. Any other step missing on one side is an error."""
    steps = sorted(set(lammps) - {0})
    if steps != sorted(suite):
        only_lammps = sorted(set(steps) - set(suite))[:5]
        only_suite = sorted(set(suite) - set(steps))[:5]
        raise ValueError(f"the engines sampled different steps (only LAMMPS: {only_lammps}, only the suite: "
                         f"{only_suite})")
    return steps


def observables(scene):
    """(name, group, function of (sigma_c, sigma_s) or a ratio (numerator, denominator), unit)."""
    rho_p = scene["mass"] / (4.0 / 3.0 * math.pi * scene["radius"] ** 3)
    d = 2.0 * scene["radius"]
    scale = rho_p * d * d * scene["shear_rate"] ** 2
    dashpot = scene["dashpot"]
    i = {c: k for k, c in enumerate(COMPONENTS)}
    stress_unit = "m/(a T_n^2)"

    def part(which):
        if which == "total":
            return lambda c, s: [c[k] + s[k] for k in range(6)]
        return (lambda c, s: c) if which == "collisional" else (lambda c, s: s)

    rows = []
    for which in ("total", "collisional", "streaming"):
        p = part(which)
        suffix = "" if which == "total" else f" ({which})"
        for comp in ("xz", "xx", "yy", "zz"):
            rows.append((f"sigma_{comp}{suffix}", which, (lambda f, k: lambda c, s: f(c, s)[k])(p, i[comp]),
                         stress_unit))
        rows.append((f"pressure{suffix}", which,
                     (lambda f: lambda c, s: -(f(c, s)[0] + f(c, s)[1] + f(c, s)[2]) / 3.0)(p), stress_unit))
    total = part("total")

    def pressure(c, s):
        t = total(c, s)
        return -(t[0] + t[1] + t[2]) / 3.0

    rows += [
        ("P_xx / (rho_p d^2 gamma^2)", "dimensionless", lambda c, s: -total(c, s)[0] / scale, "1"),
        ("P_yy / (rho_p d^2 gamma^2)", "dimensionless", lambda c, s: -total(c, s)[1] / scale, "1"),
        ("P_zz / (rho_p d^2 gamma^2)", "dimensionless", lambda c, s: -total(c, s)[2] / scale, "1"),
        ("p / (rho_p d^2 gamma^2)", "dimensionless", lambda c, s: pressure(c, s) / scale, "1"),
        ("sigma_xz / (rho_p d^2 gamma^2)", "dimensionless", lambda c, s: total(c, s)[i["xz"]] / scale, "1"),
        ("C2 = 2 a sigma_xz / (R gamma)", "dimensionless",
         lambda c, s: 2.0 * scene["radius"] * total(c, s)[i["xz"]] / (dashpot * scene["shear_rate"]), "1"),
        ("sigma_xz / p", "dimensionless", (lambda c, s: total(c, s)[i["xz"]], pressure), "1"),
        ("N1 / p = (sigma_xx - sigma_zz) / p", "dimensionless",
         (lambda c, s: total(c, s)[0] - total(c, s)[2], pressure), "1"),
        ("N2 / p = (sigma_zz - sigma_yy) / p", "dimensionless",
         (lambda c, s: total(c, s)[2] - total(c, s)[1], pressure), "1"),
    ]
    return rows


def estimate_observable(function, samples):
    """The estimate of one observable over the samples (a list of (sigma_c, sigma_s))."""
    if callable(function):
        return estimate_mean([function(c, s) for c, s in samples])
    numerator, denominator = function
    top = [numerator(c, s) for c, s in samples]
    bottom = [denominator(c, s) for c, s in samples]
    ratio = _mean(top) / _mean(bottom)
    scale = _mean(bottom)
    linear = estimate_mean([(t - ratio * b) / scale for t, b in zip(top, bottom)])
    linear["mean"] = ratio  # the ratio of the means; its error that of the linearised series
    return linear


def compare_engines(lammps, suite, scene):
    """Both engines' samples ({step: (sigma_c, sigma_s)}) cut to one steady window and compared."""
    steps = align(lammps, suite)
    if len(steps) < 8 * MSER_BATCH:
        raise ValueError(f"only {len(steps)} samples; at least {8 * MSER_BATCH} are needed")
    xz = COMPONENTS.index("xz")
    cuts = {}
    for name, data in (("lammps", lammps), ("suite", suite)):
        shear = [data[k][0][xz] + data[k][1][xz] for k in steps]
        cuts[name] = steady_state_start(shear)
    first = max(cuts.values())
    window = steps[first:]
    strain_of = lambda step: step * scene["dt"] * abs(scene["shear_rate"])  # noqa: E731
    rows = []
    for name, group, function, unit in observables(scene):
        a = estimate_observable(function, [lammps[k] for k in window])
        b = estimate_observable(function, [suite[k] for k in window])
        combined = math.hypot(a["standard_error"], b["standard_error"])
        difference = a["mean"] - b["mean"]
        z = difference / combined if combined > 0.0 else (0.0 if difference == 0.0 else math.inf)
        paired = paired_difference(function, [lammps[k] for k in window], [suite[k] for k in window])
        rows.append({
            "observable": name, "group": group, "unit": unit,
            "lammps": {k: a[k] for k in ("mean", "standard_error", "converged", "block_length",
                                         "autocorrelation_time")},
            "suite": {k: b[k] for k in ("mean", "standard_error", "converged", "block_length",
                                        "autocorrelation_time")},
            "difference": difference,
            "relative_difference": difference / b["mean"] if b["mean"] != 0.0 else None,
            "combined_standard_error": combined,
            "z": z,
            "agree_within_2_se": abs(z) < AGREE_Z,
            "paired": paired,
        })
    shear = {name: [data[k][0][xz] + data[k][1][xz] for k in steps] for name, data in (("lammps", lammps),
                                                                                      ("suite", suite))}
    window_info = {
        "rule": f"MSER-{MSER_BATCH} (White 1997) on each engine's total sigma_xz, the rule of `shearbench rheology`; "
                "both engines averaged over the same samples, from the later of the two cuts to the last sample",
        "mser_cut_step": {name: steps[cut] for name, cut in cuts.items()},
        "from_step": window[0], "to_step": window[-1],
        "from_strain": strain_of(window[0]), "to_strain": strain_of(window[-1]),
        "samples": len(window), "sample_every_steps": steps[1] - steps[0] if len(steps) > 1 else None,
        "samples_total": len(steps),
    }
    window_info["stationarity"] = {
        "rule": "each engine's window split in halves: z = (second - first) / sqrt(se_first^2 + se_second^2), "
                "blocking errors; |z| >= 2 is a drift, the window is then not a steady state",
        **{name: {label: half_drift(function, [data[k] for k in window])
                  for label, function in (("sigma_xz", lambda c, s: c[xz] + s[xz]),
                                          ("pressure", lambda c, s: -sum(c[:3]) / 3.0 - sum(s[:3]) / 3.0),
                                          ("sigma_xz (streaming)", lambda c, s: s[xz]))}
           for name, data in (("lammps", lammps), ("suite", suite))}}
    tracking = trajectory_tracking(steps, shear["lammps"], shear["suite"], first)
    tracking["by_strain"] = strain_bins(steps, lammps, suite, strain_of)
    tracking["strain_of_first_steps"] = {key: None if tracking[key] is None else strain_of(tracking[key])
                                         for key in ("first_step_apart_1e-6", "first_step_apart_0.1")}
    return window_info, tracking, rows


def half_drift(function, samples):
    """The two halves of the window, each with its blocking error, and their difference in
    combined errors: a steady state gives |z| < 2 but for chance."""
    half = len(samples) // 2
    first = estimate_mean([function(*x) for x in samples[:half]])
    second = estimate_mean([function(*x) for x in samples[half:]])
    combined = math.hypot(first["standard_error"], second["standard_error"])
    difference = second["mean"] - first["mean"]
    return {"first_half_mean": first["mean"], "first_half_standard_error": first["standard_error"],
            "second_half_mean": second["mean"], "second_half_standard_error": second["standard_error"],
            "z": difference / combined if combined > 0.0 else 0.0,
            "converged": first["converged"] and second["converged"]}


BIN_COMPONENTS = (("sigma_xx (streaming)", 1, 0), ("sigma_yy (streaming)", 1, 1), ("sigma_zz (streaming)", 1, 2),
                  ("sigma_xy (streaming)", 1, 3), ("sigma_xz (streaming)", 1, 4), ("sigma_xx (collisional)", 0, 0),
                  ("sigma_xz (collisional)", 0, 4))


def strain_bins(steps, lammps, suite, strain_of, bins=10):
    """Both engines' mean of a few components over the whole run in `bins` equal strain bins:
    where (and in which component) the runs part, transient included."""
    size = max(1, len(steps) // bins)
    rows = []
    for start in range(0, len(steps) - size + 1, size):
        chunk = steps[start:start + size]
        row = {"from_strain": strain_of(chunk[0]), "to_strain": strain_of(chunk[-1])}
        for name, part, component in BIN_COMPONENTS:
            row[name] = {engine: _mean([data[k][part][component] for k in chunk])
                         for engine, data in (("lammps", lammps), ("suite", suite))}
        rows.append(row)
    return rows


def correlation(x, y):
    mx, my = _mean(x), _mean(y)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    sxx = sum((a - mx) ** 2 for a in x)
    syy = sum((b - my) ** 2 for b in y)
    return sxy / math.sqrt(sxx * syy) if sxx > 0.0 and syy > 0.0 else None


def trajectory_tracking(steps, lammps_shear, suite_shear, first):
    """How long the two runs, started from the same state, stay on one trajectory: the first
    sampled step at which their sigma_xz differ by 1e-6 and by 0.1 of the suite's sample standard
    deviation in the window (None: never), and the correlation of the two series in the window
    (near 0 for independent runs; near 1 while they still follow one trajectory)."""
    window_suite = suite_shear[first:]
    spread = math.sqrt(_unbiased_variance(window_suite, _mean(window_suite)))
    found = {}
    for key, fraction in (("first_step_apart_1e-6", 1e-6), ("first_step_apart_0.1", 0.1)):
        found[key] = next((step for step, a, b in zip(steps, lammps_shear, suite_shear)
                           if abs(a - b) > fraction * spread), None)
    found["window_correlation_sigma_xz"] = correlation(lammps_shear[first:], window_suite)
    return found


def paired_difference(function, lammps_samples, suite_samples):
    """The sample-by-sample difference LAMMPS - suite (both sampled at the same steps), its mean
    with a blocking error: valid also where the runs are correlated (while they still follow one
    trajectory this error is smaller than the combined one). A ratio's difference takes the
    difference of the two engines' linearised series."""
    if callable(function):
        e = estimate_mean([function(*a) - function(*b) for a, b in zip(lammps_samples, suite_samples)])
    else:
        numerator, denominator = function

        def linearised(samples):
            top = [numerator(*x) for x in samples]
            bottom = [denominator(*x) for x in samples]
            ratio, scale = _mean(top) / _mean(bottom), _mean(bottom)
            return ratio, [(t - ratio * b) / scale for t, b in zip(top, bottom)]

        ratio_a, series_a = linearised(lammps_samples)
        ratio_b, series_b = linearised(suite_samples)
        e = estimate_mean([a - b for a, b in zip(series_a, series_b)])
        e["mean"] = ratio_a - ratio_b
    z = e["mean"] / e["standard_error"] if e["standard_error"] > 0.0 else (0.0 if e["mean"] == 0.0 else math.inf)
    return {"standard_error": e["standard_error"], "converged": e["converged"], "z": z}


# ---- Running the engines ----------------------------------------------------

def scene_flags(args):
    return ["--n", str(args.n), "--phi", str(args.phi), "--ratio", str(args.ratio),
            "--shear-rate", str(args.shear_rate), "--dt", str(args.dt), "--steps", str(args.steps),
            "--sample-every", str(args.sample_every), "--skin", str(args.skin), "--seed", str(args.seed),
            "--packing-sweeps", str(args.packing_sweeps)]


def run_both(args, shearbench, driver, folder):
    """Exports, runs LAMMPS then the suite in folder; returns run.json's content."""
    flags = scene_flags(args)
    lammps_dir, suite_dir = os.path.join(folder, "lammps"), os.path.join(folder, "suite")
    exported = subprocess.run([shearbench, "export-lammps", "--out", lammps_dir] + flags,
                              capture_output=True, text=True)
    if exported.returncode != 0:
        fail(f"export-lammps refused the scene: {exported.stderr.strip()}")
    load_before = load_average()
    layout = {1: ["1", "1", "1"], 2: ["2", "1", "1"]}.get(args.ranks, ["*", "*", "*"])
    lammps_command = mpirun_prefix(args.ranks) + [
        os.path.abspath(driver), "-in", "scene.in", "-log", "log.txt", "-screen", "none",
        "-var", "pair", "series", "-var", "steps", str(args.steps), "-var", "stress_file", "stress.txt",
        "-var", "px", layout[0], "-var", "py", layout[1], "-var", "pz", layout[2]]
    print(f"lammps_observables: LAMMPS gran/series on {args.ranks} rank(s), {args.steps} steps", file=sys.stderr)
    started = time.monotonic()
    subprocess.run(lammps_command, cwd=lammps_dir, check=True, env=mpi_environment())
    lammps_wall = time.monotonic() - started
    log = open(os.path.join(lammps_dir, "log.txt")).read()
    loop = [line for line in log.splitlines() if line.startswith("Loop time of ")]

    suite_command = [shearbench, "shear", "--json", "--quiet", "--kernel", args.kernel, "--threads",
                     str(args.threads), "--out", suite_dir] + flags
    print(f"lammps_observables: suite {args.kernel} on {args.threads} thread(s), {args.steps} steps", file=sys.stderr)
    started = time.monotonic()
    summary = json.loads(subprocess.run(suite_command, check=True, capture_output=True, text=True).stdout)
    suite_wall = time.monotonic() - started
    return {
        "commands": {"lammps": " ".join(lammps_command), "suite": " ".join(suite_command)},
        "lammps": {"style": "gran/series (series model)", "ranks": args.ranks, "process_wall_seconds": lammps_wall,
                   "loop_line": loop[-1] if loop else None},
        "suite": {"kernel": args.kernel, "threads": args.threads, "process_wall_seconds": suite_wall,
                  "stepping_wall_seconds": summary.get("wall_seconds"),
                  "particle_steps_per_second": summary.get("particle_steps_per_second"),
                  "mean_contacts_per_particle": summary.get("mean_contacts_per_particle")},
        "load_avg_before": load_before, "load_avg_after": load_average(),
        "measured_at": local_timestamp(),
    }


def scene_of(args):
    # Units of the suite and the deck: a = m = K = 1, T_n = 1; R = K T_r = T_n / ratio.
    return {"n": args.n, "phi": args.phi, "model": "series", "ratio_Tn_over_Tr": args.ratio,
            "shear_rate_gamma_Tn": args.shear_rate, "shear_rate": args.shear_rate, "dt_over_Tn": args.dt,
            "dt": args.dt, "steps": args.steps, "strain": args.steps * args.dt * abs(args.shear_rate),
            "sample_every": args.sample_every, "skin": args.skin, "seed": args.seed,
            "packing_sweeps": args.packing_sweeps, "radius": 1.0, "mass": 1.0, "stiffness": 1.0,
            "dashpot": 1.0 / args.ratio,
            "start": "the same packing on both sides (export-lammps writes the suite's initial_shear_state for "
                     "this seed), affine velocities, no contacts"}


# ---- Outputs ----------------------------------------------------------------

def write_atomically(path, text):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    atomic_write(path, text)


def number(value, se=None):
    if se is None:
        return f"{value:.5g}"
    return f"{value:.5g} ± {se:.2g}"


def markdown(report):
    s, w, run = report["scene"], report["steady_window"], report["run"]
    rows = report["rows"]
    agreeing = sum(r["agree_within_2_se"] for r in rows)
    lines = [
        "# LAMMPS against the suite: steady-state observables of one large box",
        "",
        f"Made by `python3 -m shearbench_reports.lammps_observables` (git {report['git_revision']}, "
        f"{run['measured_at']}). "
        f"Scene: N = {s['n']}, phi = {s['phi']}, series model, T_n/T_r = {s['ratio_Tn_over_Tr']}, "
        f"gamma T_n = {s['shear_rate_gamma_Tn']}, dt = {s['dt_over_Tn']} T_n, {s['steps']} steps "
        f"(strain {s['strain']:.4g}), stress sampled every {s['sample_every']} steps, skin {s['skin']} a, "
        f"packing seed {s['seed']} ({s['packing_sweeps']} sweeps); {s['start']}.",
        "",
        f"- LAMMPS: shearbench-lammps, `pair_style gran/series`, {run['lammps']['ranks']} MPI rank(s): "
        f"{run['lammps']['process_wall_seconds']:.0f} s wall ({run['lammps']['loop_line']}).",
        f"- Suite: `shearbench shear --kernel {run['suite']['kernel']} --threads {run['suite']['threads']}`: "
        f"{run['suite']['process_wall_seconds']:.0f} s wall, of which stepping "
        f"{run['suite']['stepping_wall_seconds']:.0f} s.",
        f"- Load average (1, 5, 15 min) before {format_load(run['load_avg_before'])}, after "
        f"{format_load(run['load_avg_after'])} (2 cores, shared).",
        f"- Steady window: {w['rule']}. MSER cut at step {w['mser_cut_step']['lammps']} (LAMMPS) and "
        f"{w['mser_cut_step']['suite']} (suite); averaged over steps {w['from_step']} to {w['to_step']} "
        f"(strain {w['from_strain']:.4g} to {w['to_strain']:.4g}), {w['samples']} samples a side.",
        f"- Stationarity (window halves, second - first, in combined errors): {stationarity_sentence(w)}",
        f"- Errors: {report['statistics']}.",
        f"- Trajectories: {tracking_sentence(report['trajectories'])}",
        "",
        "Stresses in m/(a T_n^2), tension positive (sigma; p = -tr(sigma)/3 and P compression positive). "
        "z = (LAMMPS - suite) / sqrt(se_LAMMPS^2 + se_suite^2). * after an error: no block length met the "
        "rule, the error is a lower bound. Paired z: the mean of the sample-by-sample difference over its own "
        "blocking error (valid also while the runs are correlated).",
        "",
        "| observable | LAMMPS mean ± se | suite mean ± se | difference | z | within 2 se | paired z |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        a, b = r["lammps"], r["suite"]
        flag = lambda e: "" if e["converged"] else "*"  # noqa: E731
        relative = f" ({100 * r['relative_difference']:+.2f} %)" if r["relative_difference"] is not None else ""
        lines.append(f"| {r['observable']} | {number(a['mean'], a['standard_error'])}{flag(a)} | "
                     f"{number(b['mean'], b['standard_error'])}{flag(b)} | {r['difference']:+.3g}{relative} | "
                     f"{r['z']:+.2f} | {'yes' if r['agree_within_2_se'] else 'no'} | "
                     f"{r['paired']['z']:+.2f}{flag(r['paired'])} |")
    lines += ["", f"{agreeing} of {len(rows)} observables agree within 2 combined standard errors. "
              f"{report['verdict']}", ""]
    lines += ["## Where the runs part", "",
              "Means over equal strain bins of the whole run (transient included), LAMMPS / suite, m/(a T_n^2):", "",
              "| strain | " + " | ".join(name for name, _, _ in BIN_COMPONENTS) + " |",
              "|---|" + "---|" * len(BIN_COMPONENTS)]
    for b in report["trajectories"]["by_strain"]:
        lines.append(f"| {b['from_strain']:.3g}-{b['to_strain']:.3g} | " + " | ".join(
            f"{b[name]['lammps']:.4g} / {b[name]['suite']:.4g}" for name, _, _ in BIN_COMPONENTS) + " |")
    lines.append("")
    return "\n".join(lines)


def stationarity_sentence(window):
    parts = []
    for engine in ("lammps", "suite"):
        drift = window["stationarity"][engine]
        parts.append(f"{'LAMMPS' if engine == 'lammps' else 'suite'} " + ", ".join(
            f"{name} {d['first_half_mean']:.5g} -> {d['second_half_mean']:.5g} (z = {d['z']:+.1f})"
            for name, d in drift.items()))
    drifting = [f"{engine} {name}" for engine in ("lammps", "suite")
                for name, d in window["stationarity"][engine].items() if abs(d["z"]) >= 2.0]
    verdict = (f"drift (|z| >= 2) in {', '.join(drifting)}: the window is not a steady state" if drifting
               else "no drift beyond 2 combined errors")
    return "; ".join(parts) + f"; {verdict}."


def tracking_sentence(t):
    def when(key):
        step = t[key]
        return "never" if step is None else f"at step {step} (strain {t['strain_of_first_steps'][key]:.3g})"
    r = t["window_correlation_sigma_xz"]
    return (f"from the same start, the two runs' sigma_xz first differ by 1e-6 of its standard deviation "
            f"{when('first_step_apart_1e-6')} and by 0.1 of it {when('first_step_apart_0.1')}; correlation of "
            f"the two sigma_xz series in the window {'undefined' if r is None else f'{r:.3f}'} (0 for independent "
            "runs).")


def verdict(rows):
    disagreeing = [r["observable"] for r in rows if not r["agree_within_2_se"]]
    independent = [r for r in rows if r["group"] == "total" and r["observable"].startswith("sigma_")] + \
        [r for r in rows if r["observable"] == "pressure"]
    if not disagreeing:
        return "They agree: every observable within 2 combined standard errors."
    return (f"Outside 2 combined standard errors: {', '.join(disagreeing)} (largest |z| "
            f"{max(abs(r['z']) for r in rows):.2f}). The observables are not independent (the parts sum to the "
            f"totals, the dimensionless forms are the totals rescaled); of the four total stress components and "
            f"the pressure, {sum(not r['agree_within_2_se'] for r in independent)} lie outside; at 2 se about one "
            "in twenty independent comparisons does by chance.")


def analyse(folder, out):
    with open(os.path.join(folder, "run.json")) as f:
        record = json.load(f)
    scene = record["scene"]
    lammps = read_lammps_stress(os.path.join(folder, "lammps", "stress.txt"))
    suite = read_suite_series(os.path.join(folder, "suite"))
    window, tracking, rows = compare_engines(lammps, suite, scene)
    report = {
        "what": "steady-state mean stresses of one sheared box run through LAMMPS (gran/series) and the suite, "
                "compared in combined blocking standard errors",
        "scene": scene,
        "git_revision": record["git_revision"],
        "run": record["run"],
        "steady_window": window,
        "trajectories": tracking,
        "statistics": "blocking (Flyvbjerg and Petersen 1989) at the Lee-Kent-Towler block length, "
                      "autocorrelation time with Sokal's window (reference/PHYSICS.md section 10); ratios by the "
                      "per-sample linearisation; autocorrelation times and block lengths in samples",
        "units": "stress m/(a T_n^2) with a = m = K = 1, tension positive; dimensionless as named",
        "agree_rule": f"|z| < {AGREE_Z}",
        "rows": rows,
    }
    report["verdict"] = verdict(rows)
    json_text = json.dumps(report, indent=2) + "\n"
    md_text = markdown(report)
    md_path = os.path.splitext(out)[0] + ".md"
    write_atomically(out, json_text)
    write_atomically(md_path, md_text)
    return report


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_program_argument(parser, SHEARBENCH)
    add_program_argument(parser, SHEARBENCH_LAMMPS)
    parser.add_argument("--n", type=int, default=108000, help="particles, >= 2 (4 n^3 fills the fcc lattice)")
    parser.add_argument("--phi", type=float, default=0.5, help="volume fraction, in (0, 0.74048]")
    parser.add_argument("--ratio", type=float, default=0.3, help="T_n/T_r, > 0 (the series model's dashpot)")
    parser.add_argument("--shear-rate", type=float, default=0.1, help="gamma T_n, nonzero")
    parser.add_argument("--dt", type=float, default=0.04, help="dt / T_n, > 0")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--sample-every", type=int, default=10, help="steps between stress samples, >= 1")
    parser.add_argument("--skin", type=float, default=0.4, help="neighbour skin / a")
    parser.add_argument("--seed", type=int, default=1, help="packing seed")
    parser.add_argument("--packing-sweeps", type=int, default=100)
    parser.add_argument("--kernel", default="simd", help="the suite's kernel (`shearbench kernels`)")
    parser.add_argument("--threads", type=int, default=2, help="the suite's OpenMP threads, >= 1")
    parser.add_argument("--ranks", type=int, default=2, help="LAMMPS's MPI ranks, >= 1")
    parser.add_argument("--keep", help="keep the runs' raw files in this new folder (for --from)")
    parser.add_argument("--from", dest="source", help="analyse the runs kept in this folder instead of running")
    parser.add_argument("--out", default="results/lammps_observables.json")
    args = parser.parse_args()

    if not args.out.endswith(".json"):
        fail(f"--out {args.out!r} must name a .json file (the table goes beside it as .md)")
    suite_statistics.use_program(resolve_program(parser, args, SHEARBENCH))
    if args.source:
        if not os.path.isfile(os.path.join(args.source, "run.json")):
            fail(f"--from {args.source!r} holds no run.json: it must be a folder written with --keep")
        try:
            report = analyse(args.source, args.out)
        except (OSError, ValueError, KeyError) as error:
            fail(f"cannot analyse {args.source!r}: {error}")
        print(markdown(report))
        return

    checks = [(args.n >= 2, f"--n {args.n} is out of range: it must be at least 2"),
              (0.0 < args.phi <= PHI_MAX, f"--phi {args.phi} is out of range: it must be in (0, {PHI_MAX:.7f}]"),
              (args.ratio > 0.0 and math.isfinite(args.ratio),
               f"--ratio {args.ratio} is out of range: it must be > 0 (finite dashpot)"),
              (args.shear_rate != 0.0 and math.isfinite(args.shear_rate),
               f"--shear-rate {args.shear_rate} is out of range: it must be nonzero (steady shear)"),
              (args.dt > 0.0 and math.isfinite(args.dt), f"--dt {args.dt} is out of range: it must be > 0"),
              (args.sample_every >= 1, f"--sample-every {args.sample_every} is out of range: it must be >= 1"),
              (args.steps >= 8 * MSER_BATCH * max(1, args.sample_every),
               f"--steps {args.steps} is out of range: it must give at least {8 * MSER_BATCH} samples "
               f"(>= {8 * MSER_BATCH * max(1, args.sample_every)} steps at --sample-every {args.sample_every})"),
              (args.threads >= 1, f"--threads {args.threads} is out of range: it must be >= 1"),
              (args.ranks >= 1, f"--ranks {args.ranks} is out of range: it must be >= 1"),
              (args.keep is None or not os.path.exists(args.keep),
               f"--keep {args.keep!r} exists: it must name a new folder")]
    for ok, message in checks:
        if not ok:
            fail(message)
    shearbench = resolve_program(parser, args, SHEARBENCH)
    driver = resolve_program(parser, args, SHEARBENCH_LAMMPS)  # built where LAMMPS is installed: scripts/setup.sh
    kernels = subprocess.run([shearbench, "kernels"], check=True, capture_output=True, text=True).stdout
    if args.kernel not in [line.split()[0] for line in kernels.splitlines() if line.split()]:
        fail(f"--kernel {args.kernel!r} is not a registered kernel (`shearbench kernels`)")

    # A stop (SIGTERM) still removes the runs' folder: the finally below runs.
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    folder = tempfile.mkdtemp(prefix="lammps_observables_")
    try:
        record = {"scene": scene_of(args), "git_revision": git_revision(shearbench)}
        record["run"] = run_both(args, shearbench, driver, folder)
        write_atomically(os.path.join(folder, "run.json"), json.dumps(record, indent=2) + "\n")
        report = analyse(folder, args.out)
        if args.keep:
            shutil.copytree(folder, args.keep)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    print(markdown(report))


if __name__ == "__main__":
    main()
