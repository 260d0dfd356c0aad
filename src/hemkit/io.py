"""Reading input signals from CSV and MATLAB files for the command line and scripts.

CSV: a header line naming the columns, then numeric rows. Ferroelectric inputs use the
columns ``t,u`` (time [s], field [V/m]); SMA inputs ``t,stress,temperature`` [s, Pa, K];
inverse targets ``t,y``. MATLAB ``.mat`` files hold the same names as variables.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .exceptions import ParameterError

__all__ = ["read_signal", "write_mat"]


def read_signal(path, columns: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Read the named columns from a CSV or ``.mat`` file; errors name the file and line."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"input file {str(path)!r} not found")
    if path.suffix.lower() == ".mat":
        return _read_mat(path, columns)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ParameterError(f"{path}: not a readable CSV file ({exc})") from None
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if len(rows) < 3:
        raise ParameterError(f"{path}: needs a header line and at least 2 data rows")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise ParameterError(
            f"{path}: missing column(s) {', '.join(missing)}; the header must name {', '.join(columns)}"
            f" (found {', '.join(header)})"
        )
    idx = [header.index(c) for c in columns]
    data = np.empty((len(rows) - 1, len(columns)))
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ParameterError(f"{path}, line {n}: expected {len(header)} values, got {len(row)}")
        for j, i in enumerate(idx):
            try:
                v = float(row[i])
            except ValueError:
                raise ParameterError(f"{path}, line {n}: {columns[j]} = {row[i]!r} is not a number") from None
            if not np.isfinite(v):
                raise ParameterError(f"{path}, line {n}: {columns[j]} = {row[i]!r} is not finite")
            data[n - 2, j] = v
    return {c: data[:, j].copy() for j, c in enumerate(columns)}


def _read_mat(path: Path, columns) -> dict[str, np.ndarray]:
    from scipy.io import loadmat

    try:
        mat = loadmat(path)
    except Exception as exc:  # scipy raises several types for corrupt files
        raise ParameterError(f"{path}: not a readable .mat file ({exc})") from None
    out = {}
    for c in columns:
        if c not in mat:
            raise ParameterError(f"{path}: missing variable {c!r} (need {', '.join(columns)})")
        v = np.asarray(mat[c], dtype=float).ravel()
        if not np.isfinite(v).all():
            raise ParameterError(f"{path}: variable {c!r} has non-finite values")
        out[c] = v
    sizes = {v.size for v in out.values()}
    if len(sizes) != 1:
        raise ParameterError(f"{path}: variables {', '.join(columns)} have different lengths")
    return out


def write_mat(path, **arrays) -> Path:
    """Write arrays to a MATLAB ``.mat`` file atomically."""
    from scipy.io import savemat

    path = Path(path)
    tmp = path.with_name(path.name + ".part.mat")
    savemat(tmp, {k: np.asarray(v) for k, v in arrays.items()})
    tmp.replace(path)
    return path
