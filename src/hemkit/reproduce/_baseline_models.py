"""The records, fits and fitted-model interface of the baselines study (:mod:`.baselines`).

Three synthetic worlds (HEM, PI, Preisach) make the records; :func:`fit_hem` fits the HEM with
:func:`hemkit.calibrate.fit`; :class:`Fitted` puts every fitted model behind one interface
(simulate, inverse) and :func:`_time_per_step` times it. Split out of ``baselines.py``, which
re-exports the public names.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..classical.identify import default_pi_thresholds, fit_generalized_pi, fit_pi, fit_preisach
from ..classical.pi import PrandtlIshlinskii
from ..classical.preisach import PreisachModel
from ..exceptions import HemkitWarning
from ..models import Ferroelectric180
from ..params import DensityParams, Ferro180Material, GridParams, load_preset

MODELS = ("HEM thermal", "HEM athermal", "PI", "GPI", "Preisach")
WORLDS = ("HEM", "PI", "Preisach")
E_MAX = 2.0e6  # V/m, the preset's input range
#: inverse levels of every model in the comparison (PI uses its exact inverse operator)
N_LEVELS = 1025
#: Preisach smoothness penalty used in the comparison (dimensionless, see fit_preisach)
SMOOTHNESS = 1e-4


# ------------------------------------------------------------------------------ records
@dataclass(frozen=True)
class ComparisonRecord:
    """One input/output record (the outputs noisy, with offset)."""

    name: str
    timepts: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    clean: np.ndarray
    skip: int
    offset: float
    hold: int = -1  # first sample of the held field (creep record)


def _signals(fast: bool):
    """Input waveforms (V/m): training, minor loops, fast sweep, creep; and dt [s]."""
    per = 100 if fast else 400  # samples per 1-s cycle
    dt = 1.0 / per
    n = 4 * per
    t = dt * np.arange(n + 1)
    amp = E_MAX * (1.0 - 0.6 * np.clip(t - 1.0, 0, None) / 3.0)
    train = amp * np.sin(2 * np.pi * t)
    skip = per // 4  # first global maximum: afterwards the initial state is wiped out
    minor = _minor_loops(t)
    # creep: up to +E_max, down to -E_max, up to the hold field, hold for 5 s
    ramp = np.linspace(0.0, 1.0, per // 4 + 1)[1:]
    hold_field = 0.9e6
    creep = np.concatenate(
        [
            [0.0],
            E_MAX * ramp,
            E_MAX * (1 - 2 * ramp),
            -E_MAX + (hold_field + E_MAX) * ramp,
            np.full(5 * per, hold_field),
        ]
    )
    return dt, t, train, skip, minor, creep, creep.size - 5 * per


def _minor_loops(t):
    """Quarter cycle to +E_max, then minor loops about +0.6 and -0.5 MV/m (amplitude 0.7-0.9)."""
    u = np.empty_like(t)
    first = t <= 0.25
    u[first] = E_MAX * np.sin(2 * np.pi * t[first])
    s = t[~first] - 0.25
    bias = np.where(s < 1.75, 0.6e6, -0.5e6)
    amp = np.where(s < 1.75, 0.8e6, 0.9e6)
    u[~first] = bias + amp * np.cos(2 * np.pi * 2.0 * s)
    return np.clip(u, -E_MAX, E_MAX)


def _truth_models(kind: str, fast: bool, relaxation_time: float, dt: float):
    """The world's true model (with ``simulate``) and its initial state name."""
    if kind == "HEM":
        p = load_preset("pzt_180deg_smith2005")
        mat = dataclasses.replace(p.material, relaxation_time=relaxation_time)
        n = 16 if fast else 32
        return Ferroelectric180(mat, p.densities, GridParams(n, n), rates="thermal", dt=dt), "depoled"
    if kind == "PI":
        r = default_pi_thresholds(np.array([-E_MAX, E_MAX]))
        w = 1.2e-7 * np.exp(-(((r - 0.75e6) / 0.35e6) ** 2))
        return PrandtlIshlinskii(r, w, linear_weight=0.5e-7, input_range=(-E_MAX, E_MAX), dt=dt), "virgin"
    n = 16
    mu = PreisachModel(np.tril(np.ones((n, n))), (-E_MAX, E_MAX))
    a, b = mu.alpha, mu.beta
    dens = np.exp(-0.5 * (((a - b) / 2 - 0.75e6) / 0.25e6) ** 2 - 0.5 * (((a + b) / 2) / 0.3e6) ** 2)
    dens *= 0.40 / dens.sum()
    return PreisachModel(dens, (-E_MAX, E_MAX), linear_weight=0.5e-7, dt=dt), "demagnetized"


def make_records(
    world: str,
    fast: bool,
    rng: np.random.Generator,
    *,
    relaxation_time: float = 7.0,
    noise: float = 0.005,
    offset: float = 0.02,
):
    """Records of a world: train, minor loops, fast sweep, creep (noise: fraction of loop height).

    Returns
    -------
    records : dict of ComparisonRecord
    truth : the true model (the plant of the inverse-compensation test)
    initial : its initial state name
    """
    dt, t, train, skip, minor, creep, hold = _signals(fast)
    truth, init = _truth_models(world, fast, relaxation_time, dt)
    out = {}
    height = None
    waves = {
        "train": (t, train),
        "minor": (t, minor),
        "rate": (t / 10.0, train),
        "creep": (dt * np.arange(creep.size), creep),
    }
    for name, (tt, uu) in waves.items():
        clean = truth.simulate(tt, uu, initial_state=init).outputs[0]
        if height is None:
            height = float(np.ptp(clean[skip:]))
        y = clean + offset + noise * height * rng.standard_normal(clean.size)
        hold_at = hold if name == "creep" else -1
        out[name] = ComparisonRecord(name, tt, uu, y, clean + offset, skip, offset, hold_at)
    return out, truth, init


# ------------------------------------------------------------------------------ HEM fits
@dataclass(frozen=True)
class HemFit:
    """A fitted HEM: the model, the output offset [C/m^2], fitted values and the solver status."""

    model: Ferroelectric180
    offset: float
    parameters: dict
    nfev: int
    success: bool

    @property
    def n_parameters(self) -> int:
        """Fitted numbers (including the offset)."""
        return len(self.parameters) + 1


_HEM_NAMES = {
    "athermal": (
        "remanence_polarization",
        "inverse_susceptibility",
        "coercive_mean",
        "coercive_log_std",
        "interaction_std",
    ),
    "thermal": (
        "remanence_polarization",
        "inverse_susceptibility",
        "coercive_mean",
        "coercive_log_std",
        "interaction_std",
        "thermal_beta",
        "relaxation_time",
    ),
}


def _hem_model(rates: str, values: dict, grid: GridParams, dt: float) -> Ferroelectric180:
    mat = Ferro180Material(
        values["remanence_polarization"],
        values["inverse_susceptibility"],
        values.get("relaxation_time", 1.0),
        thermal_beta=values.get("thermal_beta"),
    )
    dens = DensityParams(values["coercive_mean"], values["coercive_log_std"], values["interaction_std"])
    if rates == "athermal":
        return Ferroelectric180(mat, dens, grid, rates="athermal", method="slow_input", dt=dt)
    return Ferroelectric180(mat, dens, grid, rates="thermal", dt=dt)


def _initial_guess(u, y, skip, rates):
    """Data-driven start: offset = mean, P_R from the loop height, E_c from the zero crossings."""
    yy, uu = y[skip:], u[skip:]
    off = float(np.mean(yy))
    half = 0.5 * float(np.ptp(yy))
    cross = np.nonzero(np.diff(np.sign(yy - off)) != 0)[0]
    ec = float(np.median(np.abs(uu[cross]))) if cross.size else 0.3 * float(np.abs(uu).max())
    umax = float(np.abs(uu).max())
    guess = {
        "remanence_polarization": 0.7 * half,
        "inverse_susceptibility": umax / (0.3 * half),
        "coercive_mean": max(ec, 0.05 * umax),
        "coercive_log_std": 0.3,
        "interaction_std": 0.2 * max(ec, 0.05 * umax),
    }
    if rates == "thermal":
        guess.update(thermal_beta=0.01 * half, relaxation_time=1.0)
    return guess, off


def _fitted_model(res, dt: float) -> Ferroelectric180:
    """The fitted model as hemkit.calibrate evaluated it, with the fixed time step ``dt`` [s].

    The fit's model is the start preset's model (its grid nodes) with the fitted values set
    through ``replace`` (density changes reweight the same nodes): rebuilt here the same way,
    with ``dt`` so that ``step`` works.
    """
    pb = res.problem
    base = Ferroelectric180.from_preset(pb.preset, grid=pb.grid, rates=pb.rates, method=pb.method, dt=dt)
    changes = {}
    for section in ("material", "densities"):
        new, old = getattr(res.preset, section), getattr(base, section)
        changes.update(
            {
                f.name: getattr(new, f.name)
                for f in dataclasses.fields(new)
                if getattr(new, f.name) != getattr(old, f.name)
            }
        )
    return base.replace(**changes) if changes else base


def fit_hem(
    timepts,
    inputs,
    outputs,
    *,
    rates: str = "thermal",
    grid: GridParams | None = None,
    skip: int = 0,
    max_nfev: int = 200,
    dt: float | None = None,
) -> HemFit:
    """Least-squares fit of a 180-degree HEM to one record with :func:`hemkit.calibrate.fit`.

    The parameters ``_HEM_NAMES[rates]`` start from a data-driven guess (P_R from the loop
    height, E_c from the zero crossings, see ``_initial_guess``) within the default bounds of
    hemkit.calibrate (a factor 10 around the start); the output offset is the record's
    ``Nuisance(offset=True)`` term, solved exactly with the output amplitudes (P_R; 1/eta for
    athermal rates) in the separable linear step. The record starts from the depoled state and
    is fitted from its first sample (``skip`` only sets where the data-driven start looks:
    hemkit.calibrate fits whole records). ``rates='athermal'`` uses the rate-independent
    slow-input rule (eq. 2.18) on fixed grid nodes (``range_margin='auto'``), with 9 restarts
    over (coercive_log_std, interaction_std / coercive_mean) in {0.15, 0.3, 0.5} x
    {0.1, 0.2, 0.35} from the first fit; the best is kept.
    """
    from ..calibrate import Nuisance, fit
    from ..calibrate import Record as CalRecord

    grid = grid or GridParams(16, 16)
    names = _HEM_NAMES[rates]
    method = "slow_input" if rates == "athermal" else "implicit_euler"
    guess, _ = _initial_guess(inputs, outputs, skip, rates)
    t = np.asarray(timepts, float)
    dt = float(t[1] - t[0]) if dt is None else dt
    rec = CalRecord(
        inputs, outputs, timepts=t, name="train", initial_state="depoled", nuisance=Nuisance(offset=True)
    )
    preset = load_preset(
        "pzt_180deg_smith2005"
    )  # the fixed parts (input range); every fitted value starts from guess
    opts = {"grid": grid, "rates": rates, "method": method, "range_margin": "auto", "max_nfev": max_nfev}
    opts["diff_step"] = 1e-5 if rates == "athermal" else 1e-3

    def run(start):
        return fit(rec, preset, names, start=start, **opts)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        # the 95 % intervals of a poorly identified width overflow exp (unused here)
        warnings.filterwarnings("ignore", "overflow encountered in exp", RuntimeWarning)
        res = run(guess)
        nfev = res.nfev
        if rates == "athermal":
            # the slow-input output switches whole cells like relays: restart from a small grid of widths
            best = res
            for ls in (0.15, 0.3, 0.5):
                for ratio in (0.1, 0.2, 0.35):
                    start = {n: res.values[n] for n in names}
                    start.update(coercive_log_std=ls, interaction_std=ratio * start["coercive_mean"])
                    trial = run(start)
                    nfev += trial.nfev
                    if trial.cost < best.cost:
                        best = trial
            res = best
        model = _fitted_model(res, dt)
    vals = {n: float(res.values[n]) for n in names}
    offset = float(res.values["offset[train:polarization]"])
    return HemFit(model, offset, vals, int(nfev), bool(res.success))


# ------------------------------------------------------------------------------ fitted models
@dataclass
class Fitted:
    """One fitted model behind a common interface (offset included in every output)."""

    name: str
    model: object
    offset: float
    initial: str
    n_parameters: int

    def simulate(self, t, u):
        """Outputs [C/m^2] for inputs u [V/m] from the model's initial state."""
        return self.model.simulate(t, u, initial_state=self.initial).outputs[0] + self.offset

    def inverse_inputs(self, t, targets):
        """Inputs [V/m] that make the model follow ``targets`` (streaming inverse).

        The model is asked, never its class: a model with an exact inverse operator (PI with
        p0 > 0, ``has_exact_inverse``) uses it; every other model goes through the contract's
        inverse (:func:`hemkit.inverse.contract.invert_contract`), i.e. its own ``invert``
        where it has one (PI, GPI, Preisach) and otherwise hemkit's shared bisection through
        ``step_outputs`` over the same N_LEVELS inputs. The fitted HEMs take that second
        path: :func:`hemkit.invert` would search a table-driven model's quantized inputs, and
        these fits run the direct-rate kernel (a table-driven copy is another quadrature of
        the density, so its inverse would compensate another model than the one fitted;
        ``_hem_table_inverse_time`` uses one for the inverse timing only).
        """
        from ..inverse import InverseResponse
        from ..inverse.contract import invert_contract

        m = self.model
        if getattr(m, "has_exact_inverse", False):
            s0 = m.initial_state(self.initial)
            _, s0 = m.step(0.0, s0)
            return (
                m.inverse().simulate(t, targets - self.offset, initial_state=m.inverse_state(s0)).outputs[0]
            )
        return invert_contract(
            m,
            t,
            targets - self.offset,
            response_type=InverseResponse,
            initial_state=self.initial,
            n_levels=N_LEVELS,
            input_range=(-E_MAX, E_MAX),
        ).inputs


def _fit_all(rec: ComparisonRecord, fast: bool, dt: float) -> list[Fitted]:
    grid = GridParams(8, 8) if fast else GridParams(16, 16)
    nfev = 30 if fast else 150
    fits = []
    for rates, label in (("thermal", "HEM thermal"), ("athermal", "HEM athermal")):
        h = fit_hem(
            rec.timepts, rec.inputs, rec.outputs, rates=rates, grid=grid, skip=rec.skip, max_nfev=nfev, dt=dt
        )
        fits.append(Fitted(label, h.model, h.offset, "depoled", h.n_parameters))
    rng = (-E_MAX, E_MAX)
    p = fit_pi(rec.inputs, rec.outputs, skip=rec.skip, input_range=rng, dt=dt).model
    fits.append(Fitted("PI", p, 0.0, "virgin", p.n_parameters))
    g = fit_generalized_pi(
        rec.inputs, rec.outputs, skip=rec.skip, input_range=rng, dt=dt, max_nfev=20 if fast else 60
    ).model
    # fitted: play weights, p0, offset and the envelope's steepness a and centre c
    fits.append(Fitted("GPI", g, 0.0, "virgin", g.play_weights.size + 4))
    q = fit_preisach(
        rec.inputs, rec.outputs, skip=rec.skip, input_range=rng, smoothness=SMOOTHNESS, dt=dt
    ).model
    fits.append(Fitted("Preisach", q, 0.0, "demagnetized", q.n_parameters))
    return fits


def _rms_pct(a, b, skip, height):
    return 100.0 * float(np.sqrt(np.mean((a - b)[skip:] ** 2))) / height


def _time_per_step(f: Fitted, rec: ComparisonRecord) -> tuple[float, float]:
    """(µs per forward step, µs per inverse step) of the model's compiled paths."""
    t, u = rec.timepts, rec.inputs
    f.simulate(t[:3], u[:3])
    best = min(_timed(lambda: f.simulate(t, u)) for _ in range(3))
    fwd = best / t.size * 1e6
    m = f.model
    y = f.simulate(t, u)
    if m.table_layouts:  # a table-driven copy times hemkit's compiled table inverse
        inv = _hem_table_inverse_time(m, rec)
    else:
        inv = min(_timed(lambda: f.inverse_inputs(t, y)) for _ in range(2)) / t.size * 1e6
    return fwd, inv


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _hem_table_inverse_time(m: Ferroelectric180, rec: ComparisonRecord) -> float:
    """µs per step of hemkit's compiled table inverse (``hemkit.invert``) at the fitted grid size.

    The athermal slow-input rule has no table inverse: NaN.
    """
    if m.method == "slow_input":
        return float("nan")
    from ..inverse import invert
    from ..tables import QuantizedInputs, table_grid_params

    q = QuantizedInputs(-E_MAX, E_MAX, 257)
    gp = table_grid_params(GridParams(*m.grid.shape[::-1]), q)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        mt = Ferroelectric180(
            m.material, m.densities, gp, rates=m.rates, dt=m.dt, table="shifted", input_set=q
        )
        y = mt.simulate(rec.timepts, rec.inputs, initial_state="depoled").outputs[0]
        invert(mt, rec.timepts[:3], y[:3], initial_state="depoled")
        best = min(_timed(lambda: invert(mt, rec.timepts, y, initial_state="depoled")) for _ in range(2))
    return best / rec.timepts.size * 1e6
