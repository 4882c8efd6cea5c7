#!/usr/bin/env python3
"""The speed/accuracy trade on the rheology study's own observables.

Usage: scripts/tradeoff_report.py STUDY_DIR [SHEARBENCH]

Reads every point's summary.json under STUDY_DIR (`shearbench rheology
suite/studies/tradeoff.toml`: one dilute and one dense point, each with every
time step, contact scheme and kernel of the study, and several seeds) and
writes STUDY_DIR/tradeoff.csv and STUDY_DIR/tradeoff.md: for each volume
fraction and variant (dt, scheme, precision), the seed-combined C2, the
dimensionless pressure P* = p / (rho_p d^2 gamma^2) and shear stress, and the
normal-stress differences N1/p and N2/p (reference/PHYSICS.md sections 7 and
8), each with its standard error; the difference from the most accurate
variant (dt = T_n/100, exp-event, double) in units of the combined standard
error; and the cost. SHEARBENCH, when given, is asked for its git revision
(`--version`), which the md states.

Seeds are combined as combine_runs does (suite/src/statistics.cpp): the mean
of the seed means, with the standard error from their scatter (the runs' own
blocking errors are used only for the scatter ratio of C2). Two variants are
compared as independent estimates: z = (x - x_ref) / sqrt(SE^2 + SE_ref^2).
A difference counts as resolved at |z| > 3: with about 200 comparisons, |z| > 2
would be expected about 10 times from noise alone (the md states how often
it happened).

Cost: particle-steps per point (exact: N x steps, proportional to 1/dt for a
fixed strain) and particle-steps/s from each summary's wall time (measured on
a shared machine: indicative only).
"""
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from accuracy_report import precision_of  # noqa: E402
from bench_report import atomic_write  # noqa: E402

REFERENCE = {"dt": 0.01, "scheme": "exp-event", "precision": "double"}
RESOLVED = 3.0
QUANTITIES = (
    # column, label in the md, how it is read from a summary
    ("C2", "C2", lambda s: s["effective_viscosity"]["C2"]),
    ("P_dimensionless", "P*", lambda s: s["dimensionless"]["pressure"]),
    ("tau_dimensionless", "tau*", lambda s: s["dimensionless"]["shear_stress"]),
    ("N1_over_p", "N1/p", lambda s: s["anisotropy"]["N1_over_p"]),
    ("N2_over_p", "N2/p", lambda s: s["anisotropy"]["N2_over_p"]),
)


def read_points(study_dir):
    """(phi, dt, scheme, kernel) -> list of summaries, one per seed."""
    groups = {}
    for name in sorted(os.listdir(study_dir)):
        path = os.path.join(study_dir, name, "summary.json")
        if not os.path.isfile(path):
            continue
        with open(path) as f:
            s = json.load(f)
        p = s["parameters"]
        key = (p["phi"], p["dt"], p["scheme"], p["kernel"])
        groups.setdefault(key, []).append(s)
    if not groups:
        raise SystemExit(f"{study_dir}: no point has a summary.json (run `shearbench rheology` first)")
    return groups


def combine(values):
    """Mean of the seed means and its standard error from their scatter (NaN for one seed)."""
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, math.nan
    variance = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(variance / n)


def variant_rows(groups):
    rows = []
    for (phi, dt, scheme, kernel), summaries in sorted(groups.items()):
        p0 = summaries[0]["parameters"]
        row = {"phi": phi, "restitution": p0["restitution"], "shear_rate_Tn": p0["shear_rate_times_Tn"],
               "n": p0["n"], "dt": dt, "Tn_over_dt": 1.0 / dt, "scheme": scheme, "kernel": kernel,
               "precision": precision_of(kernel), "seeds": len(summaries),
               "strain": p0["strain"]}
        for column, _, read in QUANTITIES:
            row[column], row[column + "_se"] = combine([read(s) for s in summaries])
        own = [s["effective_viscosity"]["standard_error"] for s in summaries]
        own_se = math.sqrt(sum(e * e for e in own)) / len(own)
        row["C2_scatter_ratio"] = row["C2_se"] / own_se if own_se > 0 else math.nan
        row["steady_from_strain"] = sum(s["steady_state"]["from_strain"] for s in summaries) / len(summaries)
        row["particle_steps"] = summaries[0]["cost"]["particle_steps"]
        rates = [s["cost"]["particle_steps"] / s["cost"]["wall_seconds"] for s in summaries]
        row["particle_steps_per_s"] = sum(rates) / len(rates)
        row["wall_seconds_per_point"] = sum(s["cost"]["wall_seconds"] for s in summaries) / len(summaries)
        rows.append(row)
    return rows


def is_reference(row):
    # The study runs with a = m = K = 1, so dt is in T_n.
    return (math.isclose(row["dt"], REFERENCE["dt"]) and row["scheme"] == REFERENCE["scheme"]
            and row["precision"] == REFERENCE["precision"])


def add_differences(rows):
    for phi in sorted({r["phi"] for r in rows}):
        at_phi = [r for r in rows if r["phi"] == phi]
        refs = [r for r in at_phi if is_reference(r)]
        if len(refs) != 1:
            raise SystemExit(f"phi = {phi}: expected one reference variant (dt = T_n/100, exp-event, double), "
                             f"found {len(refs)}")
        ref = refs[0]
        for r in at_phi:
            r["reference"] = int(r is ref)
            for column, _, _ in QUANTITIES:
                se = math.hypot(r[column + "_se"], ref[column + "_se"])
                diff = r[column] - ref[column]
                r[column + "_relative_difference"] = diff / ref[column] if ref[column] != 0 else math.nan
                r[column + "_z"] = 0.0 if r is ref else (diff / se if se > 0 else math.nan)
            r["cost_relative_to_reference"] = r["particle_steps"] / ref["particle_steps"]


COLUMNS = (["phi", "restitution", "shear_rate_Tn", "n", "strain", "dt", "Tn_over_dt", "scheme", "kernel", "precision",
            "seeds", "reference", "steady_from_strain"]
           + [c for q, _, _ in QUANTITIES for c in (q, q + "_se", q + "_relative_difference", q + "_z")]
           + ["C2_scatter_ratio", "particle_steps", "cost_relative_to_reference", "particle_steps_per_s",
              "wall_seconds_per_point"])


def csv_text(rows):
    def field(value):
        if isinstance(value, float):
            return "" if math.isnan(value) else f"{value:.10g}"
        return str(value)
    lines = [",".join(COLUMNS)]
    lines += [",".join(field(r[c]) for c in COLUMNS) for r in rows]
    return "\n".join(lines) + "\n"


def variant_name(r):
    return f"T_n/{r['Tn_over_dt']:.0f} {r['scheme']} {r['precision']}"


def revision_of(shearbench):
    out = subprocess.run([shearbench, "--version"], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        if line.startswith("git revision "):
            return line.split()[-1]
    return "unknown"


def markdown(rows, revision):
    phis = sorted({r["phi"] for r in rows})
    seeds = sorted({r["seeds"] for r in rows})
    r0 = rows[0]
    md = ["# The speed/accuracy trade on the rheology observables", ""]
    md.append(f"Made by `scripts/tradeoff_report.py` from `shearbench rheology suite/studies/tradeoff.toml`"
              + (f" (shearbench git revision {revision})" if revision else "") + ". "
              f"N = {r0['n']}, e = {r0['restitution']:g}, gamma T_n = {r0['shear_rate_Tn']:g}, strain "
              f"{r0['strain']:g} per run, {'/'.join(str(s) for s in seeds)} seeds per variant; the transient is cut "
              "per run (MSER-5 on sigma_xz). Each value is the mean over seeds +- its standard error from the "
              "scatter of the seeds; z is the difference from the reference variant (T_n/100, exp-event, double) "
              "in units of the combined standard error sqrt(SE^2 + SE_ref^2). double = soa, float = simd-float. "
              "C2 = 2 a sigma_xz/(R gamma); P* and tau* are p and sigma_xz over rho_p d^2 gamma^2; "
              "N1/p = (sigma_xx - sigma_zz)/p, N2/p = (sigma_zz - sigma_yy)/p (reference/PHYSICS.md sections 7 "
              "and 8). Cost: particle-steps per run (exact) relative to the reference's, and particle-steps/s from "
              "the summaries (a shared machine: indicative only).")
    md.append("")
    for phi in phis:
        at = [r for r in rows if r["phi"] == phi]
        md.append(f"## phi = {phi:g}")
        md.append("")
        md.append("| dt | scheme | precision | " + " | ".join(f"{label} (z)" for _, label, _ in QUANTITIES)
                  + " | particle-steps (x ref) | particle-steps/s |")
        md.append("|---|---|---|" + "---|" * len(QUANTITIES) + "---|---|")
        for r in sorted(at, key=lambda r: (r["dt"], r["scheme"], r["precision"])):
            cells = []
            for column, _, _ in QUANTITIES:
                z = r[column + "_z"]
                mark = "**" if abs(z) > RESOLVED else ""
                ztext = "ref" if r["reference"] else f"{mark}{z:+.1f}{mark}"
                cells.append(f"{r[column]:.4g} +- {r[column + '_se']:.2g} ({ztext})")
            md.append(f"| T_n/{r['Tn_over_dt']:.0f} | {r['scheme']} | {r['precision']} | " + " | ".join(cells)
                      + f" | {r['particle_steps']:.3g} ({r['cost_relative_to_reference']:.2f}) | "
                      f"{r['particle_steps_per_s']:.3g} |")
        md.append("")
        ratios = [r["C2_scatter_ratio"] for r in at if not math.isnan(r["C2_scatter_ratio"])]
        if ratios:
            md.append(f"C2's seed scatter over the runs' own blocking errors: {min(ratios):.2f} to "
                      f"{max(ratios):.2f} (near 1 when each run's error bar is honest).")
            md.append("")

    compared = [(r, column) for r in rows if not r["reference"] for column, _, _ in QUANTITIES
                if not math.isnan(r[column + "_z"])]
    above2 = [(r, c) for r, c in compared if abs(r[c + "_z"]) > 2.0]
    resolved = [(r, c) for r, c in compared if abs(r[c + "_z"]) > RESOLVED]
    expected2 = 0.0455 * len(compared)
    md.append("## What it shows")
    md.append("")
    md.append(f"{len(compared)} comparisons with the reference; |z| > 2 in {len(above2)} (about {expected2:.0f} "
              f"expected from noise alone if nothing differed), |z| > {RESOLVED:g} in {len(resolved)}.")
    md.append("")
    if resolved:
        md.append(f"Differences resolved (|z| > {RESOLVED:g}):")
        md.append("")
        for r, c in sorted(resolved, key=lambda rc: (rc[0]["phi"], -abs(rc[0][rc[1] + "_z"]))):
            label = next(lab for col, lab, _ in QUANTITIES if col == c)
            md.append(f"- phi = {r['phi']:g}, {variant_name(r)}: {label} {r[c + '_relative_difference']:+.1%} "
                      f"(z = {r[c + '_z']:+.1f})")
        md.append("")
    # The variants none of whose quantities is resolved from the reference at
    # either volume fraction, cheapest (fewest particle-steps) first.
    variants = sorted({(r["dt"], r["scheme"], r["precision"]) for r in rows}, key=lambda v: (-v[0], v[1], v[2]))
    clean = []
    for v in variants:
        vr = [r for r in rows if (r["dt"], r["scheme"], r["precision"]) == v]
        worst = max((abs(r[c + "_z"]) for r in vr for c, _, _ in QUANTITIES if not math.isnan(r[c + "_z"])),
                    default=math.nan)
        if worst <= RESOLVED:
            clean.append((v, worst))
    md.append(f"Variants with no quantity resolved from the reference at either point (largest |z|), largest dt "
              "first:")
    md.append("")
    for (dt, scheme, precision), worst in clean:
        md.append(f"- T_n/{1.0 / dt:.0f} {scheme} {precision} (largest |z| {worst:.1f})")
    if not clean:
        md.append("- none")
    md.append("")
    return "\n".join(md)


def main(study_dir, shearbench=None):
    rows = variant_rows(read_points(study_dir))
    add_differences(rows)
    atomic_write(os.path.join(study_dir, "tradeoff.csv"), csv_text(rows))
    revision = revision_of(shearbench) if shearbench else ""
    text = markdown(rows, revision)
    atomic_write(os.path.join(study_dir, "tradeoff.md"), text)
    print(text)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(*sys.argv[1:])
