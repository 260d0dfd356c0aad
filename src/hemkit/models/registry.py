"""Model kinds: the one map from a preset's ``[model] kind`` to its model class.

Params loading (:func:`hemkit.load_preset`), the command line and calibration look a kind up
here and then ask the class through its contract hooks (``material_type``,
``densities_type``, ``input_type``, ``n_components``, ``linear_parameters``,
``control_range``, ...); nothing outside ``hemkit.models`` compares kind strings.

The built-in kinds are registered by dotted path, so looking one up imports only that
model's module (and this module imports nothing of hemkit at all: ``hemkit.params`` may use
it without an import cycle). A new model registers itself with one line::

    register_model("play", PlayModel)          # or @register_model("play") on the class

Examples
--------
>>> from hemkit.models.registry import model_class, model_kinds
>>> model_kinds()[:3]  # the built-in kinds come first
('ferro180', 'ferro90', 'sma')
>>> model_class("ferro90").__name__
'Ferroelectric90'
"""

from __future__ import annotations

import importlib

__all__ = ["model_class", "model_kinds", "register_model", "unregister_model"]

#: kind -> model class, or "module:attribute" of a built-in class not imported yet
_MODELS: dict[str, object] = {
    "ferro180": "hemkit.models.ferro180:Ferroelectric180",
    "ferro90": "hemkit.models.ferro90:Ferroelectric90",
    "sma": "hemkit.models.sma:ShapeMemoryAlloy",
}

#: the preset-section types a registered class must name (see ``ModelContract``)
_REQUIRED = ("material_type", "densities_type", "input_type")


def model_kinds() -> tuple[str, ...]:
    """The registered kinds, in registration order."""
    return tuple(_MODELS)


def model_class(kind: str) -> type:
    """The model class registered for ``kind``.

    Raises
    ------
    ParameterError
        ``kind`` is not registered (the message lists the registered kinds).
    """
    entry = _MODELS.get(kind) if isinstance(kind, str) else None
    if entry is None:
        from .._validate import check_choice

        check_choice("model kind", kind, _MODELS)  # raises, listing the registered kinds
    if isinstance(entry, str):
        module, _, name = entry.partition(":")
        entry = getattr(importlib.import_module(module), name)
        _MODELS[kind] = entry
    return entry


def register_model(kind: str, cls: type | None = None, *, replace: bool = False):
    """Register ``cls`` under ``kind`` (usable as a class decorator without ``cls``).

    Parameters
    ----------
    kind : str
        The preset's ``[model] kind`` (a non-empty identifier-like string).
    cls : type, optional
        A model class keeping the contract (:class:`~hemkit.models.contract.ModelContract`) that
        names its preset sections in ``material_type``, ``densities_type`` and ``input_type``
        (None where the model has no such section) and builds from a preset with
        ``from_preset``. The class's ``kind`` attribute is set to ``kind``.
    replace : bool, default False
        Allow replacing an existing registration (otherwise a ParameterError).

    Returns
    -------
    cls, or a decorator registering the class it decorates.
    """
    from ..exceptions import ParameterError

    if not isinstance(kind, str) or not kind.replace("_", "").isalnum():
        raise ParameterError(f"a model kind is a non-empty identifier like 'ferro180', got {kind!r}")

    def add(c):
        if not isinstance(c, type):
            raise ParameterError(f"register_model needs a class, got {type(c).__name__}")
        missing = [a for a in (*_REQUIRED, "from_preset") if not hasattr(c, a)]
        if missing:
            raise ParameterError(f"{c.__name__} cannot be registered: it has no {', '.join(missing)}")
        if kind in _MODELS and not replace and _MODELS[kind] is not c:
            raise ParameterError(f"model kind {kind!r} is already registered; pass replace=True")
        c.kind = kind
        _MODELS[kind] = c
        return c

    return add if cls is None else add(cls)


def unregister_model(kind: str) -> None:
    """Remove a registration (a test's temporary model); built-in kinds cannot be removed."""
    from ..exceptions import ParameterError

    if kind in ("ferro180", "ferro90", "sma"):
        raise ParameterError(f"the built-in model kind {kind!r} cannot be unregistered")
    if kind not in _MODELS:
        raise ParameterError(f"model kind {kind!r} is not registered")
    del _MODELS[kind]
