"""Reading and writing signal files (CSV and MATLAB ``.mat``) for the command line and scripts.

CSV: a header line naming the columns, then numeric rows separated by commas. One column
convention serves reading and writing: hemkit writes ``time_s, field_V_per_m,
polarization_C_per_m2, ...`` (name and unit) and reads both those names and the short
ones (``t, u``; ``t, stress, temperature``; ``t, y``), see :data:`COLUMN_ALIASES`. So a file
hemkit wrote can be read back (``simulate.csv`` as the ``--input`` of another run, or as an
inverse ``--target``). A UTF-8 byte-order mark (as Excel writes) is accepted.

Large files are read with NumPy's compiled parser (memory: the numeric array, 8 bytes per
value, never a list of Python rows) and written in blocks of rows; every file is written
to a unique temporary file in the target folder and renamed into place, so a reader or a
concurrent writer never sees a partial or mixed file (:func:`atomic_target`).
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
import warnings
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

from .exceptions import ParameterError

__all__ = ["COLUMN_ALIASES", "atomic_target", "read_signal", "write_csv", "write_mat"]

#: Canonical column -> the header names accepted for it (short name first, then the names
#: hemkit writes). Matching ignores case and surrounding spaces.
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "t": ("t", "time", "time_s"),
    "u": ("u", "field", "field_V_per_m", "E"),
    "stress": ("stress", "stress_Pa"),
    "temperature": ("temperature", "temperature_K", "T"),
    "y": ("y", "target"),
    "polarization": ("polarization", "polarization_C_per_m2", "target_polarization"),
    "strain": ("strain", "target_strain"),
}

#: rows formatted per block when writing CSV (bounds the text held in memory)
WRITE_BLOCK = 65536


def _aliases(column: str, extra: Mapping[str, Sequence[str]] | None) -> tuple[str, ...]:
    names = (column, *COLUMN_ALIASES.get(column, ()), *((extra or {}).get(column, ())))
    return tuple(dict.fromkeys(n.lower() for n in names))


def read_signal(path, columns: tuple[str, ...], *, aliases: Mapping[str, Sequence[str]] | None = None):
    """Read the named columns from a CSV or ``.mat`` file.

    Parameters
    ----------
    path : path
        A ``.csv`` (any other suffix is read as CSV) or ``.mat`` file.
    columns : tuple of str
        Canonical column names (keys of :data:`COLUMN_ALIASES` or literal header names).
    aliases : mapping, optional
        Further accepted header names per column.

    Returns
    -------
    dict of str to ndarray
        One float64 array of shape (n_rows,) per column, finite values only.

    Raises
    ------
    ParameterError
        The file is missing, unreadable, lacks a column, or holds a non-numeric, non-finite
        or complex value; the message names the file, line (or variable) and column.
    """
    path = Path(path)
    if path.is_dir():
        raise ParameterError(f"input {str(path)!r} is a directory, not a CSV or .mat file")
    if not path.is_file():
        raise ParameterError(f"input file {str(path)!r} not found")
    if path.suffix.lower() == ".mat":
        return _read_mat(path, columns, aliases)
    return _read_csv(path, columns, aliases)


def _read_header(fh, path: Path) -> tuple[list[str], int]:
    """The header fields and its line number (1-based), skipping blank lines."""
    for n, line in enumerate(fh, start=1):
        if line.strip():
            return [h.strip() for h in line.rstrip("\r\n").split(",")], n
    raise ParameterError(f"{path}: empty file; needs a header line and at least 2 data rows")


def _read_csv(path: Path, columns, aliases) -> dict[str, np.ndarray]:
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            header, hline = _read_header(fh, path)
            idx = _column_indices(path, header, columns, aliases)
            try:
                with warnings.catch_warnings():  # "input contained no data": reported below
                    warnings.simplefilter("ignore", UserWarning)
                    data = np.loadtxt(fh, delimiter=",", dtype=np.float64, ndmin=2, comments=None)
            except ValueError:
                data = None  # locate the bad line exactly below
    except UnicodeDecodeError as exc:
        raise ParameterError(
            f"{path}: not a UTF-8 text CSV file ({exc.reason} at byte {exc.start})"
        ) from None
    if data is None or (data.size and data.shape[1] != len(header)) or not np.isfinite(data).all():
        _diagnose(path, header, hline, idx, columns)
        raise ParameterError(f"{path}: not a readable CSV file")  # pragma: no cover - _diagnose raises
    if data.shape[0] < 2:
        raise ParameterError(f"{path}: needs a header line and at least 2 data rows, got {data.shape[0]}")
    return {c: np.ascontiguousarray(data[:, i]) for c, i in zip(columns, idx, strict=True)}


def _column_indices(path: Path, header: list[str], columns, aliases) -> list[int]:
    lower = [h.lower() for h in header]
    idx, missing = [], []
    for c in columns:
        hit = next((lower.index(a) for a in _aliases(c, aliases) if a in lower), None)
        if hit is None:
            missing.append(c)
        idx.append(hit)
    if missing:
        accepted = "; ".join(f"{c}: {' or '.join(_aliases(c, aliases))}" for c in missing)
        raise ParameterError(
            f"{path}: missing column(s) {', '.join(missing)} (accepted names: {accepted}); "
            f"found {_describe_header(header)}"
        )
    return idx


_NAME = re.compile(r"^[\w .()\[\]/^*+-]{1,64}$")


def _describe_header(header: list[str]) -> str:
    """The header's names, if they look like column names; never a data line of another file.

    A path that points at the wrong file (a log, a key file) must not have its first line
    echoed into a message (or a batch log).
    """
    if not any(header):
        return "no names"
    if len(header) <= 32 and all(_NAME.match(h) for h in header if h):
        return ", ".join(header)
    return f"no header of column names (the first line has {len(header)} field(s); not shown)"


def _diagnose(path: Path, header, hline: int, idx, columns) -> None:
    """Find the first bad line of a CSV the fast parser refused; raise naming it."""
    with path.open(newline="", encoding="utf-8-sig") as fh:
        for n, line in enumerate(fh, start=1):
            if n <= hline or not line.strip():
                continue
            row = line.rstrip("\r\n").split(",")
            if len(row) != len(header):
                raise ParameterError(f"{path}, line {n}: expected {len(header)} values, got {len(row)}")
            for j, v in enumerate(row):
                name = header[j] or f"column {j + 1}"
                try:
                    x = float(v)
                except ValueError:
                    raise ParameterError(
                        f"{path}, line {n}: {name} = {v.strip()!r} is not a number"
                    ) from None
                if not np.isfinite(x):
                    raise ParameterError(f"{path}, line {n}: {name} = {v.strip()!r} is not finite")
    raise ParameterError(f"{path}: not a readable CSV file")


def _read_mat(path: Path, columns, aliases) -> dict[str, np.ndarray]:
    from scipy.io import loadmat

    try:
        mat = loadmat(path)
    except Exception as exc:  # scipy raises several types for corrupt files
        raise ParameterError(f"{path}: not a readable .mat file ({type(exc).__name__}: {exc})") from None
    out = {}
    keys = {k.lower(): k for k in mat if not k.startswith("__")}
    for c in columns:
        key = next((keys[a] for a in _aliases(c, aliases) if a in keys), None)
        if key is None:
            raise ParameterError(
                f"{path}: missing variable {c!r} (need {', '.join(columns)}; has {', '.join(keys.values())})"
            )
        v = mat[key]
        if not isinstance(v, np.ndarray) or v.dtype.kind not in "biuf":
            kind = {"U": "a string", "S": "a string", "O": "a cell array", "V": "a struct", "c": "complex"}
            what = kind.get(getattr(v, "dtype", np.dtype("O")).kind, type(v).__name__)
            raise ParameterError(f"{path}: variable {key!r} is {what}; expected a real numeric vector")
        if v.ndim > 2 or (v.ndim == 2 and min(v.shape) > 1):
            raise ParameterError(
                f"{path}: variable {key!r} has shape {v.shape}; expected a vector (1 x N or N x 1)"
            )
        v = v.astype(np.float64).ravel()
        if not np.isfinite(v).all():
            i = int(np.argmax(~np.isfinite(v)))
            raise ParameterError(
                f"{path}: variable {key!r} has non-finite values ({key}[{i}] = {float(v[i])!r})"
            )
        out[c] = v
    sizes = {c: v.size for c, v in out.items()}
    if len(set(sizes.values())) != 1:
        raise ParameterError(
            f"{path}: variables have different lengths ({', '.join(f'{c}: {n}' for c, n in sizes.items())})"
        )
    n = next(iter(sizes.values()))
    if n < 2:
        raise ParameterError(f"{path}: needs at least 2 samples, got {n}")
    return out


# ---------------------------------------------------------------------------- writing
@contextlib.contextmanager
def atomic_target(path, *, overwrite: bool = True) -> Iterator[Path]:
    """Yield a unique temporary path next to ``path``; rename it onto ``path`` on success.

    The temporary file is created with :func:`tempfile.mkstemp` in the target folder (same
    file system, so the rename is atomic). On any exception, including KeyboardInterrupt, it
    is removed. With ``overwrite=False`` an existing ``path`` is never replaced, even by a
    concurrent writer (a hard link creates the name or fails).
    """
    path = Path(path)
    tmp = temp_file(path.parent, path.name)
    try:
        yield tmp
        commit(tmp, path, overwrite=overwrite)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def temp_file(folder, name: str) -> Path:
    """A new empty file with a unique name in ``folder`` that will become ``name``.

    Created by :func:`tempfile.mkstemp` (mode 0600), then given the permissions a plain
    ``open()`` would (0666 minus the umask), so the renamed output is not private.
    """
    suffix = Path(name).suffix
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=f".part{suffix}")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
    except (AttributeError, OSError):  # pragma: no cover - platforms without fchmod
        pass
    os.close(fd)
    return Path(tmp)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def commit(tmp: Path, path: Path, *, overwrite: bool) -> None:
    """Move a finished temporary file onto ``path`` atomically (see :func:`atomic_target`)."""
    if tmp.stat().st_size == 0:
        raise ParameterError(f"{path}: nothing was written (0 bytes); the file was not created")
    if overwrite:
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path)  # atomic create-if-absent
    except FileExistsError:
        raise ParameterError(f"{path} already exists; pass --overwrite to replace it") from None
    except OSError:  # file systems without hard links
        if path.exists():
            raise ParameterError(f"{path} already exists; pass --overwrite to replace it") from None
        os.replace(tmp, path)
        return
    tmp.unlink()


def format_rows(data: np.ndarray, int_columns: Sequence[int] = ()) -> str:
    """CSV text of the rows of ``data`` (n_rows, n_columns), round-trip exact.

    Floats get 15, 16 or 17 significant digits (the fewest of these that read back to the
    same double; identical to ``repr`` for all but ~1 in 20000 values), in ``repr``'s
    layout; ``int_columns`` are written as integers. A compiled kernel does the work; values
    it does not handle (|x| < 1e-280 or > 1e290) fall back to ``repr``.
    """
    from ._kernels.textio import POW10_HI, POW10_LO
    from ._kernels.textio import format_rows as kernel

    data = np.ascontiguousarray(data, dtype=np.float64)
    n, c = data.shape
    if not n:
        return ""
    is_int = np.zeros(c, dtype=np.bool_)
    is_int[list(int_columns)] = True
    buf = np.empty(data.size * 27, dtype=np.uint8)
    size, bad = kernel(data, is_int, buf, POW10_HI, POW10_LO)
    if bad < 0:
        return buf[:size].tobytes().decode("ascii")
    fmt = ",".join("%d" if is_int[j] else "%r" for j in range(c)) + "\n"
    values = data.tolist()
    if int_columns:
        values = [[int(v) if is_int[j] else v for j, v in enumerate(r)] for r in values]
    return (fmt * n) % tuple(v for r in values for v in r)


def write_csv(path, names: Sequence[str], data, *, int_columns: Sequence[int] = (), overwrite: bool = True):
    """Write a header line and the columns of ``data`` as CSV, atomically; return the path.

    Parameters
    ----------
    path : path
        Target file.
    names : sequence of str
        Column names (header line).
    data : array_like, shape (n_columns, n_rows)
        Signals, time last (the library's convention).
    int_columns : sequence of int, optional
        Columns written as integers (flags, counts).
    overwrite : bool, default True
        Replace an existing file (False: refuse, see :func:`atomic_target`).

    Raises
    ------
    ParameterError
        If ``data`` is not of shape (len(names), n_rows).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "signal.csv"
    >>> _ = write_csv(path, ["t", "u"], np.array([[0.0, 0.1], [1.0, 2.0]]))
    >>> print(path.read_text(), end="")
    t,u
    0.0,1.0
    0.1,2.0
    >>> read_signal(path, ("t", "u"))
    {'t': array([0. , 0.1]), 'u': array([1., 2.])}
    """
    data = np.asarray(data, dtype=np.float64)
    if data.ndim != 2 or data.shape[0] != len(names):
        raise ParameterError(f"data must have shape ({len(names)}, n_rows), got {data.shape}")
    path = Path(path)
    with atomic_target(path, overwrite=overwrite) as tmp, tmp.open("w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(names) + "\n")
        for a in range(0, data.shape[1], WRITE_BLOCK):
            fh.write(format_rows(data[:, a : a + WRITE_BLOCK].T, tuple(int_columns)))
    return path


def write_mat(path, *, overwrite: bool = True, **arrays) -> Path:
    """Write arrays to a MATLAB ``.mat`` file atomically; return the path."""
    from scipy.io import savemat

    path = Path(path)
    with atomic_target(path, overwrite=overwrite) as tmp, tmp.open("wb") as fh:
        savemat(fh, {k: np.asarray(v) for k, v in arrays.items()})
    return path
