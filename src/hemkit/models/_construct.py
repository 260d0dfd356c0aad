"""Construction pieces of the HEM models (:class:`hemkit.models.base.HysteresisModel`).

The public constructor signature each model class shows, the grid a model is built on, the
look-up table of a table-driven model and the named initial states. Kept out of ``base.py`` so
the base class holds the contract; nothing here is public.
"""

from __future__ import annotations

import inspect
import warnings

import numpy as np

from ..exceptions import HemkitWarning, ParameterError
from ..grid import Grid, build_grid
from ..params import GridParams


def model_signature(cls) -> inspect.Signature:
    """The public constructor signature of a HEM model class.

    The parameters of the shared ``cls.__init__`` (:meth:`HysteresisModel.__init__`) typed by the
    class (``material_type``, ``densities_type``), ``rates`` defaulting to its ``default_rates``,
    then its ``_extra_keywords``.
    """
    kw = inspect.Parameter.KEYWORD_ONLY
    params = [
        p for p in inspect.signature(cls.__init__).parameters.values()
        if p.kind is not inspect.Parameter.VAR_KEYWORD and p.name != "self"
    ]  # fmt: skip
    typed = {
        "material": {"annotation": cls.material_type.__name__},
        "densities": {"annotation": f"{cls.densities_type.__name__} | None"},
        "grid": {"annotation": "GridParams | Grid | None"},
        "rates": {"annotation": "str", "default": cls.default_rates},
    }
    params = [p.replace(**typed.get(p.name, {})) for p in params]
    params += [inspect.Parameter(n, kw, default=d, annotation=a) for n, d, a in cls._extra_keywords]
    return inspect.Signature(params)


def model_grid(densities, grid) -> Grid:
    """``grid`` itself if it is a built :class:`Grid`, else the grid of ``densities`` it describes.

    Raises
    ------
    ParameterError
        If ``grid`` is neither a Grid nor a GridParams, or ``densities`` is not a density
        parameter set while ``grid`` is not a Grid.
    """
    if isinstance(grid, Grid):
        return grid
    if not isinstance(grid, GridParams):
        raise ParameterError(f"grid must be a Grid or GridParams, got {type(grid).__name__}")
    if not hasattr(densities, "coercive_density"):
        raise ParameterError("densities must be a DensityParams when grid is not a Grid")
    return build_grid(
        densities.coercive_density(),
        densities.interaction_density(),
        grid.n_coercive,
        grid.n_interaction,
        rule=grid.rule,
        coercive_rule=grid.coercive_rule,
        interaction_rule=grid.interaction_rule,
        coercive_range=grid.coercive_range,
        interaction_range=grid.interaction_range,
        renormalize=grid.renormalize,
    )


def model_table(model, method: str, input_set, table: str, interleave: int):
    """The look-up table of a table-driven model (:func:`hemkit.tables.build_table`).

    Warns (HemkitWarning) when the model's grid carries less than 98 % of the density mass.

    Raises
    ------
    ParameterError
        If ``method`` is not implicit Euler, the model has no ``dt`` or ``input_set`` is None.
    """
    from ..tables import build_table

    if method != "implicit_euler":
        raise ParameterError(f"look-up tables hold implicit-Euler coefficients; method={method!r}")
    if model.dt is None:
        raise ParameterError("a table-driven model needs its fixed time step: pass dt=...")
    if input_set is None:
        raise ParameterError("a table-driven model needs input_set (the quantized input range)")
    out = build_table(model, input_set, table, interleave=interleave, dt=model.dt)
    grid = model.grid
    if grid.density_integral < 0.98:
        lo, hi = grid.interaction_nodes[[0, -1]]
        scaled = ("it was renormalized to 1 (the density truncated to this range)"
                  if grid.renormalized else "outputs are scaled accordingly")  # fmt: skip
        warnings.warn(
            f"the grid carries only {grid.density_integral:.3f} of the density mass "
            f"(E_I in [{lo:.4g}, {hi:.4g}] V/m); {scaled}. Use more "
            "interaction nodes (a uniform table grid spans N_I x interleave x input step)",
            HemkitWarning,
            stacklevel=3,
        )
    return out


#: a ``_named_states`` entry: every cell in the orientation its interaction value favours
BY_INTERACTION = "by_interaction"


def named_fractions(model, name: str) -> np.ndarray:
    """The state fractions of the initial state ``name`` from the class's ``_named_states``.

    ``model._named_states`` maps each name to the stored component (index into the leading
    axis of the fractions) that every cell is in; to None, every cell in the implied component
    (1 minus the stored ones: x- of the 180-degree model, x90, austenite); or to
    :data:`BY_INTERACTION`, each interaction row in the orientation its E_I favours (x+ = 1
    where E_I > 0; where E_I < 0 x- = 1, stored or implied; half-half at E_I = 0).
    """
    rule = model._named_states[name]
    n = model.n_components
    x = np.zeros((n, *model.grid.shape))
    if rule == BY_INTERACTION:
        ei = model.grid.interaction_nodes
        x[0] = np.where(ei > 0, 1.0, np.where(ei < 0, 0.0, 0.5))[:, None]
        if n > 1:
            x[1] = 1.0 - x[0]
    elif rule is not None:
        x[rule] = 1.0
    return x if n > 1 else x[0]
