"""Inverse compensation by bounded bisection over quantized inputs (seed Chapter 3)."""

from .bisection import InverseCompensator, InverseResponse, invert, worst_case_forward_calls

__all__ = ["InverseCompensator", "InverseResponse", "invert", "worst_case_forward_calls"]
