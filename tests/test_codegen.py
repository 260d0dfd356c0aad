"""hemkit export-c: the generated C library, compiled with the system compiler, against hemkit.

The C state must equal hemkit's bit for bit (same quantizer, same fused multiply-adds). The
outputs are the same sums in another order: |dS| <= n eps sum w |x| for n cells (the
standard bound for any summation order), so each output may differ by at most
n eps sum(w) (|K_o| + |M_o| |u|) over its integrals.
"""

import shutil
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import hemkit as hk
from hemkit.tables import QuantizedInputs

CC = shutil.which("cc") or shutil.which("gcc")
EPS = np.finfo(float).eps
LEVELS = 33
GRID = 16


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "hemkit", *args], capture_output=True, text=True, cwd=cwd)


def _model(preset, band="auto", grid=GRID):
    p = hk.load_preset(preset)
    q = QuantizedInputs(p.input.field_min, p.input.field_max, LEVELS)
    cls = hk.Ferroelectric180 if p.kind == "ferro180" else hk.Ferroelectric90
    m = cls.from_preset(p, grid=hk.GridParams(grid, grid), dt=1e-4, table="shifted", input_set=q)
    m.table = m.table.with_band(band)
    return m


def _build(out, *opt, exe="demo"):
    cmd = [CC, "-std=c99", *opt, "-Wall", "-Werror", "-pedantic", "-ffp-contract=off", "main.c", "hem.c",
           "-lm", "-o", exe]  # fmt: skip
    b = subprocess.run(cmd, cwd=out, capture_output=True, text=True)
    assert b.returncode == 0, b.stderr


def _export_and_build(tmp_path, preset, *extra, grid=GRID):
    assert CC is not None, "the system C compiler (cc or gcc) is required (issue 27)"
    out = tmp_path / "c"
    r = _cli("export-c", preset, "--out", str(out), "--grid", str(grid), "--levels", str(LEVELS), *extra)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["hem.c", "hem.h", "main.c"]
    _build(out, "-O2")
    return out


def _run(folder, values, *flags, exe="demo"):
    text = "\n".join(repr(float(v)) for v in values)
    r = subprocess.run([f"./{exe}", *flags, "-s"], cwd=folder, input=text, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    rows = np.array([[float(v) for v in ln.split()] for ln in lines if not ln.startswith("state")])
    state = np.array([[float.fromhex(v) for v in ln.split()[1:]] for ln in lines if ln.startswith("state")])
    return rows, state.T


def _sum_bound(m, u):
    """Per-sample bound on |y_C - y_hemkit| from two summation orders of the same n terms."""
    k, mm = (np.asarray(a) for a in m.output_coefficients())
    n = m.weights.size
    scale = n * EPS * m.weights.sum()
    gain_k = np.abs(k[:, 1:]).sum(axis=1)[:, None]
    gain_m = np.abs(mm[:, 1:]).sum(axis=1)[:, None]
    return scale * (gain_k + gain_m * np.abs(u))


@pytest.mark.parametrize("band", ["on", "off"])
def test_c_forward_and_inverse_180_match_hemkit(tmp_path, band):
    out = _export_and_build(tmp_path, "pzt_180deg_smith2005", "--band", band)
    m = _model("pzt_180deg_smith2005", band)
    assert m.table.uses_band == (band == "on")
    u = 2.3e6 * np.sin(2 * np.pi * np.arange(300) / 70)  # beyond the +-2 MV/m range: clamped too
    u[200:] = 4.1e5  # held (creep)
    rows, state = _run(out, u)
    s = hk.TableStepper(m, "depoled")
    ref = np.array([s.step(v) for v in u])
    assert_array_equal(state[0], s.snapshot().fractions.reshape(-1))  # bit for bit
    err = np.abs(rows[:, 1] - ref)
    assert (err <= _sum_bound(m, u)[0]).all()
    assert err.max() <= 1e-15 * np.abs(ref).max()
    # the compensator (warm start): same levels, flags and evaluations
    target = ref  # reachable targets: the forward output
    rows, state = _run(out, target, "-i")
    comp = hk.InverseCompensator(m, initial_state="depoled", warm_start=True)
    got = []
    for v in target:
        got.append((comp.step(v), comp.last["output"], comp.last["forward_calls"]))
    got = np.array(got)
    # u* = (y - A)/B: rounding of A and B relative to the field scale (2 MV/m), not to u ~ 0
    np.testing.assert_allclose(rows[:, 0], got[:, 0], rtol=0, atol=1e-13 * 2e6)
    assert_array_equal(rows[:, 3], got[:, 2])
    assert_array_equal(state[0], comp.snapshot()[0].fractions.reshape(-1))
    assert (rows[:, 2].astype(int) & 4).sum() > 50  # exact hits exercised


@pytest.mark.parametrize("band", ["on", "off"])
def test_c_180_state_is_hemkits_at_O2_and_O3_with_partial_vectors(tmp_path, band):
    """10x10 Gauss grid: N = 100 and N_c = 10 are not multiples of the 8 lanes, so the dense
    tail (N % 8 = 4 cells) and the band's per-row remainder loops run; -O3 -march=native must
    give the same state bit for bit and the same outputs as -O2 (no reassociation either way)."""
    from hemkit.codegen import export_c

    assert CC is not None, "the system C compiler (cc or gcc) is required (issue 27)"
    p = hk.load_preset("pzt_180deg_smith2005")
    q = QuantizedInputs(p.input.field_min, p.input.field_max, LEVELS)
    m = hk.Ferroelectric180.from_preset(p, grid=hk.GridParams(10, 10, rule="gauss"), dt=1e-4, table="shifted",
                                        input_set=q)  # fmt: skip
    m.table = m.table.with_band(band)
    assert m.table.uses_band == (band == "on")
    assert m.weights.size % 8 == 4
    export_c(hk.InverseCompensator(m, initial_state="depoled", warm_start=True), tmp_path)
    _build(tmp_path, "-O2")
    _build(tmp_path, "-O3", "-march=native", exe="demo3")
    u = 2.1e6 * np.sin(2 * np.pi * np.arange(160) / 45)
    u[120:] = -3.3e5  # held
    s = hk.TableStepper(m, "depoled")
    ref = np.array([s.step(v) for v in u])
    comp = hk.InverseCompensator(m, initial_state="depoled", warm_start=True)
    inv = np.array([comp.step(v) for v in ref])
    got = []
    for exe in ("demo", "demo3"):
        rows, state = _run(tmp_path, u, exe=exe)
        assert_array_equal(state[0], s.snapshot().fractions.reshape(-1))
        assert (np.abs(rows[:, 1] - ref) <= _sum_bound(m, u)[0]).all()
        rows_i, state_i = _run(tmp_path, ref, "-i", exe=exe)
        assert_array_equal(state_i[0], comp.snapshot()[0].fractions.reshape(-1))
        np.testing.assert_allclose(rows_i[:, 0], inv, rtol=0, atol=1e-13 * 2e6)
        got.append((rows, rows_i))
    assert_array_equal(got[1][0], got[0][0])  # -O3 outputs == -O2 outputs, bit for bit
    assert_array_equal(got[1][1], got[0][1])


def test_c_forward_and_strain_inverse_90_match_hemkit(tmp_path):
    out = _export_and_build(tmp_path, "pzt_90deg_smith2005", "--output", "strain")
    m = _model("pzt_90deg_smith2005")
    u = 1.9e6 * np.sin(2 * np.pi * np.arange(200) / 55)
    rows, state = _run(out, u)
    s = hk.TableStepper(m, "depoled")
    ref = np.array([s.step(v) for v in u])
    snap = s.snapshot().fractions.reshape(2, -1)
    assert_array_equal(state, snap)  # x+ and x- bit for bit
    assert (np.abs(rows[:, 1:] - ref) <= _sum_bound(m, u).T).all()
    e = 0.9e6 * (1 - np.cos(2 * np.pi * np.arange(120) / 40))  # E >= 0 (seed Remark 6)
    s2 = hk.TableStepper(m, "depoled")
    target = np.array([s2.step(v)[1] for v in e])
    rows, state = _run(out, target, "-i")
    comp = hk.InverseCompensator(m, initial_state="depoled", output="strain", warm_start=True)
    us = np.array([comp.step(v) for v in target])
    np.testing.assert_allclose(rows[:, 0], us, rtol=0, atol=1e-12 * 2e6)  # u* = (y - A)/B amplifies dA
    assert (rows[:, 0] >= 0).all()


def test_export_c_errors(tmp_path):
    out = tmp_path / "c"
    r = _cli("export-c", "sma_niti_illustrative", "--out", str(out))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "ferroelectric" in r.stderr
    assert not out.exists()
    r = _cli("export-c", "pzt_180deg_smith2005", "--out", str(out), "--grid", "8", "--levels", "9")
    assert r.returncode == 0, r.stderr
    before = (out / "hem.c").read_bytes()
    r = _cli("export-c", "pzt_180deg_smith2005", "--out", str(out), "--grid", "8", "--levels", "17")
    assert r.returncode == 2 and "--overwrite" in r.stderr and r.stderr.count("\n") == 1
    assert (out / "hem.c").read_bytes() == before
    r = _cli("export-c", "pzt_180deg_smith2005", "--out", str(out), "--prefix", "Bad-Name")
    assert r.returncode == 2 and "prefix" in r.stderr
    r = _cli("export-c", "pzt_180deg_smith2005", "--out", str(tmp_path / "d"), "--dt", "-1")
    assert r.returncode == 2 and "--dt" in r.stderr and not (tmp_path / "d").exists()
    r = _cli("export-c", "pzt_180deg_smith2005", "--out", str(out), "--grid", "8", "--levels", "17",
             "--overwrite")  # fmt: skip
    assert r.returncode == 0 and (out / "hem.c").read_bytes() != before


def test_generate_c_refuses_a_tracking_compensator():
    """The generated invert_step is the bisection: a search='tracking' compensator is refused by
    name rather than exported as a different search; the same model with the bisection exports."""
    from hemkit.codegen import generate_c

    m = _model("pzt_180deg_smith2005", grid=4)
    with pytest.raises(hk.ParameterError, match="search='tracking'"):
        generate_c(hk.InverseCompensator(m, initial_state="depoled", search="tracking"))
    assert "invert_step" in generate_c(hk.InverseCompensator(m, initial_state="depoled")).source
