"""hemkit.plot: import hygiene and labels taken from the result's names and units."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hemkit as hk
from hemkit.plot import plot_loop, plot_loops, plot_timeseries

SRC = str(Path(hk.__file__).resolve().parents[1])


def _run(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["PYTHONPATH"] = SRC
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                         check=True)  # fmt: skip
    return res.stdout.strip()


def test_importing_hemkit_plot_keeps_the_users_backend():
    out = _run(
        "import matplotlib, sys; matplotlib.use('svg'); import hemkit, hemkit.plot; "
        "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)"
    )
    assert out == "svg False"


def test_importing_hemkit_does_not_write_the_environment():
    out = _run(
        "import os; before = dict(os.environ); import hemkit as hk, numpy as np; "
        "hk.Ferroelectric180.from_preset(grid=hk.GridParams(4, 4)).simulate([0.0, 1e-3], [0.0, 1e5]); "
        "print(sorted(k for k in set(os.environ) | set(before) if os.environ.get(k) != before.get(k)))"
    )
    assert out == "[]"


def _labels(fig):
    return [ax.get_ylabel() for ax in fig.axes], [ax.get_xlabel() for ax in fig.axes]


@pytest.fixture(scope="module")
def sma_resp():
    m = hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(8, 8))
    t = np.linspace(0.0, 20.0, 81)
    temp = 330.0 - 40.0 * np.sin(np.pi * t / 20.0)
    return m.simulate(t, np.vstack([np.full(t.size, 2e8), temp]), initial_state="austenite")


def test_sma_figures_show_stress_and_temperature(sma_resp, tmp_path):
    ylabels, _ = _labels(plot_timeseries(sma_resp))
    assert ylabels == ["stress σ [MPa]", "temperature T [K]", "strain ε [%]"]
    fig = plot_loop(sma_resp)  # the temperature varies, the stress does not
    ax = fig.axes[0]
    assert ax.get_xlabel() == "temperature T [K]" and ax.get_title() == "strain vs temperature"
    assert np.allclose(ax.lines[0].get_xdata(), sma_resp.inputs[1])
    loops = plot_loops(sma_resp)
    assert [a.get_xlabel() for a in loops.axes] == ["temperature T [K]"]  # constant stress: no panel
    loops.savefig(tmp_path / "sma.png", dpi=60)
    assert (tmp_path / "sma.png").stat().st_size > 1000


def test_ninety_degree_loops_show_polarization_and_strain(tmp_path):
    m = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8))
    t = np.linspace(0.0, 0.5, 101)
    resp = m.simulate(t, 1e6 * (1 - np.cos(4 * np.pi * t)), "depoled")
    fig = plot_loops(resp)
    ylabels, xlabels = _labels(fig)
    assert ylabels == ["polarization P [C/m$^2$]", "strain ε [%]"]  # % in every figure, even < 0.1 %
    assert xlabels == ["field E [MV/m]"] * 2
    assert np.abs(resp.strain).max() < 1e-3
    assert np.allclose(fig.axes[1].lines[0].get_ydata(), resp.strain * 100)
    ylabels, _ = _labels(plot_timeseries(resp))
    assert ylabels[0] == "field E [MV/m]"
    fig.savefig(tmp_path / "loops90.png", dpi=60)
    assert (tmp_path / "loops90.png").stat().st_size > 1000


class _FakeLoopResult:
    """What plot_chatter_comparison reads of a loop result: a field step of size k (MV/m)."""

    def __init__(self, k):
        self.timepts = np.linspace(0.0, 1.0, 11)
        self.field = 1e6 * k * (self.timepts > 0.5)
        self.tracking_error = 1e-4 * k * np.sin(self.timepts)

    def chatter(self):
        return {"field_total_variation": np.abs(np.diff(self.field)).sum(),
                "field_reversals_per_s": 0.0, "rms_tracking_error": 1e-4}  # fmt: skip


@pytest.mark.parametrize(("n", "blocks", "columns"), [(1, 1, 1), (4, 1, 4), (5, 2, 4), (7, 2, 4)])
def test_chatter_comparison_wraps_laws_into_blocks_on_shared_scales(n, blocks, columns):
    from hemkit.plot import plot_chatter_comparison

    fig = plot_chatter_comparison([(f"law {k}", _FakeLoopResult(k + 1)) for k in range(n)])
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(fig.axes) == 2 * blocks * columns and len(visible) == 2 * n
    fields = [ax for ax in visible if ax.get_ylabel().startswith("field")]
    errors = [ax for ax in visible if not ax.get_ylabel().startswith("field")]
    assert len(fields) == len(errors) == n
    # one scale per row kind: the largest step (n MV/m) fits in every field panel
    assert {ax.get_ylim() for ax in fields} == {fields[0].get_ylim()}
    assert fields[0].get_ylim()[1] >= n
    assert {ax.get_ylim() for ax in errors} == {errors[0].get_ylim()}
    width, height = fig.get_size_inches()
    assert width == pytest.approx(4.2 * columns) and height == pytest.approx(5.5 * blocks)
