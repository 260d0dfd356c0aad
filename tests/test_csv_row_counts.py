"""Every CSV the library and the command line write has a header and one row per sample."""

import csv
import os
import warnings

import numpy as np
import pytest

import hemkit as hk


def _table_model(preset, cls):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return cls.from_preset(preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


# ------------------------------------------------------------------ CSV row counts of the CLI


def _cli(*args, cwd):
    """Run the command line in this process (start-up is tested by tests/test_cli.py)."""
    from hemkit.cli import main

    old = os.getcwd()
    os.chdir(cwd)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rc = main([*args, "--quiet"])
    finally:
        os.chdir(old)
    assert rc == 0


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


def _signal_args(duration, dt):
    return ["--duration", repr(duration), "--dt", repr(dt)]


@pytest.mark.parametrize(
    "args,n_samples",
    [
        (["simulate", "pzt_180deg_smith2005", "--grid", "8", *_signal_args(0.05, 1e-3)], 51),
        (["simulate", "pzt_90deg_smith2005", "--grid", "8", "--table", "shifted",
          *_signal_args(0.03, 1e-3)], 31),
        (["simulate", "sma_niti_illustrative", "--grid", "8", "--amplitude", "40", "--offset", "345",
          "--frequency", "0.02", "--stress", "2e8", *_signal_args(10.0, 0.5)], 21),
        (["invert", "pzt_180deg_smith2005", "--grid", "8", *_signal_args(0.04, 1e-3)], 41),
        (["invert", "pzt_90deg_smith2005", "--grid", "8", "--amplitude", "5e5", "--offset", "1e6",
          *_signal_args(0.02, 1e-3)], 21),
    ],
)  # fmt: skip
def test_cli_csv_has_one_row_per_sample(args, n_samples, tmp_path):
    """Header plus one row per time sample, every row full. Kills base.to_csv-drop-last etc."""
    out = tmp_path / "o"
    _cli(*args, "--out", str(out), cwd=tmp_path)
    rows = _rows(out / f"{args[0]}.csv")
    assert len(rows) == 1 + n_samples
    assert len({len(r) for r in rows}) == 1
    times = np.array([float(r[0]) for r in rows[1:]])
    dt = float(args[args.index("--dt") + 1])
    np.testing.assert_allclose(times, dt * np.arange(n_samples), rtol=0, atol=1e-12 * dt * n_samples)


def test_cli_demo_and_control_csv_row_counts(tmp_path):
    _cli("demo", "--grid", "8", "--duration", "0.03", "--out", str(tmp_path / "d"), cwd=tmp_path)
    assert len(_rows(tmp_path / "d" / "demo.csv")) == 1 + 31
    spec = tmp_path / "spec.toml"
    spec.write_text("[plant]\ngrid = 8\n[reference]\nduration = 0.01\n")
    _cli("control", str(spec), "--out", str(tmp_path / "c"), cwd=tmp_path)
    rows = _rows(tmp_path / "c" / "control.csv")
    assert len(rows) == 1 + 100  # t = dt * arange(round(0.01 / 1e-4))
    assert len({len(r) for r in rows}) == 1


def test_reproduce_csv_tables_have_every_row(tmp_path):
    """The reproduction's CSV writer (every ``hemkit reproduce`` table).

    Kills reproduce.write_csv-drop-last.
    """
    from hemkit.reproduce._common import write_csv

    rows = [[i, i * i] for i in range(7)]
    assert write_csv(tmp_path, "t.csv", ["a", "b"], rows) == "t.csv"
    got = _rows(tmp_path / "t.csv")
    assert got[0] == ["a", "b"] and len(got) == 1 + len(rows)
    assert got[-1] == ["6", "36"]


# ------------------------------------------------------------------ CSV writers, direct


def test_to_csv_writes_every_row(preset180, tmp_path):
    """HysteresisResponse / InverseResponse .to_csv (the CLI writes through io.write_csv).

    Kills base.to_csv-drop-last, bisection.to_csv-drop-last.
    """
    m = _table_model(preset180, hk.Ferroelectric180)
    t = m.dt * np.arange(23)
    resp = m.simulate(t, 5e5 * np.sin(t * 300.0))
    rows = _rows(resp.to_csv(tmp_path / "s.csv"))
    assert len(rows) == 1 + t.size and float(rows[-1][0]) == t[-1]
    inv = hk.invert(m, t, resp.polarization)
    rows = _rows(inv.to_csv(tmp_path / "i.csv"))
    assert len(rows) == 1 + t.size and float(rows[-1][0]) == t[-1]


def test_write_csv_across_block_boundaries(tmp_path):
    """The blocked writer (65536 rows per block): every row, in order. Kills io.write_csv-block-edge."""
    from hemkit.io import WRITE_BLOCK, write_csv

    n = 2 * WRITE_BLOCK + 3
    data = np.vstack([np.arange(n, dtype=float), np.arange(n) % 2])
    write_csv(tmp_path / "big.csv", ["k", "flag"], data, int_columns=(1,))
    lines = (tmp_path / "big.csv").read_text().splitlines()
    assert len(lines) == 1 + n
    for k in (WRITE_BLOCK - 1, WRITE_BLOCK, 2 * WRITE_BLOCK - 1, n - 1):
        assert lines[1 + k] == f"{float(k)!r},{k % 2}"
