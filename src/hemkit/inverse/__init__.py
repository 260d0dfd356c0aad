"""Inverse compensation by bounded bisection over quantized inputs (seed Chapter 3)."""

from .bisection import InverseCompensator, InverseResponse, invert, worst_case_forward_calls
from .rate_limited import RateLimitedInverseResponse, count_reversals, invert_rate_limited  # noqa: F401

__all__ = ["InverseCompensator", "InverseResponse", "invert", "worst_case_forward_calls"]
