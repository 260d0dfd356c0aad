"""The PZT rod as a longitudinal elastic continuum, driven by the HEM strain (seed Ch. 7 future work).

:class:`DistributedRod` discretises

    rho A u_tt = (E A (u_x - eps(t) chi_[0, L_p](x)) + c_KV A u_xt)_x,   0 < x < L,
    u(0, t) = 0,   M_L u_tt(L) = -N(L) - k_L u(L) - c_L u_t(L)

(N = E A (u_x - eps chi) + c_KV A u_xt the axial force) with linear finite elements and a
consistent mass matrix: M q'' + C q' + K q = B eps(t), q the nodal displacements at x_1..x_N.
The HEM's material strain eps = eps_mat[E] (eq. 2.27) is an eigenstrain of the piezoelectric
segment [0, L_p]; a passive segment (L_p < L) makes the tip output non-collocated. Derivation
(weak form, element matrices, statics, modal form): docs/distributed-plant.md.

The lumped rod (4.3) is this rod's massless limit with the load spring k_L = k and dashpot
c_L = c at the tip (rho -> 0, M_L = 0, c_KV = 0, L_p = L), so :meth:`DistributedRod.from_preset`
takes the same length, area, modulus, spring and damper as ``RodActuator.from_preset`` and the
static output per unit strain is the lumped -b/a exactly. The output y is a strain, so the two
are comparable: ``output='tip'`` y = u(L)/L (the rod's mean strain, the lumped y),
``'active'`` y = u(L_p)/L_p (the piezoelectric segment's mean strain, collocated).

:meth:`DistributedRod.state_space` (the full mesh) and :meth:`DistributedRod.reduce` (modal
truncation with a static correction) return :class:`~hemkit.plants.linear.LinearActuator`
objects, which the sampled-data loop (:func:`hemkit.loops.simulate_closed_loop`) runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validate import check_choice, check_finite, check_int, check_positive
from ..exceptions import ParameterError
from .linear import LinearActuator

__all__ = ["OUTPUTS", "DistributedRod"]

#: Outputs by name.
OUTPUTS = {
    "tip": "y = u(L)/L: the rod's mean strain (the lumped rod's y; non-collocated when L_p < L)",
    "active": "y = u(L_p)/L_p: the piezoelectric segment's mean strain (collocated)",
}
#: PZT mass density [kg/m^3] assumed when none is given (not in the seed; PZT-5A is ~7750)
DEFAULT_DENSITY = 7500.0
#: the largest mesh the dense eigen-solves are meant for
MAX_ELEMENTS = 4000


def _copy_of(index: int, doc: str) -> property:
    """A read-only property: a copy of ``self._matrices[index]`` (an ndarray), documented by ``doc``."""

    def get(self) -> np.ndarray:
        return self._matrices[index].copy()

    return property(get, doc=doc)


@dataclass(frozen=True)
class DistributedRod:
    """Fixed-free PZT rod with a tip mass, spring and dashpot; linear finite elements.

    Parameters
    ----------
    length : float
        L [m], > 0.
    area : float
        A [m^2], > 0.
    elastic_modulus : float
        E = 1/s_E [Pa], > 0.
    density : float, default 7500
        rho [kg/m^3], > 0 (an assumed PZT value; the seed's lumped rod is massless).
    active_length : float, optional
        L_p [m], 0 < L_p <= L: the segment [0, L_p] carrying the HEM eigenstrain. Default L.
    tip_mass : float, default 0
        M_L [kg], >= 0.
    tip_stiffness : float, default 0
        k_L [N/m], >= 0 (the lumped rod's k).
    tip_damping : float, default 0
        c_L [N s/m], >= 0 (the lumped rod's c).
    kelvin_voigt : float, default 0
        c_KV [Pa s], >= 0: internal damping; the damping matrix gets (c_KV/E) K_rod.
    n_elements : int, default 16
        Number of linear elements (>= 2 when L_p < L, so both segments get one).
    output : {'tip', 'active'}
        Which strain y is (see :data:`OUTPUTS`).

    Raises
    ------
    ParameterError
        For non-positive geometry or material values, L_p outside (0, L], negative tip or
        damping values, a mesh outside [1, 4000] elements, or an unknown output.

    Examples
    --------
    >>> rod = DistributedRod(length=1.0, area=1.0, elastic_modulus=1.0, density=1.0,
    ...                      tip_stiffness=1.0, n_elements=4)
    >>> round(rod.static_gain, 12)  # E A / (E A + k_L L)
    0.5
    """

    length: float
    area: float
    elastic_modulus: float
    density: float = DEFAULT_DENSITY
    active_length: float | None = None
    tip_mass: float = 0.0
    tip_stiffness: float = 0.0
    tip_damping: float = 0.0
    kelvin_voigt: float = 0.0
    n_elements: int = 16
    output: str = "tip"

    def __post_init__(self):
        for name in ("length", "area", "elastic_modulus", "density"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("tip_mass", "tip_stiffness", "tip_damping", "kelvin_voigt"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), allow_zero=True))
        lp = self.active_length
        lp = self.length if lp is None else check_positive("active_length", lp)
        if lp > self.length * (1 + 1e-12):
            raise ParameterError(f"active_length must be <= length = {self.length!r} m, got {lp!r}")
        object.__setattr__(self, "active_length", min(lp, self.length))
        n = check_int("n_elements", self.n_elements, maximum=MAX_ELEMENTS)
        if self.passive and n < 2:
            raise ParameterError(
                "n_elements must be >= 2 when active_length < length (one element per segment)"
            )
        object.__setattr__(self, "n_elements", n)
        check_choice("output", self.output, OUTPUTS)

    @classmethod
    def from_preset(cls, preset="pzt_90deg_smith2005", **options) -> DistributedRod:
        """The rod of a preset's ``[actuator]`` section: same L, A, E = 1/s_E, k_L = k, c_L = c.

        ``options`` override any field (``density``, ``tip_mass``, ``active_length``,
        ``n_elements``, ``output``, ...); unknown names raise ParameterError.
        """
        import dataclasses

        from ..params import Preset, load_preset

        p = preset if isinstance(preset, Preset) else load_preset(preset)
        if p.actuator is None:
            raise ParameterError(f"preset {p.name!r} has no [actuator] section")
        valid = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(options) - valid)
        if unknown:
            raise ParameterError(f"unknown DistributedRod option(s) {', '.join(unknown)}; valid: "
                                 f"{', '.join(sorted(valid))}")  # fmt: skip
        a = p.actuator
        kw = dict(length=a.length, area=a.area, elastic_modulus=1.0 / p.material.elastic_compliance,
                  tip_stiffness=a.stiffness, tip_damping=a.damping)  # fmt: skip
        kw.update(options)
        return cls(**kw)

    # ------------------------------------------------------------------ mesh and matrices
    @property
    def passive(self) -> bool:
        """True when a passive segment (L_p < L) separates the active segment from the tip."""
        return self.active_length < self.length * (1 - 1e-12)

    @cached_property
    def nodes(self) -> np.ndarray:
        """Node positions x_0 = 0 .. x_N = L [m], shape (N + 1,); x = L_p is a node."""
        n, lp, ln = self.n_elements, self.active_length, self.length
        if not self.passive:
            return np.linspace(0.0, ln, n + 1)
        na = min(max(int(round(n * lp / ln)), 1), n - 1)
        return np.concatenate([np.linspace(0.0, lp, na + 1), np.linspace(lp, ln, n - na + 1)[1:]])

    @cached_property
    def active_node(self) -> int:
        """Index (into :attr:`nodes`) of the node at x = L_p."""
        return int(np.argmin(np.abs(self.nodes - self.active_length)))

    @cached_property
    def _matrices(self):
        x = self.nodes
        he = np.diff(x)
        n = he.size
        ea, ra = self.elastic_modulus * self.area, self.density * self.area
        k = np.zeros((n + 1, n + 1))
        m = np.zeros((n + 1, n + 1))
        b = np.zeros(n + 1)
        ke = np.array([[1.0, -1.0], [-1.0, 1.0]])
        me = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
        active = x[1:] <= self.active_length * (1 + 1e-12)
        for e in range(n):  # assembly: element e joins nodes e, e + 1
            sl = slice(e, e + 2)
            k[sl, sl] += ea / he[e] * ke
            m[sl, sl] += ra * he[e] * me
            if active[e]:  # int_e E A eps N_i' dx = E A eps (-1, +1)
                b[sl] += ea * np.array([-1.0, 1.0])
        c = (self.kelvin_voigt / self.elastic_modulus) * k
        m[n, n] += self.tip_mass
        k[n, n] += self.tip_stiffness
        c[n, n] += self.tip_damping
        free = slice(1, n + 1)  # u(0) = 0: drop node 0
        out = np.zeros(n)
        if self.output == "tip":
            out[n - 1] = 1.0 / self.length
        else:
            out[self.active_node - 1] = 1.0 / self.active_length
        return m[free, free].copy(), c[free, free].copy(), k[free, free].copy(), b[free].copy(), out

    # the five arrays of _matrices, each as a property returning a copy (the rod stays frozen)
    mass_matrix = _copy_of(
        0, "M [kg], (N, N): consistent element masses rho A h/6 [[2, 1], [1, 2]] plus M_L at the tip."
    )
    damping_matrix = _copy_of(1, "C [N s/m], (N, N): (c_KV/E) times the rod's stiffness plus c_L at the tip.")
    stiffness_matrix = _copy_of(
        2, "K [N/m], (N, N): element stiffnesses E A/h [[1, -1], [-1, 1]] plus k_L at the tip."
    )
    load_vector = _copy_of(
        3, "B [N per unit strain], (N,): int_0^{L_p} E A N_i' dx (= E A at the node x = L_p)."
    )
    output_vector = _copy_of(4, "c, (N,): y = c . q (1/L at the tip node, or 1/L_p at the node x = L_p).")

    @cached_property
    def _modes(self):
        from scipy.linalg import eigh

        m, _, k, _, _ = self._matrices
        w2, phi = eigh(k, m)  # M-normalised: phi' M phi = I
        return np.sqrt(np.maximum(w2, 0.0)), phi

    def natural_frequencies(self, n_modes: int | None = None) -> np.ndarray:
        """Undamped natural angular frequencies omega_i [rad/s] of the mesh, ascending.

        Parameters
        ----------
        n_modes : int, optional
            How many (default all N).
        """
        w = self._modes[0]
        n = w.size if n_modes is None else check_int("n_modes", n_modes, maximum=w.size)
        return w[:n].copy()

    def static_displacement(self, strain: float = 1.0) -> np.ndarray:
        """Nodal displacements q [m] at x_1..x_N in equilibrium under a constant strain eps [-]."""
        eps = check_finite("strain", strain)
        _, _, k, b, _ = self._matrices
        return np.linalg.solve(k, b * eps)

    @property
    def static_gain(self) -> float:
        """dy/d eps in equilibrium [-]: c . K^{-1} B (equals the lumped -b/a for L_p = L)."""
        return float(self._matrices[4] @ self.static_displacement(1.0))

    def energy(self, displacements, velocities) -> np.ndarray:
        """Kinetic + strain (+ tip spring) energy [J] of nodal states, 1/2 (v'M v + q'K q).

        ``displacements``, ``velocities``: shape (N,) or (N, n_times); returns a scalar or (n_times,).
        """
        m, _, k, _, _ = self._matrices
        q, v = np.asarray(displacements, dtype=float), np.asarray(velocities, dtype=float)
        return 0.5 * (np.einsum("i...,ij,j...->...", v, m, v) + np.einsum("i...,ij,j...->...", q, k, q))

    # ------------------------------------------------------------------ first-order forms
    def state_space(self) -> LinearActuator:
        """The full mesh as dx/dt = F x + G eps, y = C x, x = [q, q'] (2N states)."""
        m, c, k, b, out = self._matrices
        n = b.size
        f = np.zeros((2 * n, 2 * n))
        f[:n, n:] = np.eye(n)
        f[n:, :n] = -np.linalg.solve(m, k)
        f[n:, n:] = -np.linalg.solve(m, c)
        g = np.concatenate([np.zeros(n), np.linalg.solve(m, b)])
        return LinearActuator(f, g, np.concatenate([out, np.zeros(n)]))

    def reduce(self, n_modes: int, *, static_correction: bool = True) -> LinearActuator:
        """Modal truncation to the first ``n_modes`` undamped modes (2 n_modes states).

        q ~ Phi_n eta with M-normalised modes: eta'' + Phi_n' C Phi_n eta' + Omega_n^2 eta =
        Phi_n' B eps (the damping is projected, not assumed modal), y = c . Phi_n eta + D eps.
        With ``static_correction`` the feedthrough D = c . K^{-1} B - c . Phi_n Omega_n^-2 Phi_n' B
        carries the truncated modes' static response, so the DC gain equals the mesh's exactly.

        Parameters
        ----------
        n_modes : int
            1 <= n_modes <= n_elements.
        static_correction : bool, default True

        Returns
        -------
        LinearActuator
            States x = [eta, eta'].

        Raises
        ------
        ParameterError
            If ``n_modes`` is not an integer in [1, n_elements].
        """
        w, phi = self._modes
        n = check_int("n_modes", n_modes, maximum=w.size)
        _, c, _, b, out = self._matrices
        ph = phi[:, :n]
        cn = ph.T @ c @ ph
        f = np.zeros((2 * n, 2 * n))
        f[:n, n:] = np.eye(n)
        f[n:, :n] = -np.diag(w[:n] ** 2)
        f[n:, n:] = -cn
        g = np.concatenate([np.zeros(n), ph.T @ b])
        co = np.concatenate([out @ ph, np.zeros(n)])
        d = 0.0
        if static_correction:
            d = self.static_gain - float((out @ ph) @ ((ph.T @ b) / w[:n] ** 2))
        return LinearActuator(f, g, co, d)

    def hankel_singular_values(self) -> np.ndarray:
        """Hankel singular values of the full mesh's eps -> y map, descending (2N values).

        They bound what any reduced model of order r can achieve: the H-inf error of a
        truncation is >= sigma_{r+1} and that of balanced truncation <= 2 sum_{i>r} sigma_i. Computed
        in modal coordinates scaled to z = [Omega eta, eta'] (F = [[0, Omega], [-Omega, -Phi'C Phi]]),
        where the two Gramians' Lyapunov equations are well conditioned.
        """
        import warnings

        from scipy.linalg import solve_continuous_lyapunov

        if not (self.tip_damping > 0 or self.kelvin_voigt > 0):
            raise ParameterError("the undamped rod has no Gramians: set tip_damping or kelvin_voigt > 0")
        w, phi = self._modes
        _, c, _, b, out = self._matrices
        n = w.size
        f = np.block([[np.zeros((n, n)), np.diag(w)], [-np.diag(w), -(phi.T @ c @ phi)]])
        g = np.concatenate([np.zeros(n), phi.T @ b])
        h = np.concatenate([(out @ phi) / w, np.zeros(n)])
        with warnings.catch_warnings():  # scipy's note on eigenvalue pairs of lightly damped modes;
            warnings.simplefilter("ignore", RuntimeWarning)  # the residual is checked below instead
            p = solve_continuous_lyapunov(f, -np.outer(g, g))
            q = solve_continuous_lyapunov(f.T, -np.outer(h, h))
        for x, rhs in ((p, np.outer(g, g)), (q.T, np.outer(h, h))):
            res = f @ x + x @ f.T + rhs if x is p else f.T @ q + q @ f + rhs
            if np.abs(res).max() > 1e-8 * np.abs(rhs).max():
                raise ParameterError("the Gramians are inaccurate (a nearly undamped mode?): add damping")
        ev = np.linalg.eigvals(0.5 * (p + p.T) @ (0.5 * (q + q.T)))
        return np.sort(np.sqrt(np.maximum(ev.real, 0.0)))[::-1]

    def frequency_response(self, omega) -> np.ndarray:
        """G(j omega) = c . (K - omega^2 M + j omega C)^{-1} B of the full mesh (omega [rad/s])."""
        from .._validate import as_finite_array

        w = as_finite_array("omega", omega, ndim=1)
        m, c, k, b, out = self._matrices
        return np.array([out @ np.linalg.solve(k - wi * wi * m + 1j * wi * c, b) for wi in w])
