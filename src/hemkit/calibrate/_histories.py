"""Stored cell histories of a density-only calibration problem (no simulation per evaluation).

:class:`StoredHistories` is a mixin of :class:`~hemkit.calibrate.problem.FitProblem` (split out
of ``problem.py`` to keep modules short). The cells evolve independently of the density: with
fixed nodes and fixed material parameters the per-cell states X(t) are the same for every
density, and the integrals of a new density are X(t) w.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from ..grid import quadrature

#: largest stored cell history of a density-only fit [bytes]
STATE_BYTES = 64 * 2**20


class StoredHistories:
    """Density-only fits from stored per-cell histories (a FitProblem mixin)."""

    def _setup_states(self) -> None:
        """Decide whether the cell histories can be stored and reused (density-only fits).

        The cells evolve independently of the density: with fixed nodes and fixed material
        parameters the per-cell states X(t) are the same for every density, and the
        integrals of a new density are the matrix-vector products X(t) w (the contract's
        ``integrals(state, weights)``). Used when every simulated parameter is a density
        parameter and the histories fit in ``STATE_BYTES``.
        """
        g = self.grid
        density_names = {f.name for f in dataclasses.fields(self.preset.densities)}
        simulated = [s.name.split("[")[0] for s in self.nonlinear] + (
            [self.weight_field] if self.weight_field else []
        )
        cells = g.n_coercive * g.n_interaction * self.cls.n_components
        size = 8 * cells * sum(r.n_times for r in self.records)
        self._weights_only = bool(
            simulated
            and all(n in density_names for n in simulated)
            and g.coercive_range is not None
            and g.interaction_range is not None
            and size <= STATE_BYTES
        )
        self._states = None

    def _record_states(self, model) -> list[np.ndarray]:
        """Per record: cell states after each sample, shape (n_times, n_components, n_cells)."""
        out = []
        for r in self.records:
            t = r.time_base(self.nominal_rate)
            u = r.inputs[0] if r.inputs.shape[0] == 1 else r.inputs
            state = model.initial_state(r.initial_state)
            xs = np.empty((r.n_times, model.n_components, state.fractions.size // model.n_components))
            xs[0] = state.fractions.reshape(model.n_components, -1)
            for k in range(1, r.n_times):
                state = model.simulate(
                    t[k - 1 : k + 1], u[..., k - 1 : k + 1], initial_state=state
                ).final_state
                xs[k] = state.fractions.reshape(model.n_components, -1)
            out.append(_compress_history(xs))
        return out

    def _fast_densities(self, vals):
        """The start densities with the density values of ``vals`` set (no re-validation).

        The values come from the scaled box (bounds checked); the mixture objects built from
        the result validate what the pdfs need.
        """
        d = copy.copy(self.preset.densities)
        names = {f.name for f in dataclasses.fields(d)}
        for name, v in vals.items():
            base, _, idx = name.partition("[")
            if base not in names:
                continue
            if idx:
                cur = list(getattr(d, base))
                cur[int(idx[:-1])] = float(v)
                object.__setattr__(d, base, tuple(cur))
            else:
                object.__setattr__(d, base, float(v))
        return d

    def _fast_path(self) -> bool:
        """Density-only fit whose output coefficients do not depend on the weights (cached)."""
        fast = self.__dict__.get("_fast")
        if fast is None:
            fast = False
            if self._weights_only:
                base = self.build_model(self.preset)
                d = self.preset.densities
                other = base.replace(**{f.name: getattr(d, f.name) * 1.1 for f in dataclasses.fields(d)[:1]})
                probe = None if len(base.input_names) == 1 else np.ones(len(base.input_names)) * 1e8
                pairs = zip(base.output_coefficients(probe), other.output_coefficients(probe), strict=True)
                fast = all(np.array_equal(a, b) for a, b in pairs)
            self._fast = fast
        return fast and self._weights_only

    def _fast_outputs(self, d):
        """Outputs for densities ``d`` from the stored histories and the base coefficients."""
        base = self.build_model(self.preset)
        g = base.grid
        key = "_quadrature"
        if key not in self.__dict__:
            gp = self.grid
            cq = quadrature(gp.coercive_rule or gp.rule, gp.n_coercive, *gp.coercive_range)[1]
            iq = quadrature(gp.interaction_rule or gp.rule, gp.n_interaction, *gp.interaction_range)[1]
            self._quadrature = (cq, iq)
        cq, iq = self._quadrature
        cw = cq * d.coercive_density().pdf(g.coercive_nodes)
        iw = iq * d.interaction_density().pdf(g.interaction_nodes)
        if g.renormalized:  # as build_grid: presets renormalize the density mass by default
            cw, iw = cw / cw.sum(), iw / iw.sum()
        return self._from_states(base, np.outer(iw, cw).reshape(-1))

    def _from_states(self, model, weights=None):
        """Outputs and integrals from the stored histories (contract integrals and coefficients)."""
        if self._states is None:
            states = self._record_states(model)
            with self._lock:
                self._states = states
        w = np.asarray(model.weights).reshape(-1) if weights is None else weights
        shape = model.state_shape
        # integrals are linear in the component fractions: S = A C with C_c = int x_c nu
        ncomp = 1 if len(shape) == 2 else shape[0]
        amap = self.__dict__.get("_amap")
        for c in range(ncomp if amap is None else 0):
            if c == 0:
                amap = np.empty((len(model.integral_names), ncomp))
            f = np.zeros(shape)
            if ncomp == 1:
                f[:] = 1.0
            else:
                f[c] = 1.0
            amap[:, c] = model.integrals(model.initial_state(f), np.ones(shape[-2:])) / np.prod(shape[-2:])
        self._amap = amap
        out = []
        ci = model.input_names.index(model.control_input)
        for r, xs in zip(self.records, self._states, strict=True):
            u = r.inputs
            integrals = amap @ _history_integrals(xs, w)  # (n_integrals, n_times)
            s1 = np.vstack([np.ones(r.n_times), integrals])
            if u.shape[0] == 1:
                if weights is None:
                    k, m = model.output_coefficients()
                else:  # fast path: the base model's coefficients, fixed during the fit
                    if "_coef" not in self.__dict__:
                        self._coef = model.output_coefficients()
                    k, m = self._coef
                outputs = k @ s1 + u[ci] * (m @ s1)
            else:  # coefficients affine in the other input (the SMA stress, eq. 3.20)
                other = [j for j in range(u.shape[0]) if j != ci][0]
                # probe at 0 and at the largest |value| (a unit probe loses digits to cancellation)
                ref = float(np.abs(u[other]).max()) or 1.0
                probe = np.zeros(u.shape[0])
                probe[ci] = 1.0
                k0, m0 = model.output_coefficients(probe)
                probe[other] = ref
                k1, m1 = model.output_coefficients(probe)
                sig = u[other] / ref
                outputs = (k0 @ s1) + sig * ((k1 - k0) @ s1) + u[ci] * ((m0 @ s1) + sig * ((m1 - m0) @ s1))
            out.append((outputs, integrals, u[0]))
        return out


def _compress_history(xs: np.ndarray):
    """Store a cell history (n_times, n_components, n_cells) densely, or as sparse increments.

    Athermal and slow-input states switch few cells per step: the increments x(t_n) - x(t_{n-1})
    are then sparse and sum w x(t) = sum w x(t_0) + cumsum(dX w) costs O(nnz), not O(n N).
    """
    from scipy import sparse

    d = np.diff(xs, axis=0)
    nnz = np.count_nonzero(d)
    if nnz > 0.1 * d.size:
        return ("dense", xs)
    return ("sparse", xs[0].copy(), [sparse.csr_matrix(d[:, c, :]) for c in range(xs.shape[1])])


def _history_integrals(history, w) -> np.ndarray:
    """Per-component integrals sum_i w_i x_i(t), shape (n_components, n_times)."""
    if history[0] == "dense":
        return (history[1] @ w).T
    _, x0, incs = history
    start = x0 @ w
    return np.vstack([np.concatenate([[start[c]], start[c] + np.cumsum(m @ w)]) for c, m in enumerate(incs)])
