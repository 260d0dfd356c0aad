"""The result of the sampled-data closed loop (:func:`hemkit.loops.sliding_mode.simulate_closed_loop`).

:class:`ClosedLoopResponse` holds the recorded signals per plant step and says when the
loop failed (saturated inverse, iterations at ``max_iter``; see docs/control.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._kernels import closedloop as _k
from .._validate import check_positive

__all__ = ["ClosedLoopResponse"]


@dataclass(frozen=True)
class ClosedLoopResponse:
    """Result of :func:`simulate_closed_loop` (signals of shape (n_times,)).

    Attributes
    ----------
    timepts : time [s]
    reference, reference_derivative : y_d [-] and dy_d/dt [1/s]
    outputs : actuator output strain y [-]
    material_strain : eps_mat [-] of the plant model
    field : applied field E [V/m] over the step ending at each time (``field[0]`` initial)
    control : held control u [-] (desired material strain; NaN before the first update)
    surface : sliding surface s [-] at the last update (NaN before; NaN for non-SMC laws)
    iterations : coupling evaluations at update steps (0 elsewhere)
    evaluations : read-only forward-model table evaluations at update steps (the inverse's, plus
        the plant's trial levels where the implicit coupling iterates; the compiled loop counts
        grid passes: a level memoised within the update is not one)
    flags : uint8 bits (see ``_kernels.closedloop``: update, not converged, infeasible,
        non-monotone, clamped)
    actuator_gain : b [1/s]
    """

    timepts: np.ndarray
    reference: np.ndarray
    reference_derivative: np.ndarray
    outputs: np.ndarray
    material_strain: np.ndarray
    field: np.ndarray
    control: np.ndarray
    surface: np.ndarray
    iterations: np.ndarray
    evaluations: np.ndarray
    flags: np.ndarray
    actuator_gain: float
    control_every: int
    coupling: str
    method: str
    engine: str
    controller: str = ""
    final_states: dict = field(default_factory=dict, repr=False)

    # ----------------------------------------------------------------- derived signals
    @property
    def inversion_error(self) -> np.ndarray:
        """E = eps_mat - u [-] (NaN before the first update)."""
        return self.material_strain - self.control

    @property
    def tracking_error(self) -> np.ndarray:
        """Y - y_d [-]."""
        return self.outputs - self.reference

    @property
    def relative_error(self) -> np.ndarray:
        """(y - y_d)/y_d (NaN where y_d = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.reference != 0, self.tracking_error / self.reference, np.nan)

    @property
    def update(self) -> np.ndarray:
        """Bool mask of the steps that ended a control update."""
        return (self.flags & _k.F_UPDATE) > 0

    @property
    def converged(self) -> np.ndarray:
        """Bool per update step: the coupling iteration met its tolerance."""
        return (self.flags[self.update] & _k.F_NOT_CONVERGED) == 0

    @property
    def n_not_converged(self) -> int:
        """Update steps whose iteration did not meet its tolerance (cycled or hit ``max_iter``)."""
        return int((~self.converged).sum())

    @property
    def n_cycled(self) -> int:
        """Update steps whose fixed-point iteration revisited an iterate (no fixed point exists).

        Expected for the sign law with a quantized field while sliding: g is piecewise constant
        and the implicit step has no solution (it would need the set-valued sign); the last
        iterate is kept. Counted, not warned about.
        """
        return int(((self.flags & _k.F_CYCLE) > 0).sum())

    @property
    def n_max_iter(self) -> int:
        """Update steps whose iteration hit ``max_iter`` without converging or cycling (a real failure)."""
        return self.n_not_converged - self.n_cycled

    @property
    def n_infeasible(self) -> int:
        """Update steps where the inverse saturated (target out of reach)."""
        return int(((self.flags & _k.F_INFEASIBLE) > 0).sum())

    def saturation_windows(self) -> list[tuple[float, float]]:
        """[(t_start, t_end)] [s] of the runs of consecutive plant steps held at a saturated field."""
        sat = self.saturated
        if not sat.any():
            return []
        d = np.diff(np.concatenate([[0], sat.astype(np.int8), [0]]))
        starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0] - 1
        return [(float(self.timepts[a]), float(self.timepts[b])) for a, b in zip(starts, ends, strict=True)]

    def saturation_summary(self) -> str:
        """One plain sentence on the saturated updates ('' if none): count, windows, the bound hit."""
        n = self.n_infeasible
        if n == 0:
            return ""
        upd = self.update
        bad = upd & ((self.flags & _k.F_INFEASIBLE) > 0)
        idx = np.nonzero(bad)[0]
        # the held field and strain after each saturated update (the reachable bound that was hit)
        fields = self.field[idx]
        u = self.control[idx]
        eps = self.material_strain[idx]
        parts = []
        for lo_side in (True, False):
            sel = (u < eps) if lo_side else (u >= eps)
            if not sel.any():
                continue
            e_vals = np.unique(fields[sel])
            e_txt = ", ".join(f"{v:.4g}" for v in e_vals[:3]) + (" ..." if e_vals.size > 3 else "")
            if lo_side:
                parts.append(f"{int(sel.sum())} below the reachable minimum (held at E = {e_txt} V/m, strain "
                             f"there >= {eps[sel].min():.4g}; target down to {u[sel].min():.4g})")
            else:
                parts.append(f"{int(sel.sum())} above the reachable maximum (held at E = {e_txt} V/m, strain "
                             f"there <= {eps[sel].max():.4g}; target up to {u[sel].max():.4g})")
        win = self.saturation_windows()
        w_txt = ", ".join(f"{a:.4g}-{b:.4g} s" for a, b in win[:5]) + (" ..." if len(win) > 5 else "")
        return (f"the inverse saturated on {n} of {int(upd.sum())} updates in {len(win)} window"
                f"{'s' if len(win) != 1 else ''} ({w_txt}): the target strain was out of reach, "
                + "; ".join(parts) + f"; max |e| {self.max_abs_inversion_error:.3g} overall, " + (
                    f"{self.max_abs_inversion_error_feasible:.3g} on the unsaturated steps"
                    if n < int(upd.sum()) else "no unsaturated step"))  # fmt: skip

    @property
    def success(self) -> bool:
        """The loop did what it was asked: no saturated inverse and no iteration that hit ``max_iter``.

        Cycling fixed-point iterations (no fixed point, :attr:`n_cycled`) do not count against it.
        """
        return self.n_max_iter == 0 and self.n_infeasible == 0

    @property
    def message(self) -> str:
        """Why ``success`` is False, or 'ok'; the cycle count is appended when there are cycles."""
        parts = []
        if self.n_infeasible:
            parts.append(self.saturation_summary())
        if self.n_max_iter:
            parts.append(f"{self.n_max_iter} of {int(self.update.sum())} updates hit max_iter without "
                         "converging")  # fmt: skip
        text = "; ".join(parts) if parts else "ok"
        if self.n_cycled:
            text += (f" ({self.n_cycled} of {int(self.update.sum())} updates had no fixed point: the "
                     "iteration cycled, expected with a quantized field and the sign law)")  # fmt: skip
        return text

    @property
    def saturated(self) -> np.ndarray:
        """Bool per step: the field held over this step came from a saturated (infeasible) inverse."""
        upd = np.nonzero(self.update)[0]
        mask = np.zeros(self.timepts.size, dtype=bool)
        bad = (self.flags[upd] & _k.F_INFEASIBLE) > 0
        ends = np.append(upd[1:], self.timepts.size)
        for i0, i1, b in zip(upd, ends, bad, strict=True):
            if b:
                mask[i0:i1] = True
        return mask

    @property
    def max_abs_inversion_error_feasible(self) -> float:
        """Max |e| [-] over the steps whose field was not saturated."""
        e = np.abs(self.inversion_error)[~self.saturated]
        e = e[np.isfinite(e)]
        return float(e.max()) if e.size else float("nan")

    @property
    def max_abs_inversion_error(self) -> float:
        """Max |e| [-] over the run."""
        e = self.inversion_error
        return float(np.nanmax(np.abs(e))) if np.isfinite(e).any() else float("nan")

    @property
    def max_abs_be(self) -> float:
        """Max |b e| [1/s]: what e_max of (4.13) must bound."""
        return self.actuator_gain * self.max_abs_inversion_error

    def trajectory_surface(self, lam: float) -> np.ndarray:
        """Surface s = lam y1 + y2 along the output trajectory (y1: backward rectangle of (4.7)).

        The seed's Fig. 4.5 ("the sliding surface evaluated with the state trajectory"); ``lam``
        [1/s] as the controller's.
        """
        lam = check_positive("lam", lam)
        y2 = self.tracking_error
        y1 = np.concatenate([[0.0], np.cumsum(np.diff(self.timepts) * y2[1:])])
        return lam * y1 + y2

    def iteration_stats(self) -> dict:
        """Mean and max coupling iterations per update; not converged = cycled + hit max_iter."""
        it = self.iterations[self.update]
        return {"mean": float(it.mean()) if it.size else 0.0, "max": int(it.max()) if it.size else 0,
                "not_converged": self.n_not_converged, "cycled": self.n_cycled,
                "max_iter": self.n_max_iter}  # fmt: skip

    def chatter(self) -> dict:
        """Chatter and tracking measures.

        Returns
        -------
        dict
            ``field_total_variation`` sum |E_{k+1} - E_k| [V/m]; ``field_reversals_per_s``
            sign changes of the nonzero field increments per second; ``surface_sign_changes_per_s``
            sign changes of s between updates per second; ``rms_tracking_error`` and
            ``max_tracking_error`` [-]; ``rms_relative_error`` [-].
        """
        dur = float(self.timepts[-1] - self.timepts[0])
        de = np.diff(self.field[1:])
        de = de[de != 0]
        rev = int(np.count_nonzero(np.diff(np.sign(de)) != 0)) if de.size > 1 else 0
        s = self.surface[self.update]
        s = np.sign(s[np.isfinite(s)])
        s = s[s != 0]
        sc = int(np.count_nonzero(np.diff(s) != 0)) if s.size > 1 else 0
        err = self.tracking_error
        rel = self.relative_error
        return {
            "field_total_variation": float(np.abs(np.diff(self.field[1:])).sum()),
            "field_reversals_per_s": rev / dur,
            "surface_sign_changes_per_s": sc / dur,
            "rms_tracking_error": float(np.sqrt(np.mean(err**2))),
            "max_tracking_error": float(np.abs(err).max()),
            "rms_relative_error": float(np.sqrt(np.nanmean(rel**2))),
        }

    # ----------------------------------------------------------------- export
    def _columns(self):
        names = ["time_s", "reference", "reference_derivative_per_s", "output", "material_strain",
                 "field_V_per_m", "control", "inversion_error", "surface", "iterations", "evaluations",
                 "flags"]  # fmt: skip
        data = [self.timepts, self.reference, self.reference_derivative, self.outputs, self.material_strain,
                self.field, self.control, self.inversion_error, self.surface, self.iterations,
                self.evaluations, self.flags]  # fmt: skip
        return names, data

    def to_csv(self, path) -> Path:
        """Write every signal as CSV (header with units); return the path."""
        from ..io import write_csv  # unique temporary file + atomic rename, compiled formatting

        names, data = self._columns()
        n = len(names)
        return write_csv(Path(path), names, data, int_columns=(n - 3, n - 2, n - 1))

    def to_mat(self, path) -> Path:
        """Write every signal as MATLAB variables (names as the CSV columns); return the path."""
        from scipy.io import savemat

        path = Path(path)
        names, data = self._columns()
        savemat(path, {n: np.asarray(d, dtype=float) for n, d in zip(names, data, strict=True)})
        return path

    def to_pandas(self):
        """A pandas DataFrame with one column per signal (requires pandas)."""
        import pandas as pd

        names, data = self._columns()
        return pd.DataFrame(dict(zip(names, data, strict=True)))
