"""Fig. 4.2 of the seed: whether the closed loop's strain-field curve is a hysteresis loop.

The open-loop loop width over the field range the closed loop used (and over +-2 MV/m), and the
computed sentence and verdict ``hemkit reproduce ch4`` prints for the figure.
"""

from __future__ import annotations

import numpy as np


def _loop_width(plant, e_lo, e_hi, periods=10, n=1000):
    """Open-loop field cycle e_lo -> e_hi -> e_lo (raised cosine, n steps a period, from poled).

    Returns (width, span, field, strain) of the last period: width is the largest strain
    difference between the rising and falling branches at equal field after removing the
    period's linear drift (the poled state still relaxes), span the strain range.
    """
    k = np.arange(periods * n + 1)
    e = e_lo + (e_hi - e_lo) * 0.5 * (1 - np.cos(2 * np.pi * k / n))
    eps = plant.simulate(plant.dt * k, e, "poled").strain
    e, eps = e[-n - 1 :], eps[-n - 1 :]
    eps = eps - (eps[-1] - eps[0]) * np.arange(n + 1) / n
    h = n // 2
    grid = np.linspace(e_lo, e_hi, 201)
    up = np.interp(grid, e[: h + 1], eps[: h + 1])
    down = np.interp(grid, e[h:][::-1], eps[h:][::-1])
    return float(np.abs(up - down).max()), float(eps.max() - eps.min()), e, eps


def fig_4_2_sentence(e_hi, width, span, width_bipolar, span_bipolar, prestress) -> str:
    """Fig. 4.2's sentence: whether the closed loop's strain-field curve is a hysteresis loop.

    ``e_hi`` [V/m]: the largest field the loop applied; ``width``/``span`` [-]: the open-loop
    loop width and strain span over 0..e_hi (:func:`_loop_width`); ``*_bipolar``: the same over
    +-2 MV/m; ``prestress`` [Pa]. The seed says the figure confirms "a hysteretic regime"; a loop
    counts as open when its width is at least 1 % of its span.
    """
    rel = 100 * width / span
    head = (f"Fig. 4.2: the loop applies 0-{e_hi / 1e6:.3g} MV/m; cycling the plant over that range "
            f"(open loop, 10 Hz, 10 periods from poled, last period, drift removed) opens the "
            f"strain-field loop by {width * 1e2:.2g} % strain over a {span * 1e2:.3g} % span "
            f"({rel:.2g}% of it)")
    if fig_4_2_verdict(width, span) == "hysteretic":
        head += ": a visible loop, confirming the seed's 'hysteretic regime'"
    else:
        head += (": the curves are parallel lines, not loops, so the seed's 'confirming a hysteretic "
                 f"regime' is not supported at {prestress / 1e6:g} MPa")
    return head + (f"; the variant fig4_2_variant_loops.png cycles the same plant over +-2 MV/m (the "
                   f"compensated loop is confined to E >= 0, Remark 6): width {width_bipolar * 1e2:.3g} % "
                   f"over {span_bipolar * 1e2:.3g} %.")  # fmt: skip


def fig_4_2_verdict(width, span) -> str:
    """'hysteretic' when the loop's width is at least 1 % of its strain span, else 'anhysteretic'."""
    return "hysteretic" if width >= 0.01 * span else "anhysteretic"
