"""HEM, PI, GPI, Preisach and Bouc-Wen fitted to the user's own measured records.

:func:`compare_records` fits every model to one training record and evaluates it there and
on held-out records of the same device, with one residual definition for all models:

    r = y - (model output + c),

with c one constant per record (a charge offset is not a material property): fitted with
the model on the training record, least squares on each held-out record. Every model starts
from a demagnetized/depoled state unless ``initial_state`` says otherwise (the HEM fits its
start state among its named states, as ``hemkit calibrate`` does). The score is the RMS of
r in % of the record's loop height (peak-to-peak of the data); the parameter counts include
the offset.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import ParameterError

__all__ = ["DataComparison", "compare_records"]

#: model names in report order
DATA_MODELS = ("HEM", "PI", "GPI", "Preisach", "Bouc-Wen")
HEM_NAMES = ("remanence_polarization", "inverse_susceptibility", "coercive_mean", "coercive_log_std",
             "interaction_std")  # fmt: skip


@dataclass
class DataComparison:
    """Scores of :func:`compare_records`.

    Attributes
    ----------
    records : list of str
        Record names; the first is the training record.
    rms_percent : dict
        ``{(model, record): RMS % of the loop height}``.
    n_parameters : dict
        ``{model: fitted numbers, offset included}``.
    seconds : dict
        ``{model: fit time [s]}``.
    models : dict
        ``{model: the fitted model (HEM: the FitResult)}``.
    """

    records: list
    rms_percent: dict = field(default_factory=dict)
    n_parameters: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)
    models: dict = field(default_factory=dict)

    def table(self) -> str:
        """Markdown table: model, parameters, fit time, RMS % per record."""
        head = "| model | parameters | fit [s] | " + " | ".join(
            f"{r} ({'train' if k == 0 else 'held out'}) [% RMS]" for k, r in enumerate(self.records)
        ) + " |"
        rows = [head, "|---|---|---|" + "---|" * len(self.records)]
        for m in DATA_MODELS:
            if m not in self.n_parameters:
                continue
            cells = " | ".join(f"{self.rms_percent[(m, r)]:.2f}" for r in self.records)
            rows.append(f"| {m} | {self.n_parameters[m]} | {self.seconds[m]:.1f} | {cells} |")
        return "\n".join(rows)


def _pct(y, pred, refit_offset):
    r = y - pred
    if refit_offset:
        r = r - r.mean()
    h = float(np.ptp(y))
    return 100.0 * float(np.sqrt(np.mean(r**2))) / h if h > 0 else np.inf


def compare_records(records, *, preset="pzt_180deg_smith2005", grid: int = 32, n_thresholds: int = 20,
                    n_cells: int = 16, smoothness: float = 1e-4, rates: str = "athermal",
                    method: str = "slow_input", progress=None) -> DataComparison:  # fmt: skip
    """Fit HEM, PI, GPI, Preisach and Bouc-Wen to ``records[0]``; score them on every record.

    Parameters
    ----------
    records : sequence of hemkit.calibrate.Record
        Polarization records (field input); the first trains, the others are held out.
    preset : str or Preset
        HEM start values (the HEM fits P_R, 1/eta, F_c, sigma_c, sigma_I and an offset).
    grid, rates, method
        HEM options (default a 32 x 32 athermal slow-input model).
    n_thresholds, n_cells, smoothness
        PI/GPI play count, Preisach cells and smoothness penalty.
    progress : callable, optional
        ``progress(i, n, label)`` before each model's fit.

    Raises
    ------
    ParameterError
        If ``records`` is empty, their names are not distinct, or a record is not a field ->
        polarization record.
    """
    from ..calibrate import Nuisance, Record, fit
    from .bouc_wen import fit_bouc_wen
    from .identify import fit_generalized_pi, fit_pi, fit_preisach

    recs = list(records)
    if not recs or not all(isinstance(r, Record) for r in recs):
        raise ParameterError("compare_records needs a non-empty sequence of hemkit.calibrate.Record")
    for r in recs:
        if r.inputs.shape[0] != 1 or r.output_names != ("polarization",):
            raise ParameterError(f"record {r.name!r}: compare takes field -> polarization records")
    names = [r.name for r in recs]
    if len(set(names)) != len(names):
        raise ParameterError(f"record names must be distinct, got {names}")
    train = recs[0]
    u, y = train.inputs[0], train.outputs[0]
    lo = min(float(r.inputs.min()) for r in recs)
    hi = max(float(r.inputs.max()) for r in recs)
    out = DataComparison(names)
    steps = list(DATA_MODELS)

    def tick(k):
        if progress is not None:
            progress(k, len(steps), steps[k])

    # HEM: the calibrate route, offset only (the residual definition shared by all models)
    tick(0)
    t0 = time.perf_counter()
    state = train.initial_state or "auto"
    hem = fit(train.replace(nuisance=Nuisance(offset=True), initial_state=state), preset, list(HEM_NAMES),
              grid=grid, rates=rates, method=method)  # fmt: skip
    out.seconds["HEM"] = time.perf_counter() - t0
    out.n_parameters["HEM"] = len(HEM_NAMES) + 1
    out.models["HEM"] = hem
    hem_state = hem.initial_states[train.name]
    for r in recs:
        if r is train:
            out.rms_percent[("HEM", r.name)] = hem.rmse_percent["polarization"]
            continue
        held = fit(r.replace(nuisance=Nuisance(offset=True), initial_state=hem_state), hem.preset, [],
                   grid=grid, rates=rates, method=method)  # fmt: skip  # offset only
        out.rms_percent[("HEM", r.name)] = held.rmse_percent["polarization"]
    classical = [
        ("PI", lambda: fit_pi(u, y, n_thresholds=n_thresholds, input_range=(lo, hi)), "virgin"),
        ("GPI", lambda: fit_generalized_pi(u, y, n_thresholds=n_thresholds, input_range=(lo, hi)), "virgin"),
        ("Preisach", lambda: fit_preisach(u, y, n_cells=n_cells, smoothness=smoothness, input_range=(lo, hi),
                                          initial_state="demagnetized"), "demagnetized"),  # fmt: skip
        ("Bouc-Wen", lambda: fit_bouc_wen(u, y, input_range=(lo, hi)), "demagnetized"),
    ]
    for k, (label, run, start) in enumerate(classical, start=1):
        tick(k)
        t0 = time.perf_counter()
        f = run()
        out.seconds[label] = time.perf_counter() - t0
        out.models[label] = f.model
        out.n_parameters[label] = int(f.model.n_parameters)  # offset included
        for r in recs:
            t = np.arange(r.n_times, dtype=float)
            pred = f.model.simulate(t, r.inputs[0], initial_state=start).outputs[0]
            out.rms_percent[(label, r.name)] = _pct(r.outputs[0], pred, r is not train)
    return out
