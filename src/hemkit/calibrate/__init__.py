"""Calibration to measured data: least-squares fits, DRAM sampling, posterior predictions.

- :mod:`~hemkit.calibrate.data`: measured :class:`Record` objects and :class:`Nuisance` terms;
- :mod:`~hemkit.calibrate.params`: fit-parameter specs (bounds, log/linear transforms);
- :mod:`~hemkit.calibrate.problem`: :class:`FitProblem` (residuals, separable linear part;
  its record checks, linear terms and stored histories in ``_checks``, ``_terms``,
  ``_histories``);
- :mod:`~hemkit.calibrate.lsq`: :func:`fit` (multi-start least squares, covariance), whose
  :class:`FitResult` is in :mod:`~hemkit.calibrate.result`;
- :mod:`~hemkit.calibrate.sampler`: :func:`dram`, a delayed-rejection adaptive Metropolis
  sampler of any target;
- :mod:`~hemkit.calibrate.dram`: :func:`sample_posterior` for a fit (DRAM or emcee);
- :mod:`~hemkit.calibrate.diagnostics`: acceptance, autocorrelation time, ESS, R-hat, summaries;
- :mod:`~hemkit.calibrate.predict`: prediction bands from posterior samples;
- :mod:`~hemkit.calibrate.thermal`: the SMA bender's heat balance (h, H, gamma) (not imported here).
"""

from .data import Nuisance, Record, detect_settling, read_record, record_from_charge
from .diagnostics import effective_sample_size, integrated_autocorr_time, rhat, summarize
from .dram import Chain, Posterior, dram, sample_posterior
from .lsq import FitResult, fit
from .params import FitParameter, model_parameter_names, preset_to_toml
from .predict import PredictionBands, predict, simulate_samples
from .problem import FitProblem

__all__ = [
    "Chain",
    "FitParameter",
    "FitProblem",
    "FitResult",
    "Nuisance",
    "Posterior",
    "PredictionBands",
    "Record",
    "detect_settling",
    "dram",
    "effective_sample_size",
    "fit",
    "integrated_autocorr_time",
    "model_parameter_names",
    "predict",
    "preset_to_toml",
    "read_record",
    "record_from_charge",
    "rhat",
    "sample_posterior",
    "simulate_samples",
    "summarize",
]
