"""Generated C for embedded targets: a table-driven model and its compensator as a C99 library.

:func:`export_c` writes ``<prefix>.h`` and ``<prefix>.c`` (the tables, weights and initial
state as const arrays; libm only) and an example ``main.c``. The C functions mirror the
streaming kernels of ``hemkit._kernels.realtime`` (quantizer, dense or active-band table step,
periodic flush, the warm-started bisection with the exact correction of
``hemkit._kernels.inverse``), generated from the very buffer an
:class:`~hemkit.inverse.InverseCompensator` steps, so C and Python use the same numbers.

This package imports only ``hemkit.models`` and ``hemkit.inverse`` (and ``hemkit.io`` for the
atomic writes); the CLI command is :mod:`hemkit.codegen.command`.
"""

from __future__ import annotations

from pathlib import Path

from ..exceptions import ParameterError

# numpy and the numba kernels are imported inside the functions: the CLI imports
# hemkit.codegen.command (and so this package) while building its parser, and `hemkit --version`
# must not pay for numba (bench_import.py).

__all__ = ["CExport", "export_c", "generated_files"]

_SOURCE_DIR = Path(__file__).with_name("templates")


def generated_files(prefix: str = "hem") -> tuple[str, str, str]:
    """Names of the files :func:`export_c` writes: header, source, example main."""
    return f"{prefix}.h", f"{prefix}.c", "main.c"


class CExport:
    """The generated sources of one model (text only; :func:`export_c` writes them).

    Attributes
    ----------
    header, source, example : str
        ``<prefix>.h``, ``<prefix>.c`` and ``main.c``.
    table_bytes : int
        Bytes of const data (table planes, level offsets, band rows, weights, initial state).
    state_bytes : int
        ``sizeof`` the state struct (approximately: arrays plus counters).
    """

    def __init__(self, header: str, source: str, example: str, table_bytes: int, state_bytes: int):
        self.header = header
        self.source = source
        self.example = example
        self.table_bytes = table_bytes
        self.state_bytes = state_bytes


def _check_prefix(prefix: str) -> str:
    if not (isinstance(prefix, str) and prefix.isidentifier() and prefix.isascii() and prefix.islower()):
        raise ParameterError(f"prefix must be a lowercase C identifier (e.g. 'hem'), got {prefix!r}")
    return prefix


def _hex(values) -> str:
    """C99 hexadecimal literals (exact), 4 per line."""
    import numpy as np

    vals = [float(v).hex() for v in np.asarray(values, dtype=float).ravel()]
    lines = [", ".join(vals[i : i + 4]) for i in range(0, len(vals), 4)]
    return ",\n    ".join(lines) if lines else "0"


def _ints(values) -> str:
    import numpy as np

    vals = [str(int(v)) for v in np.asarray(values).ravel()]
    lines = [", ".join(vals[i : i + 16]) for i in range(0, len(vals), 16)]
    return ",\n    ".join(lines) if lines else "0"


def _exportable_buffer(compensator):
    """The compensator's streaming buffer, or ParameterError if export-c cannot generate it."""
    buf = compensator.buffer
    if buf is None:
        raise ParameterError(
            "export-c supports the table-driven 180- and 90-degree models with affine outputs "
            "(not the 'hemtool' or mesoscopic 90-degree strains, nor the SMA)"
        )
    if getattr(compensator, "search", "bisection") != "bisection":
        # the generated invert_step is the bounded-cost bisection (its worst case is what a
        # real-time budget is sized by); exporting it for a tracking compensator would change
        # the work per step without saying so
        raise ParameterError(
            f"export-c generates the bisection compensator; this one has "
            f"search={compensator.search!r} (build it with search='bisection' to export)"
        )
    return buf


def generate_c(compensator, *, prefix: str = "hem", description: str = "") -> CExport:
    """The C sources of ``compensator``'s model, inverse settings and current state.

    Parameters
    ----------
    compensator : InverseCompensator
        Built on a table-driven 180- or 90-degree model (its fast path: ``compensator.buffer``
        is not None); its output, search range, warm start and state are exported.
    prefix : str, default 'hem'
        C identifier prefix and file stem.
    description : str
        One line for the file headers (model, preset, grid).

    Raises
    ------
    ParameterError
        If ``prefix`` is not a C identifier, the compensator has no table-driven fast path
        (``compensator.buffer`` is None), or it uses ``search='tracking'`` (the generated
        ``invert_step`` is the bounded-cost bisection).
    """
    import numpy as np

    from .._kernels import realtime as _kr

    prefix = _check_prefix(prefix)
    b = _exportable_buffer(compensator)
    kind90 = b[_kr.H_KIND] != 0.0
    n = int(b[_kr.H_N])
    nc = int(b[_kr.H_NC])
    ni = n // nc
    n_lev = int(b[_kr.H_NLEV])
    stride = int(b[_kr.O_PLANE_STRIDE])
    planes = 6 if kind90 else 2
    tab = compensator.model.table
    n_entries = tab.n_entries
    n_rows = n_entries // nc

    def seg(slot, size):
        o = int(b[slot])
        return b[o : o + size]

    plane_arr = seg(_kr.O_PLANE0, planes * stride).reshape(planes, stride)[:, :n_entries]
    offsets = seg(_kr.O_OFFSETS, n_lev)
    lo = seg(_kr.O_LO, n_rows)
    hi = seg(_kr.O_HI, n_rows)
    w = seg(_kr.O_W, n)
    x0 = seg(_kr.O_X, n)
    xm0 = seg(_kr.O_XM, n) if kind90 else None
    n_out = 2 if kind90 else 1
    rows = [b[_kr.H_OUT + 8 * o : _kr.H_OUT + 8 * o + 8] for o in range(n_out)]
    names = compensator.model.output_names
    P = prefix.upper()
    subs = {
        "@P@": P,
        "@p@": prefix,
        "@DESCRIPTION@": description or type(compensator.model).__name__,
        "@NI@": str(ni),
        "@NC@": str(nc),
        "@N_LEVELS@": str(n_lev),
        "@N_ROWS@": str(n_rows),
        "@N_ENTRIES@": str(n_entries),
        "@N_PLANES@": str(planes),
        "@N_OUTPUTS@": str(n_out),
        "@KIND90@": "1" if kind90 else "0",
        "@BAND@": "1" if b[_kr.H_BAND] != 0.0 else "0",
        "@U_MIN@": float(b[_kr.H_UMIN]).hex(),
        "@INV_STEP@": float(b[_kr.H_INVSTEP]).hex(),
        "@STEP@": float(b[_kr.I_STEP]).hex(),
        "@ROUNDING@": str(int(b[_kr.H_ROUND])),
        "@LEV0@": str(int(b[_kr.I_LEV0])),
        "@M@": str(int(b[_kr.I_M])),
        "@EXACT@": "1" if b[_kr.I_EXACT] != 0.0 else "0",
        "@WARM@": "1" if b[_kr.I_WARM] != 0.0 else "0",
        "@HALF@": str(int(b[_kr.I_HALF])),
        "@DIRECTION@": float(b[_kr.I_DIRECTION]).hex(),
        "@TOL@": float(b[_kr.I_TOL]).hex(),
        "@ROW@": str(int(b[_kr.I_ROW])),
        "@OUTPUT_NAMES@": ", ".join(f'"{s}"' for s in names),
        "@INVERTED@": names[int(b[_kr.I_ROW])],
        "@OUT_ROWS@": _hex(np.concatenate(rows)),
        "@W@": _hex(w),
        "@X0@": _hex(x0),
        "@XM0@": _hex(xm0) if kind90 else "0",
        "@PLANES@": ",\n  ".join("{\n    " + _hex(p) + "\n  }" for p in plane_arr),
        "@OFFSETS@": _ints(offsets),
        "@BAND_LO@": _ints(lo),
        "@BAND_HI@": _ints(hi),
    }
    texts = []
    for name in ("header.h.in", "source.c.in", "main.c.in"):
        text = (_SOURCE_DIR / name).read_text(encoding="utf-8")
        for key, val in subs.items():
            text = text.replace(key, val)
        texts.append(text)
    int_bytes = 8 * n_lev + 4 * 2 * n_rows
    table_bytes = 8 * (planes * n_entries + n * (3 if kind90 else 2)) + int_bytes
    state_bytes = 8 * n * (2 if kind90 else 1) + 8 * (8 + n_out)
    return CExport(*texts, table_bytes=table_bytes, state_bytes=state_bytes)


def export_c(compensator, out, *, prefix: str = "hem", overwrite: bool = False,
             description: str = "") -> list[Path]:  # fmt: skip
    """Write ``<prefix>.h``, ``<prefix>.c`` and ``main.c`` into folder ``out``; return the paths.

    Each file is written atomically (``hemkit.io.atomic_target``); existing files are refused
    (ParameterError) before anything is written unless ``overwrite``.

    Raises
    ------
    ParameterError
        If the output folder exists and is not a directory, or a file to write exists and
        ``overwrite`` is false.
    """
    from ..io import atomic_target

    prefix = _check_prefix(prefix)
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise ParameterError(f"--out {folder} exists and is not a directory")
    names = generated_files(prefix)
    if not overwrite:
        for name in names:
            if (folder / name).exists():
                raise ParameterError(f"{folder / name} already exists; pass --overwrite to replace it")
    gen = generate_c(compensator, prefix=prefix, description=description)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in zip(names, (gen.header, gen.source, gen.example), strict=True):
        with atomic_target(folder / name, overwrite=overwrite) as tmp:
            tmp.write_text(text, encoding="utf-8")
        paths.append(folder / name)
    return paths
