"""The friction law mu(I) and the dilatancy law phi(I) of a volume-controlled study,
extrapolated to I -> 0.

    /usr/bin/python3 -m shearbench_reports.mu_of_i_report STUDY_DIR [OUT_DIR]

Reads STUDY_DIR/points.csv (`shearbench rheology`: inertial_number, mu and their
standard errors, phi, shear_rate_Tn) and writes OUT_DIR/mu_of_I.csv and
OUT_DIR/mu_of_I.md (OUT_DIR defaults to STUDY_DIR; both written atomically).

For each shear rate with at least three points of I below --max-inertial (default
0.1, the dense, quasi-static side where the small-I expansions hold), it fits by
least squares:
  mu  = mu_0 + b I          and  mu  = mu_0 + b sqrt(I)   (weights 1 / se(mu)^2),
  phi = phi_c - a I         and  phi = phi_c - a sqrt(I)  (unweighted: phi is set),
and reports mu_0 and phi_c with their standard errors (for the weighted fits, scaled
by sqrt(chi2/dof) when that exceeds 1) and chi2/dof. The two forms bracket the
extrapolation: which one the data follow is not decided by a handful of points, so
the spread between them is part of the answer. Points are taken as the study gives
them: the rigid limit (I set by phi alone) is checked by comparing the rates.
"""

import argparse
import csv
import math
import os
import sys

import numpy as np

from shearbench_reports.files import atomic_write

FORMS = {"linear": lambda i: i, "sqrt": np.sqrt}


def fail(message):
    print(f"mu_of_i_report.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_points(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    points = []
    for row in rows:
        try:
            points.append({
                "point": row["point"],
                "phi": float(row["phi"]),
                "rate": float(row["shear_rate_Tn"]),
                "I": float(row["inertial_number"]),
                "mu": float(row["mu"]),
                "mu_se": float(row["mu_se"]),
            })
        except (KeyError, ValueError) as error:
            fail(f"{path}: point {row.get('point', '?')}: {error}")
    return points


def line_fit(x, y, weights):
    """y = c0 + c1 x by weighted least squares: (c0, c1), their standard errors, chi2/dof."""
    x, y, w = np.asarray(x), np.asarray(y), np.asarray(weights)
    design = np.column_stack([np.ones_like(x), x])
    normal = design.T @ (design * w[:, None])
    covariance = np.linalg.inv(normal)
    coefficients = covariance @ (design.T @ (w * y))
    residual = y - design @ coefficients
    dof = len(x) - 2
    chi2_per_dof = float(np.sum(w * residual**2) / dof) if dof > 0 else float("nan")
    return coefficients, np.sqrt(np.diag(covariance)), chi2_per_dof


def fits(points, max_inertial):
    rows = []
    for rate in sorted({p["rate"] for p in points}):
        chosen = sorted((p for p in points if p["rate"] == rate and p["I"] < max_inertial), key=lambda p: p["I"])
        if len(chosen) < 3:
            continue
        inertial = np.array([p["I"] for p in chosen])
        for name, form in FORMS.items():
            x = form(inertial)
            mu = np.array([p["mu"] for p in chosen])
            mu_weights = 1.0 / np.array([p["mu_se"] for p in chosen]) ** 2
            (mu0, mu_slope), (mu0_se, _), mu_chi2 = line_fit(x, mu, mu_weights)
            scale = math.sqrt(mu_chi2) if mu_chi2 > 1 else 1.0
            phi = np.array([p["phi"] for p in chosen])
            (phi_c, phi_slope), (phi_c_se, _), phi_chi2 = line_fit(x, phi, np.ones_like(x))
            # Unweighted: the residual variance sets the errors.
            phi_c_se *= math.sqrt(phi_chi2) if np.isfinite(phi_chi2) else 1.0
            rows.append({
                "shear_rate_Tn": rate, "form": name, "points": len(chosen),
                "I_min": float(inertial.min()), "I_max": float(inertial.max()),
                "mu_0": float(mu0), "mu_0_se": float(mu0_se * scale), "mu_slope": float(mu_slope),
                "mu_chi2_per_dof": mu_chi2,
                "phi_c": float(phi_c), "phi_c_se": float(phi_c_se), "phi_slope": float(-phi_slope),
            })
    return rows


def markdown(rows, points, max_inertial):
    lines = ["# mu(I) and phi(I) extrapolated to I -> 0", "",
             f"Made by `python3 -m shearbench_reports.mu_of_i_report` from points.csv: least squares over the points with "
             f"I < {max_inertial:g} at each shear rate, in I and in sqrt(I) (the module docstring gives "
             "the rule). mu = sign(gamma) sigma_xz / p; I = gamma d / sqrt(p / rho_p).", "",
             "| gamma T_n | form | points | I range | mu_0 | mu chi2/dof | phi_c |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['shear_rate_Tn']:g} | {r['form']} | {r['points']} | {r['I_min']:.3g} to {r['I_max']:.3g} | "
                     f"{r['mu_0']:.3f} +- {r['mu_0_se']:.3f} | {r['mu_chi2_per_dof']:.2f} | "
                     f"{r['phi_c']:.4f} +- {r['phi_c_se']:.4f} |")
    if not rows:
        lines.append("| (no shear rate has three points below the I cut) | | | | | | |")
    lines += ["", "The points:", "", "| point | phi | gamma T_n | I | mu |", "|---|---|---|---|---|"]
    for p in sorted(points, key=lambda p: (p["rate"], p["phi"])):
        lines.append(f"| {p['point']} | {p['phi']:g} | {p['rate']:g} | {p['I']:.4g} | {p['mu']:.4f} +- {p['mu_se']:.4f} |")
    return "\n".join(lines) + "\n"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study", help="a study's output folder (with points.csv)")
    parser.add_argument("out", nargs="?", help="where to write the tables (default: the study folder)")
    parser.add_argument("--max-inertial", type=float, default=0.1, help="fit the points with I below this, > 0")
    args = parser.parse_args(argv[1:])
    max_inertial = args.max_inertial
    if not max_inertial > 0:
        fail(f"--max-inertial={max_inertial:g} is out of range: it must be > 0")
    study = args.study
    out = args.out or study
    if not os.path.isfile(os.path.join(study, "points.csv")):
        fail(f"{study}: no points.csv")
    points = read_points(os.path.join(study, "points.csv"))
    rows = fits(points, max_inertial)
    columns = ["shear_rate_Tn", "form", "points", "I_min", "I_max", "mu_0", "mu_0_se", "mu_slope",
               "mu_chi2_per_dof", "phi_c", "phi_c_se", "phi_slope"]
    text = ",".join(columns) + "\n" + "".join(",".join(f"{r[c]:.10g}" if isinstance(r[c], float) else str(r[c])
                                                      for c in columns) + "\n" for r in rows)
    os.makedirs(out, exist_ok=True)
    atomic_write(os.path.join(out, "mu_of_I.csv"), text)
    atomic_write(os.path.join(out, "mu_of_I.md"), markdown(rows, points, max_inertial))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
