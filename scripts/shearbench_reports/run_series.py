"""The stress series of a run folder (`shearbench shear --out`, `run`, a rheology point).

Format 2 (stress_series.csv, reference/PHYSICS.md section 8): step, time, strain
(gamma t), contacts_per_particle, sigma_* (total), c_* (collisional), s_*
(streaming), C2. Rheology points written before it hold format 1 instead
(series.csv: step, strain, sigma_total_*, sigma_collisional_*, sigma_streaming_*
with xx, yy, zz and xz only, contacts_per_particle, C2); it is read for one
release, its columns under their format-2 names.
"""

import csv
import os

FORMAT_2 = "stress_series.csv"
FORMAT_1 = "series.csv"
_FORMAT_1_PARTS = {"sigma_total_": "sigma_", "sigma_collisional_": "c_", "sigma_streaming_": "s_"}


def series_path(folder):
    """The folder's series file, format 2 where present, else format 1; None without either."""
    for name in (FORMAT_2, FORMAT_1):
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            return path
    return None


def column_name(name):
    """A column's format-2 name (format 1's sigma_total_xz is sigma_xz, ...)."""
    for old, new in _FORMAT_1_PARTS.items():
        if name.startswith(old):
            return new + name[len(old):]
    return name


def read_series(folder):
    """{column (format-2 name): [values]} of the folder's series; empty fields (C2 undefined) are nan."""
    path = series_path(folder)
    if path is None:
        raise FileNotFoundError(f"{folder}: no {FORMAT_2} (nor a {FORMAT_1} of format 1)")
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = [column_name(name) for name in next(reader)]
        columns = {name: [] for name in header}
        for row in reader:
            for name, value in zip(header, row):
                columns[name].append(float(value) if value != "" else float("nan"))
    return columns
