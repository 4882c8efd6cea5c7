"""The random start against the fcc start, point by point.

Usage: python3 -m shearbench_reports.disordered_compare FCC_STUDY RANDOM_STUDY
e.g.   python3 -m shearbench_reports.disordered_compare results/rheology/paper results/rheology/paper-disordered

Reads POINT/summary.json (and POINT/series.csv) of FCC_STUDY (fcc start) and
RANDOM_STUDY (random start) for every point of the second and writes into
RANDOM_STUDY compare.csv: C2, the pressure p and the shear stress sigma_xz
(m/(a T_n^2), p compression positive) with their standard errors, their
differences in units of the combined standard error, the steady-state window,
the band onset and the order at the start and the end; and c2_by_strain.csv:
C2 / (gamma T_n) per strain window of 2, both starts. The standard error of p
is sqrt(se_xx^2 + se_yy^2 + se_zz^2)/3 (the three components' correlations
ignored). Prints the Markdown table of results/rheology/paper-disordered/README.md.
"""

import argparse
import csv
import json
import math
import os
import sys

from shearbench_reports import run_series
from shearbench_reports.files import atomic_open


def load(folder, point):
    path = os.path.join(folder, point, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def measures(s):
    t = s["stress"]["total"]
    p = -(t["xx"]["mean"] + t["yy"]["mean"] + t["zz"]["mean"]) / 3.0
    p_se = math.sqrt(sum(t[c]["standard_error"] ** 2 for c in ("xx", "yy", "zz"))) / 3.0
    return {
        "C2": s["effective_viscosity"]["C2"],
        "C2_se": s["effective_viscosity"]["standard_error"],
        "p": p,
        "p_se": p_se,
        "sxz": t["xz"]["mean"],
        "sxz_se": t["xz"]["standard_error"],
        "from_strain": s["steady_state"]["from_strain"],
        "onset": s["band"]["onset_strain"],
        "S_initial": s["order"]["translational_initial"],
        "q6_initial": s["order"]["q6_initial"],
        "q6_final": s["order"]["q6_final"],
        "overlap": s["order"].get("initial_largest_overlap", 0.0),
        "shear_rate_times_Tn": s["parameters"]["shear_rate_times_Tn"],
    }


def c2_by_strain(folder, point, shear_rate, width=2.0, strain=20.0):
    """Mean C2 / (gamma T_n) over consecutive strain windows of `width` (the point's stress series)."""
    series = run_series.read_series(os.path.join(folder, point))
    rows = list(zip(series["strain"], series["C2"]))
    means = []
    for k in range(int(round(strain / width))):
        values = [c for e, c in rows if k * width <= e < (k + 1) * width]
        means.append(sum(values) / len(values) / shear_rate if values else float("nan"))
    return means


def z(a, a_se, b, b_se):
    return (b - a) / math.sqrt(a_se ** 2 + b_se ** 2)


def main(fcc_study, random_study):
    points = sorted(d for d in os.listdir(random_study)
                    if os.path.isfile(os.path.join(random_study, d, "summary.json")))
    rows = []
    for point in points:
        rnd, fcc = load(random_study, point), load(fcc_study, point)
        if fcc is None:
            print(f"{point}: no fcc-start point in {fcc_study}", file=sys.stderr)
            continue
        a, b = measures(fcc), measures(rnd)
        row = {"point": point}
        for start, m in (("fcc", a), ("random", b)):
            for key, value in m.items():
                row[f"{key}_{start}"] = value
        row["C2_z"] = z(a["C2"], a["C2_se"], b["C2"], b["C2_se"])
        row["p_z"] = z(a["p"], a["p_se"], b["p"], b["p_se"])
        row["sxz_z"] = z(a["sxz"], a["sxz_se"], b["sxz"], b["sxz_se"])
        rows.append(row)
    if not rows:
        sys.exit("no point of the random start is done")
    # When the jump to the upper branch comes: C2 per strain window, both starts.
    with atomic_open(os.path.join(random_study, "c2_by_strain.csv")) as f:
        writer = csv.writer(f)
        writer.writerow(["point", "start", "shear_rate_times_Tn"] + [f"C2_over_gamma_strain_{2 * k}_{2 * k + 2}" for k in range(10)])
        for r in rows:
            g = r["shear_rate_times_Tn_fcc"]
            for start, folder in (("fcc", fcc_study), ("random", random_study)):
                writer.writerow([r["point"], start, g] + [f"{v:.4g}" for v in c2_by_strain(folder, r["point"], g)])
    with atomic_open(os.path.join(random_study, "compare.csv")) as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
    # The Markdown table of README.md: C2 / (gamma T_n) puts the three shear
    # rates on one scale (flat in gamma below the transition, C2 flat above).
    print("| point | C2/(gamma T_n) fcc | random | z | p fcc [1e-6] | random | z | steady from (strain) fcc / random "
          "| band onset | S start fcc / random | Q6 start fcc / random | Q6 end fcc / random |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        g = r["shear_rate_times_Tn_fcc"]
        band = "none" if r["onset_fcc"] is None and r["onset_random"] is None else f"{r['onset_fcc']} / {r['onset_random']}"
        print(
            f"| {r['point']} | {r['C2_fcc'] / g:.3g} +- {r['C2_se_fcc'] / g:.2g} "
            f"| {r['C2_random'] / g:.3g} +- {r['C2_se_random'] / g:.2g} | {r['C2_z']:+.1f} "
            f"| {r['p_fcc'] * 1e6:.3g} +- {r['p_se_fcc'] * 1e6:.2g} | {r['p_random'] * 1e6:.3g} +- {r['p_se_random'] * 1e6:.2g} "
            f"| {r['p_z']:+.1f} | {r['from_strain_fcc']:.3g} / {r['from_strain_random']:.3g} | {band} "
            f"| {r['S_initial_fcc']:.2f} / {r['S_initial_random']:.2f} | {r['q6_initial_fcc']:.2f} / {r['q6_initial_random']:.2f} "
            f"| {r['q6_final_fcc']:.3f} / {r['q6_final_random']:.3f} |"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("fcc_study", help="the study folder of the fcc start (results/rheology/paper)")
    parser.add_argument("random_study", help="the study folder of the random start, where the tables go "
                                             "(results/rheology/paper-disordered)")
    arguments = parser.parse_args()
    main(arguments.fcc_study, arguments.random_study)
