"""README.md's quotes of numbers that other plug-ins compute (the README is the coordinator's).

Imported by tools/docs_numbers.py like every ``tools/numbers_*.py``; it declares no group.
"""

from docs_numbers import quote

QUOTES = [
    # docs/calibration.md's walk-through (tools/numbers_err.py, group cal_walkthrough)
    quote("README.md", "to fits whose rms residual is {cal_l1_pct} %\n(first loop) and {cal_l2_pct} % "
                       "(second loop) of the loop height"),
]
