"""The model contract every model keeps, and the types it speaks in.

The model contract
------------------
Code outside ``hemkit.models`` (tables, inverse, real-time stepper, controllers,
calibration) asks a model through these hooks and never looks at its class or private
attributes. :class:`ModelContract` defines them; every model (:class:`Ferroelectric180`,
:class:`Ferroelectric90`, :class:`ShapeMemoryAlloy`, :class:`SlowInputFerroelectric180`)
implements them.

Description
    ``input_names``, ``input_units``, ``output_names``, ``output_units``,
    ``integral_names`` (tuples of str); ``control_input``, the name of the input a
    controller or the inverse drives ('field'; 'temperature' for the SMA); ``dt`` [s] (fixed
    step of :meth:`step`, or None); ``state_shape``.
State and time stepping
    ``initial_state(kind)``; ``y, state = step(u, state)``;
    ``simulate(timepts, inputs, initial_state=...) -> HysteresisResponse``.
Outputs as functions of integrals
    Every output is affine in the integrals S = (S_1, ..., S_n) (``integral_names``) and
    in the controlled input u: ``y = K [1, S] + u M [1, S]``. ``output_coefficients(inputs)``
    returns (K, M), each of shape (n_outputs, 1 + n_integrals); the other inputs (the SMA's
    stress) are taken from ``inputs``. ``affine_output(state, inputs=None) -> (A, B)`` gives
    ``y = A + B u`` at an (already updated) state, A and B of shape (n_outputs,). The
    inverse's exact correction solves this for u (Algorithm 1, line 15).
Read-only look-ahead
    ``step_outputs(candidates, state, dt=None) -> (n_outputs, n)``: the outputs one step
    ahead of ``state`` for each candidate input, evaluated by one compiled kernel call that
    stores nothing (the state is not modified).
Weights and integrals
    ``weights``: the combined quadrature x density weights U of eq. (2.41), shape
    (n_interaction, n_coercive) (``(1, n_coercive)`` for the threshold model, whose E_I
    integral is exact). ``integrals(state, weights=None)``: the integrals S of a state, shape
    (n_integrals,); with ``weights`` of shape (n_basis, n_interaction, n_coercive) the
    per-basis integrals int Phi_b X, shape (n_integrals, n_basis) (the adaptive
    controller's W_k = int Phi_k x+ of eqs. (5.17)-(5.18)).
Kind, preset sections and structure (class attributes, readable without an instance)
    ``kind``, the registry key of :mod:`hemkit.models.registry` (a preset's ``[model] kind``;
    '' for an unregistered model); ``material_type``, ``densities_type``, ``input_type``, the
    dataclasses of the preset's ``[material]``, ``[densities]`` and ``[input]`` sections;
    ``n_components``, the phase-fraction arrays stored per grid cell (1 for 180-degree, 2 for
    90-degree and SMA); ``default_rates``; ``table_layouts``, the look-up tables ``table=``
    accepts (() for none); ``control_range(input_params)``, the preset's range of the
    controlled input; ``linear_parameters(rates)``, the material parameters the outputs
    depend on linearly at a fixed cell history (:class:`LinearParameter`, for calibration's
    separable least squares). By convention the last output is the one the inverse tracks by
    default (``output_names[-1]``).
Changing parameters
    ``replace(**params)``: a new model with changed material or density parameters (the
    field names of the preset dataclasses, e.g. ``remanence_polarization``,
    ``coercive_log_std``). When only density parameters change, the grid nodes, the rate law
    and any look-up table are reused and only the weights are recomputed on the same nodes
    (a calibration step then costs no table build); otherwise the model is rebuilt with the
    same options on the same nodes. Unknown names raise :class:`ParameterError` listing the
    valid ones.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._memory import aligned_copy
from .._validate import as_finite_array, check_choice
from ..exceptions import ParameterError

__all__ = ["HemState", "HysteresisResponse", "InverseBinding", "LinearParameter", "ModelContract",
           "pad_coefficients"]  # fmt: skip


@dataclass(frozen=True)
class InverseBinding:
    """What the compiled inverse loop needs from a model (:meth:`HysteresisModel.inverse_binding`).

    Attributes
    ----------
    loop : compiled function
        The inverse loop for this model (``hemkit._kernels.inverse.make_inverse_loop``),
        called as ``loop(data, targets, ...)``.
    data : tuple
        The model's arrays (tables, state views, weights), passed to both.
    kc, mc : ndarray, shape (1 or n_steps, 4)
        Output rows of :meth:`ModelContract.output_coefficients`, padded to 3 integrals.
    quantized : bool
        The output depends on the quantized level only (no exact correction in a cell).
    """

    loop: object
    data: tuple

    @property
    def slots(self) -> tuple:
        """``data`` padded with empty arrays to the loop's fixed number of array arguments."""
        from .._kernels.inverse import N_SLOTS

        return self.data + (_EMPTY,) * (N_SLOTS - len(self.data))

    kc: np.ndarray
    mc: np.ndarray
    quantized: bool = False


_EMPTY = np.zeros(0)


def pad_coefficients(k: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pad (n, 1 + n_integrals) coefficient rows with zeros to (n, 4) for the inverse kernel."""
    out = np.zeros((2, k.shape[0], 4))
    out[0, :, : k.shape[1]] = k
    out[1, :, : m.shape[1]] = m
    return np.ascontiguousarray(out[0]), np.ascontiguousarray(out[1])


@dataclass
class HemState:
    """The model's internal state at one time.

    Attributes
    ----------
    fractions : ndarray
        Phase fractions on the grid: ``(n_interaction, n_coercive)`` holding x+ for the
        180-degree model, ``(2, n_interaction, n_coercive)`` holding (x+, x-) for 90-degree.
    previous : ndarray or None
        Fractions one step earlier (used by BDF2), same shape.
    previous_step : float
        The step [s] from ``previous`` to ``fractions`` (0 if there is none).
    """

    fractions: np.ndarray
    previous: np.ndarray | None = None
    previous_step: float = 0.0

    def copy(self) -> HemState:
        """An independent copy."""
        prev = None if self.previous is None else aligned_copy(self.previous)
        return HemState(aligned_copy(self.fractions), prev, self.previous_step)


@dataclass(frozen=True)
class HysteresisResponse:
    """Result of :meth:`HysteresisModel.simulate`.

    Attributes
    ----------
    timepts : ndarray, shape (n_times,)
        Times [s].
    inputs : ndarray, shape (n_inputs, n_times)
        Inputs named by ``input_names`` (the field E [V/m] for ferroelectric models; stress
        [Pa] and temperature [K] for the SMA model).
    outputs : ndarray, shape (n_outputs, n_times)
        Outputs named by ``output_names`` with ``output_units``.
    integrals : ndarray, shape (n_integrals, n_times)
        The quadrature sums behind the outputs (180: int x+ nu; 90: int (x+ - x-) nu and
        int (x+ + x-) nu), before the affine output equations.
    final_state : HemState
        State at ``timepts[-1]``, usable as ``initial_state`` to continue.
    """

    timepts: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    output_names: tuple[str, ...]
    output_units: tuple[str, ...]
    integrals: np.ndarray
    integral_names: tuple[str, ...]
    final_state: HemState = field(repr=False)
    method: str = ""
    rates: str = ""
    quantized_inputs: np.ndarray | None = None
    n_clamped: int = 0
    input_names: tuple[str, ...] = ("field",)
    input_units: tuple[str, ...] = ("V/m",)

    def output(self, name: str) -> np.ndarray:
        """The output row called ``name``."""
        check_choice("output", name, self.output_names)
        return self.outputs[self.output_names.index(name)]

    @property
    def polarization(self) -> np.ndarray:
        """P [C/m^2], shape (n_times,)."""
        return self.output("polarization")

    @property
    def strain(self) -> np.ndarray:
        """Strain [-], shape (n_times,) (90-degree model only)."""
        return self.output("strain")

    def _columns(self):
        def col(n, u):
            return f"{n}_{u.replace('/', '_per_').replace('^', '')}" if u != "-" else n

        names = ["time_s"] + [
            col(n, u)
            for n, u in zip(
                self.input_names + self.output_names, self.input_units + self.output_units, strict=True
            )  # fmt: skip
        ]
        data = np.vstack([self.timepts, self.inputs, self.outputs])
        return names, data

    def to_csv(self, path) -> Path:
        """Write time, input and outputs as CSV (header line with units); return the path."""
        from ..io import write_csv  # unique temporary file + atomic rename, compiled formatting

        names, data = self._columns()
        return write_csv(Path(path), names, data)

    def to_pandas(self):
        """A pandas DataFrame with one column per signal (requires pandas)."""
        import pandas as pd

        names, data = self._columns()
        return pd.DataFrame(dict(zip(names, data, strict=True)))


@dataclass(frozen=True)
class LinearParameter:
    """A material parameter an output depends on linearly at a fixed cell history.

    The output row ``output`` contains the term c (K_c [1, S] + u M_c [1, S]), with the
    coefficient c = value (or 1/value if ``reciprocal``), the integrals S of the history and the
    controlled input u; the rest of the output does not depend on the parameter, and neither
    do the rates (so a simulation at any value gives the same S). Calibration's separable
    solve fits c by linear least squares on :meth:`column`.

    Attributes
    ----------
    name : str
        Field of the model's material dataclass (e.g. ``remanence_polarization``).
    output : str
        The output row it enters.
    constant, slope : tuple of float
        K_c and M_c, coefficients of [1, S_1, S_2, ...] (missing trailing entries are 0).
    reciprocal : bool
        The output is linear in 1/value (``inverse_susceptibility``: P contains E/eta).

    Examples
    --------
    >>> lp = LinearParameter("remanence_polarization", "polarization", constant=(-1.0, 2.0))
    >>> lp.column(np.array([1e6]), np.array([[0.75]]))  # dP/dP_R = 2 S - 1 (eq. 2.7)
    array([0.5])
    """

    name: str
    output: str
    constant: tuple[float, ...] = ()
    slope: tuple[float, ...] = ()
    reciprocal: bool = False

    def coefficient(self, value: float) -> float:
        """The linear coefficient c of a physical value."""
        return 1.0 / value if self.reciprocal else value

    def value(self, coefficient: float) -> float:
        """The physical value of a linear coefficient c."""
        return 1.0 / coefficient if self.reciprocal else coefficient

    def column(self, control, integrals) -> np.ndarray:
        """The output's derivative in c along a history: K_c [1, S] + u M_c [1, S].

        Parameters
        ----------
        control : ndarray, shape (n_times,)
            The controlled input u.
        integrals : ndarray, shape (n_integrals, n_times)
            The integrals S (``HysteresisResponse.integrals``).

        Returns
        -------
        ndarray, shape (n_times,)
        """
        u = np.asarray(control, dtype=float)
        s = np.asarray(integrals, dtype=float)
        ones = np.ones_like(u)
        basis = [ones] + [s[i] for i in range(s.shape[0])]

        def combine(coef):
            if len(coef) > len(basis):
                raise ParameterError(f"{self.name}: {len(coef)} coefficients for {len(basis)} basis rows")
            out = np.zeros_like(u)
            for c, row in zip(coef, basis, strict=False):
                if c:
                    out = out + c * row
            return out

        return combine(self.constant) + u * combine(self.slope)


class ModelContract(ABC):
    """The hooks every hemkit model offers (see the module docstring).

    Examples
    --------
    >>> import hemkit as hk
    >>> m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3)
    >>> s = m.initial_state("depoled")
    >>> y = m.step_outputs([0.0, 1e6], s)  # read-only look-ahead, shape (n_outputs, 2)
    >>> p, s1 = m.step(1e6, s)
    >>> a, b = m.affine_output(s1)  # P = a + b E at the new state
    >>> bool(abs(a[0] + b[0] * 1e6 - p) < 1e-15), bool(abs(y[0, 1] - p) < 1e-14)
    (True, True)
    >>> m.integrals(s1, weights=np.stack([m.weights, 2 * m.weights])).shape  # per basis
    (1, 2)
    >>> m2 = m.replace(coercive_log_std=0.3)  # same nodes, new density weights
    >>> bool((m2.grid.coercive_nodes == m.grid.coercive_nodes).all()), m2.densities.coercive_log_std
    (True, 0.3)
    """

    output_names: tuple[str, ...] = ()
    output_units: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ("field",)
    input_units: tuple[str, ...] = ("V/m",)
    integral_names: tuple[str, ...] = ()
    #: the input the inverse and controllers drive (its affine coefficient is ``B``)
    control_input: str = "field"
    dt: float | None = None
    #: registry key (:mod:`hemkit.models.registry`): a preset's ``[model] kind``
    kind: str = ""
    #: dataclasses of the preset's [material], [densities] and [input] sections
    material_type: type | None = None
    densities_type: type | None = None
    input_type: type | None = None
    #: phase-fraction arrays stored per grid cell (the state's leading axis when > 1)
    n_components: int = 1
    #: the rate law used when neither the caller nor the preset names one
    default_rates: str = ""
    #: look-up-table layouts the ``table=`` option accepts (() for none)
    table_layouts: tuple[str, ...] = ()

    @classmethod
    def linear_parameters(cls, rates: str | None = None) -> tuple[LinearParameter, ...]:
        """Material parameters the outputs depend on linearly with rate law ``rates``.

        A parameter qualifies only if the rates do not depend on it (a parameter inside the
        rates changes the cell history). Default: none.
        """
        return ()

    @classmethod
    def initial_state_names(cls) -> tuple[str, ...]:
        """The named states :meth:`initial_state` accepts (the first is the default)."""
        return tuple(getattr(cls, "_initial_states", ()))

    @classmethod
    def control_range(cls, input_params) -> tuple[float, float] | None:
        """(lo, hi) of :attr:`control_input` in a preset's ``[input]`` section, or None.

        Default: the section's ``<control_input>_min`` and ``<control_input>_max`` fields
        (``field_min``/``field_max``; ``temperature_min``/``temperature_max`` for the SMA).
        """
        if input_params is None:
            return None
        lo = getattr(input_params, f"{cls.control_input}_min", None)
        hi = getattr(input_params, f"{cls.control_input}_max", None)
        return None if lo is None or hi is None else (float(lo), float(hi))

    @property
    @abstractmethod
    def weights(self) -> np.ndarray:
        """Combined quadrature x density weights U (eq. 2.41), read-only."""

    @abstractmethod
    def _integrands(self, state) -> np.ndarray:
        """The functions integrated against ``weights``: shape (n_integrals, *weights.shape)."""

    @abstractmethod
    def _check_state(self, state): ...

    @abstractmethod
    def output_coefficients(self, inputs=None) -> tuple[np.ndarray, np.ndarray]:
        """(K, M), each (n_outputs, 1 + n_integrals): ``y = K [1, S] + u M [1, S]``.

        ``u`` is the controlled input (:attr:`control_input`); the other inputs, if any, are
        read from ``inputs`` (a sequence of one value per ``input_names`` entry).
        """

    def integrals(self, state, weights=None) -> np.ndarray:
        """The integrals S of a state (``integral_names``), or per-basis integrals.

        Parameters
        ----------
        state : HemState (ThresholdState for the threshold model)
        weights : array_like, optional
            Shape ``weights.shape`` (one weight function) or (n_basis, *weights.shape): the
            weights Phi_b to integrate with instead of the model's own ``weights``.

        Returns
        -------
        ndarray
            Shape (n_integrals,) without ``weights`` or with one weight function;
            (n_integrals, n_basis) with a stack of weight functions.
        """
        f = self._integrands(self._check_state(state))
        shape = self.weights.shape
        if weights is None:
            return np.einsum("kij,bij->kb", f, self.weights[None])[:, 0]
        w = as_finite_array("weights", weights)
        if w.shape == shape:
            return np.einsum("kij,bij->kb", f, w[None])[:, 0]
        if w.ndim != 3 or w.shape[1:] != shape:
            raise ParameterError(
                f"weights must have shape {shape} or (n_basis, {shape[0]}, {shape[1]}), got {w.shape}"
            )
        return np.einsum("kij,bij->kb", f, w)

    def _control_index(self) -> int:
        return self.input_names.index(self.control_input)

    def affine_output(self, state, inputs=None) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) with outputs = A + B u in the unquantized controlled input u at ``state``.

        ``state`` is the already updated state (e.g. returned by :meth:`step`); for a
        table-driven model A and B hold for every u that quantizes to the level that
        produced it. ``inputs`` supplies the other inputs (SMA: the stress [Pa]).

        Returns
        -------
        A, B : ndarray, shape (n_outputs,)
            In output units, and output units per input unit.
        """
        k, m = self.output_coefficients(inputs)
        s = np.concatenate([[1.0], self.integrals(state)])
        return k @ s, m @ s

    def replace(self, **params) -> ModelContract:
        """A new model with some material or density parameters changed.

        Parameters
        ----------
        **params
            Field names of the material and density dataclasses (e.g.
            ``remanence_polarization=0.3``, ``coercive_log_std=0.3``).

        Notes
        -----
        Only density parameters: the grid nodes, rate law and tables are shared with this
        model and only the weights are recomputed on the same nodes. Material parameters: a
        rebuilt model on the same nodes with the same options.
        """
        mat_names = [f.name for f in dataclasses.fields(self.material)]
        dens = getattr(self, "densities", None)
        den_names = [] if dens is None else [f.name for f in dataclasses.fields(dens)]
        unknown = sorted(set(params) - set(mat_names) - set(den_names))
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(map(repr, unknown))} for {type(self).__name__}; "
                f"valid: {', '.join(mat_names + den_names)}"
                + ("" if dens is not None else " (this model was built without density parameters)")
            )
        mat = {k: v for k, v in params.items() if k in mat_names}
        den = {k: v for k, v in params.items() if k in den_names}
        try:
            material = dataclasses.replace(self.material, **mat) if mat else self.material
            densities = dataclasses.replace(dens, **den) if den else dens
        except TypeError as exc:
            raise ParameterError(f"replace(): {exc}") from None
        return self._replaced(material, densities, bool(mat))

    @abstractmethod
    def _replaced(self, material, densities, material_changed: bool) -> ModelContract: ...

    def describe(self) -> str:
        """One-line description: the class, its inputs and outputs with units."""

        def sig(names, units):
            return ", ".join(f"{n} [{u}]" for n, u in zip(names, units, strict=True))

        kind = f"kind={self.kind!r}, " if self.kind else ""
        return (f"{type(self).__name__}({kind}{sig(self.input_names, self.input_units)} -> "
                f"{sig(self.output_names, self.output_units)})")  # fmt: skip
