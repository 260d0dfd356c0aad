"""Exceptions and warnings raised by hemkit.

Every error a user can cause derives from :class:`HemkitError`, so a caller (and the
command line) can catch one class. Invalid arguments also derive from ``ValueError``.
"""

from __future__ import annotations

__all__ = ["HemkitError", "HemkitWarning", "InversionError", "ParameterError"]


class HemkitError(Exception):
    """Base class of every error hemkit raises on purpose.

    Examples
    --------
    >>> issubclass(ParameterError, HemkitError) and issubclass(InversionError, HemkitError)
    True
    """


class ParameterError(HemkitError, ValueError):
    """An argument, parameter or file value is invalid.

    The message names the offending argument (and the index for arrays), what was
    expected and what was received.

    Examples
    --------
    A ``ValueError`` too, so generic handlers still catch it:

    >>> import hemkit as hk
    >>> try:
    ...     hk.GridParams(n_coercive=0)
    ... except ValueError as exc:
    ...     print(type(exc).__name__)
    ParameterError
    """


class InversionError(HemkitError, RuntimeError):
    """An inverse could not be computed for a reason other than bad input.

    Examples
    --------
    >>> issubclass(InversionError, RuntimeError)
    True
    """


class HemkitWarning(UserWarning):
    """A recoverable condition (clamped input, infeasible target) that is also flagged.

    Examples
    --------
    Filter hemkit's own warnings without silencing others':

    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", HemkitWarning)
    ...     warnings.warn("coarse grid", HemkitWarning)    # ignored
    """
