"""The speed/accuracy trade on the rheology study's own observables.

Usage: /usr/bin/python3 -m shearbench_reports.tradeoff_report [--shearbench SHEARBENCH] STUDY_DIR [REVISION]
(Debian's python3, which sees python3-scipy; the program from --shearbench, else
the environment variable SHEARBENCH, gives each kernel's precision)

Reads every point's summary.json under STUDY_DIR (`shearbench rheology
suite/studies/tradeoff.toml`: one dilute and one dense point, each with every
time step, contact scheme and kernel of the study, and several seeds) and
writes STUDY_DIR/tradeoff.csv, tradeoff_effects.csv and tradeoff.md: for each volume
fraction and variant (dt, scheme, precision), the seed-combined C2 (at one
shear rate the dimensionless shear stress is C2 times a constant, so it is not
listed again), the dimensionless pressure P* = p / (rho_p d^2 gamma^2) and the
normal-stress differences N1/p and N2/p (reference/PHYSICS.md sections 7 and
8), each with its standard error; the difference from the most accurate
variant (dt = T_n/100, exp-event, double) in units of the combined standard
error; and the cost. REVISION, when given, is the git revision of the
shearbench that ran the points (`shearbench --version`), which the md states.

Seeds are combined as combine_runs does (suite/analysis/statistics.cpp): the mean
of the seed means, with the standard error from their scatter (the runs' own
blocking errors are used only for the scatter ratio of C2). Two variants are
compared as independent estimates: z = (x - x_ref) / sqrt(SE^2 + SE_ref^2),
whose distribution without a difference is Student's t with the
Welch-Satterthwaite degrees of freedom (each SE comes from a few seeds). With
many comparisons some |z| > 2 come from noise alone: a difference counts as
resolved when its two-sided p-value is below 0.05 / (number of comparisons)
(Bonferroni), and the md states how many |z| > 2 and > 3 were expected from
noise. The main effects pool the variants: each level of dt (of scheme, of
precision) is the mean over the variants at that level, compared with the
reference's level.

Cost: particle-steps per point (exact: N x steps, proportional to 1/dt for a
fixed strain) and particle-steps/s from each summary's wall time (measured on
a shared machine: indicative only).
"""
import argparse
import json
import math
import os

from scipy import stats

from shearbench_reports.files import atomic_write
from shearbench_reports.kernel_facts import kernel_facts
from shearbench_reports.programs import add_program_argument, resolve_program

REFERENCE = {"dt": 0.01, "scheme": "exp-event", "precision": "double"}
FAMILY_ERROR = 0.05  # the chance, over all comparisons together, of calling a difference resolved from noise alone
QUANTITIES = (
    # column, label in the md, how it is read from a summary
    ("C2", "C2", lambda s: s["effective_viscosity"]["C2"]),
    ("P_dimensionless", "P*", lambda s: s["dimensionless"]["pressure"]),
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


def variant_rows(groups, precision):
    rows = []
    for (phi, dt, scheme, kernel), summaries in sorted(groups.items()):
        p0 = summaries[0]["parameters"]
        row = {"phi": phi, "restitution": p0["restitution"], "shear_rate_Tn": p0["shear_rate_times_Tn"],
               "n": p0["n"], "dt": dt, "Tn_over_dt": 1.0 / dt, "scheme": scheme, "kernel": kernel,
               "precision": precision[kernel], "seeds": len(summaries),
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


def welch(x, se, n, x_ref, se_ref, n_ref):
    """z, its Welch-Satterthwaite degrees of freedom and the two-sided p-value of x against x_ref."""
    combined = math.hypot(se, se_ref)
    if not combined > 0:
        return math.nan, math.nan, math.nan
    z = (x - x_ref) / combined
    dof = combined**4 / (se**4 / max(n - 1, 1) + se_ref**4 / max(n_ref - 1, 1))
    return z, dof, 2.0 * stats.t.sf(abs(z), dof)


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
                r[column + "_relative_difference"] = (r[column] - ref[column]) / ref[column] if ref[column] else math.nan
                if r is ref:
                    r[column + "_z"], r[column + "_dof"], r[column + "_p"] = 0.0, math.nan, math.nan
                else:
                    r[column + "_z"], r[column + "_dof"], r[column + "_p"] = welch(
                        r[column], r[column + "_se"], r["seeds"], ref[column], ref[column + "_se"], ref["seeds"])
            r["cost_relative_to_reference"] = r["particle_steps"] / ref["particle_steps"]


def main_effects(rows):
    """Per phi, factor and level: the mean over the variants at that level (equal weights), its standard error,
    and z against the reference's level. Levels of one factor share no runs, so they are independent."""
    effects = []
    factors = (("dt", lambda r: r["dt"], REFERENCE["dt"]), ("scheme", lambda r: r["scheme"], REFERENCE["scheme"]),
               ("precision", lambda r: r["precision"], REFERENCE["precision"]))
    for phi in sorted({r["phi"] for r in rows}):
        at_phi = [r for r in rows if r["phi"] == phi]
        for factor, level_of, reference_level in factors:
            levels = {}
            for r in at_phi:
                levels.setdefault(level_of(r), []).append(r)
            pooled = {}
            for level, members in levels.items():
                for column, _, _ in QUANTITIES:
                    k = len(members)
                    mean = sum(m[column] for m in members) / k
                    se = math.sqrt(sum(m[column + "_se"] ** 2 for m in members)) / k
                    pooled[(level, column)] = (mean, se, sum(m["seeds"] for m in members))
            for level in sorted(levels, key=str):
                e = {"phi": phi, "factor": factor, "level": level, "variants": len(levels[level])}
                for column, _, _ in QUANTITIES:
                    mean, se, runs = pooled[(level, column)]
                    ref_mean, ref_se, ref_runs = pooled[(reference_level, column)]
                    e[column], e[column + "_se"] = mean, se
                    e[column + "_relative_difference"] = (mean - ref_mean) / ref_mean if ref_mean else math.nan
                    if level == reference_level:
                        e[column + "_z"], e[column + "_p"] = 0.0, math.nan
                    else:
                        z, _, p = welch(mean, se, runs, ref_mean, ref_se, ref_runs)
                        e[column + "_z"], e[column + "_p"] = z, p
                effects.append(e)
    return effects


COLUMNS = (["phi", "restitution", "shear_rate_Tn", "n", "strain", "dt", "Tn_over_dt", "scheme", "kernel", "precision",
            "seeds", "reference", "steady_from_strain"]
           + [c for q, _, _ in QUANTITIES for c in (q, q + "_se", q + "_relative_difference", q + "_z", q + "_p")]
           + ["C2_scatter_ratio", "particle_steps", "cost_relative_to_reference", "particle_steps_per_s",
              "wall_seconds_per_point"])


def field(value):
    """A CSV field: floats to 10 digits (empty for NaN, no negative zero)."""
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value + 0.0:.10g}"
    return str(value)


def csv_text(rows):
    lines = [",".join(COLUMNS)]
    lines += [",".join(field(r[c]) for c in COLUMNS) for r in rows]
    return "\n".join(lines) + "\n"


def variant_name(r):
    return f"T_n/{r['Tn_over_dt']:.0f} {r['scheme']} {r['precision']}"


def level_name(factor, level):
    return f"T_n/{1.0 / level:.0f}" if factor == "dt" else level


def markdown(rows, effects, revision):
    phis = sorted({r["phi"] for r in rows})
    seeds = sorted({r["seeds"] for r in rows})
    compared = [(r, c) for r in rows if not r["reference"] for c, _, _ in QUANTITIES if not math.isnan(r[c + "_p"])]
    threshold = FAMILY_ERROR / max(len(compared), 1)
    r0 = rows[0]
    md = ["# The speed/accuracy trade on the rheology observables", ""]
    md.append("Made by `python3 -m shearbench_reports.tradeoff_report` from `shearbench rheology suite/studies/tradeoff.toml`"
              + (f" (shearbench {revision})" if revision else "") + ". "
              f"N = {r0['n']}, e = {r0['restitution']:g}, gamma T_n = {r0['shear_rate_Tn']:g}, strain "
              f"{r0['strain']:g} per run, {'/'.join(str(s) for s in seeds)} seeds per variant; the transient is cut "
              "per run (MSER-5 on sigma_xz). Each value is the mean over seeds +- its standard error from the "
              "scatter of the seeds; z is the difference from the reference variant (T_n/100, exp-event, double) "
              "in units of the combined standard error sqrt(SE^2 + SE_ref^2). double = soa, float = simd-float. "
              "C2 = 2 a sigma_xz/(R gamma) (the dimensionless shear stress is C2 times a constant at one shear "
              "rate); P* = p/(rho_p d^2 gamma^2); N1/p = (sigma_xx - sigma_zz)/p, N2/p = (sigma_zz - sigma_yy)/p "
              "(reference/PHYSICS.md sections 7 and 8). Cost: particle-steps per run (exact, for the same strain) "
              "relative to the reference's, and particle-steps/s from the summaries (measured with the machine "
              "shared: indicative only). A difference is **resolved** (bold) when its two-sided p-value (Welch t) "
              f"is below {FAMILY_ERROR:g} / {len(compared)} comparisons = {threshold:.1e}.")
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
                mark = "**" if r[column + "_p"] < threshold else ""
                ztext = "ref" if r["reference"] else f"{mark}{r[column + '_z']:+.1f}{mark}"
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
        md.append("Main effects (each level the mean over the variants at it; relative difference from the "
                  "reference's level, and z):")
        md.append("")
        md.append("| factor | level | variants | " + " | ".join(label for _, label, _ in QUANTITIES) + " |")
        md.append("|---|---|---|" + "---|" * len(QUANTITIES))
        for e in (e for e in effects if e["phi"] == phi):
            cells = []
            for column, _, _ in QUANTITIES:
                if math.isnan(e[column + "_p"]):
                    cells.append(f"{e[column]:.4g} +- {e[column + '_se']:.2g} (ref)")
                else:
                    cells.append(f"{e[column + '_relative_difference']:+.1%} (z {e[column + '_z']:+.1f})")
            md.append(f"| {e['factor']} | {level_name(e['factor'], e['level'])} | {e['variants']} | "
                      + " | ".join(cells) + " |")
        md.append("")

    expected2 = sum(2.0 * stats.t.sf(2.0, r[c + "_dof"]) for r, c in compared)
    expected3 = sum(2.0 * stats.t.sf(3.0, r[c + "_dof"]) for r, c in compared)
    above2 = [(r, c) for r, c in compared if abs(r[c + "_z"]) > 2.0]
    above3 = [(r, c) for r, c in compared if abs(r[c + "_z"]) > 3.0]
    resolved = [(r, c) for r, c in compared if r[c + "_p"] < threshold]
    md.append("## What it shows")
    md.append("")
    md.append(f"{len(compared)} comparisons of a variant with the reference: |z| > 2 in {len(above2)} and |z| > 3 "
              f"in {len(above3)}, against {expected2:.1f} and {expected3:.1f} expected from noise alone if nothing "
              f"differed (Student's t with each comparison's degrees of freedom); resolved: {len(resolved)}.")
    md.append("")
    for r, c in sorted(above3, key=lambda rc: (rc[0]["phi"], -abs(rc[0][rc[1] + "_z"]))):
        label = next(lab for col, lab, _ in QUANTITIES if col == c)
        md.append(f"- |z| > 3: phi = {r['phi']:g}, {variant_name(r)}: {label} {r[c + '_relative_difference']:+.1%} "
                  f"(z = {r[c + '_z']:+.1f}, p = {r[c + '_p']:.1e}" + (", resolved)" if r[c + "_p"] < threshold
                                                                         else ", not resolved)"))
    if above3:
        md.append("")
    pooled = [(e, c) for e in effects for c, _, _ in QUANTITIES if not math.isnan(e[c + "_p"])]
    pooled_threshold = FAMILY_ERROR / max(len(pooled), 1)
    pooled_resolved = [(e, c) for e, c in pooled if e[c + "_p"] < pooled_threshold]
    md.append(f"Main effects: {len(pooled)} comparisons, resolved (p below {FAMILY_ERROR:g} / {len(pooled)}): "
              f"{len(pooled_resolved)}" + ("." if not pooled_resolved else ":"))
    for e, c in pooled_resolved:
        label = next(lab for col, lab, _ in QUANTITIES if col == c)
        md.append(f"- phi = {e['phi']:g}, {e['factor']} {level_name(e['factor'], e['level'])}: {label} "
                  f"{e[c + '_relative_difference']:+.1%} (z = {e[c + '_z']:+.1f})")
    md.append("")
    md.append("The smallest relative difference each quantity could show (3 combined standard errors of a variant "
              "against the reference, median over the variants):")
    md.append("")
    for phi in phis:
        parts = []
        for column, label, _ in QUANTITIES:
            at = sorted(3.0 * math.hypot(r[column + "_se"], ref_se) / abs(ref)
                        for r in rows if r["phi"] == phi and not r["reference"]
                        for ref, ref_se in [reference_value(rows, phi, column)])
            parts.append(f"{label} {at[len(at) // 2]:.0%}")
        md.append(f"- phi = {phi:g}: " + ", ".join(parts))
    md.append("")
    # The variants none of whose quantities is resolved from the reference at
    # either volume fraction, cheapest (fewest particle-steps) first.
    variants = sorted({(r["dt"], r["scheme"], r["precision"]) for r in rows}, key=lambda v: (-v[0], v[1], v[2]))
    clean = []
    for v in variants:
        vr = [r for r in rows if (r["dt"], r["scheme"], r["precision"]) == v]
        if all(not (r[c + "_p"] < threshold) for r in vr for c, _, _ in QUANTITIES):
            worst = max(abs(r[c + "_z"]) for r in vr for c, _, _ in QUANTITIES)
            clean.append((v, worst))
    md.append("Variants with no quantity resolved from the reference at either point (largest |z|), largest dt "
              "first:")
    md.append("")
    for (dt, scheme, precision), worst in clean:
        md.append(f"- T_n/{1.0 / dt:.0f} {scheme} {precision} (largest |z| {worst:.1f})")
    if not clean:
        md.append("- none")
    md.append("")
    md += recommendation(clean, rows)
    return "\n".join(md)


# Among variants the observables cannot tell apart, the tie-break: the
# event-corrected scheme (its binary-collision e error is second order in dt,
# exp-touch's first order: results/accuracy.md) and double precision (float
# gains little speed and loses the oracle crosscheck at 1e-12).
SCHEME_PREFERENCE = ("exp-event", "exp-touch")
PRECISION_PREFERENCE = ("double", "float")


def recommendation(clean, rows):
    md = ["## The default this gives", ""]
    if not clean:
        return md + ["Every variant differs from the reference: the studies should run T_n/100, exp-event, double.",
                     ""]
    steps = {(r["dt"], r["scheme"], r["precision"]): r["particle_steps"] for r in rows}
    best = min((v for v, _ in clean), key=lambda v: (steps[v], SCHEME_PREFERENCE.index(v[1])
                                                      if v[1] in SCHEME_PREFERENCE else 99,
                                                      PRECISION_PREFERENCE.index(v[2])))
    dt, scheme, precision = best
    cheaper = steps[best] / max(steps.values())
    every = len(clean) == len({(r["dt"], r["scheme"], r["precision"]) for r in rows})
    md.append(("No variant's C2, P*, N1/p or N2/p is resolved from the reference at either point: at this "
               "resolution (above) every dt, scheme and precision here gives the same observables. "
               if every else "")
              + f"The cheapest variant with nothing resolved is dt = T_n/{1.0 / dt:.0f} ({cheaper:.2f} of the "
              f"reference's particle-steps); among its equals the rule takes {scheme} and {precision}: "
              f"**dt = T_n/{1.0 / dt:.0f}, {scheme}, {precision}**. The tie-break is not from these observables: "
              "exp-event's binary-collision e error is second order in dt, exp-touch's first (worst over "
              "T_n/T_r in [0, 0.5] and touch phases: 6.8e-4 and 5.3e-2 at T_n/25, 1.8e-4 and 2.6e-2 at T_n/50, "
              "results/accuracy.md), for about 1.2x the cost of a step on soa; float gains about 10 % on the simd "
              "kernels and loses the 1e-12 crosscheck against the oracle. What this cannot exclude: differences "
              f"below the resolution stated above (N = {rows[0]['n']}; a larger box or more seeds would narrow it), "
              f"and other points than the two run here (e = {rows[0]['restitution']:g}, gamma T_n = "
              f"{rows[0]['shear_rate_Tn']:g}, phi = " + " and ".join(f"{p:g}" for p in sorted({r['phi'] for r in rows}))
              + ").")
    md.append("")
    return md


def reference_value(rows, phi, column):
    ref = next(r for r in rows if r["phi"] == phi and r["reference"])
    return ref[column], ref[column + "_se"]


EFFECT_COLUMNS = (["phi", "factor", "level", "variants"]
                  + [c for q, _, _ in QUANTITIES for c in (q, q + "_se", q + "_relative_difference", q + "_z", q + "_p")])


def effects_csv(effects):
    lines = [",".join(EFFECT_COLUMNS)]
    lines += [",".join(field(e[c]) for c in EFFECT_COLUMNS) for e in effects]
    return "\n".join(lines) + "\n"


def main(study_dir, revision, shearbench):
    # The registry's facts (`shearbench kernels --json`) give each kernel's precision.
    precision = {k["name"]: k["precision"] for k in kernel_facts(shearbench)}
    rows = variant_rows(read_points(study_dir), precision)
    add_differences(rows)
    effects = main_effects(rows)
    atomic_write(os.path.join(study_dir, "tradeoff.csv"), csv_text(rows))
    atomic_write(os.path.join(study_dir, "tradeoff_effects.csv"), effects_csv(effects))
    text = markdown(rows, effects, revision)
    atomic_write(os.path.join(study_dir, "tradeoff.md"), text)
    print(text)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_program_argument(parser)
    parser.add_argument("study_dir", help="the tradeoff study's output folder (one summary.json per point)")
    parser.add_argument("revision", nargs="?", default="",
                        help="the git revision of the shearbench that ran the points, stated in the md")
    arguments = parser.parse_args()
    main(arguments.study_dir, arguments.revision, resolve_program(parser, arguments))
