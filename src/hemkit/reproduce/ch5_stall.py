"""Fig. 5.3's stall analysis: from the measured numbers to the sentence and the verdicts.

:func:`hemkit.reproduce.ch5.fig_5_3` runs the simulations and fills a :class:`StallFindings`;
the functions here only read it (no simulation), so the sentence's logic can be fed
either side of each criterion.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..loops.adaptive import regressor_gram

#: the columns of fig5_3_stall_tests.csv after the law (``{refine}``: the step refinement)
STALL_HEADER = (
    "final |err| (seed h)",
    "h/{refine}",
    "3-tone reference",
    "4x longer",
    "projection >= 0",
    "Gram eig min/max",
    "Gram eig min/max, 3-tone",
)


@dataclasses.dataclass(frozen=True)
class StallFindings:
    """What Fig. 5.3's sentence and verdicts state, measured on the runs (times in s).

    ``rows`` are the stall-test table's rows (strings, :data:`STALL_HEADER`); ``ev`` the
    eigenvalues of the non-composite run's regressor Gram matrix over the second half;
    ``share`` the fraction of the final squared error in its directions with eigenvalue
    < 1% of the largest; ``big`` the index of the largest final error component;
    ``excited`` the whole-run excitation split (:func:`excitation_split`).
    """

    e0: float
    t80: dict
    t50: dict
    final: dict
    refine: int
    rows: list
    gram_min: dict
    ev: np.ndarray
    share: float
    big: int
    err_big: float
    true_weights: np.ndarray
    excited: tuple

    def final_column(self, column: int) -> list[float]:
        """Column ``column`` of the table (1: seed step, 2: refined, 3: 3-tone, ...) as numbers."""
        return [float(r[column]) for r in self.rows]

    def change(self, column: int) -> float:
        """Largest relative change of the final error from the seed run to ``column``'s run."""
        pairs = zip(self.final_column(1), self.final_column(column), strict=True)
        return max(abs(a - b) / a for a, b in pairs)

    @property
    def speed(self) -> float:
        """How many times faster the composite law reaches 80% of the initial weight error."""
        return self.t80["noncomposite"] / self.t80["composite"]

    @property
    def stall(self) -> bool:
        """Both laws end above half the initial error, within 10% of it of each other."""
        fin = self.final
        return all(v > 0.5 * self.e0 for v in fin.values()) and abs(
            fin["composite"] - fin["noncomposite"]
        ) < 0.1 * self.e0


def excitation_split(r, threshold=1e-3):
    """(number excited, number of eigenvalues, |err| excited (start, end), |err| rest (start, end)).

    The eigenvalues of the whole run's regressor Gram matrix int_0^T W W^T dt at or above
    ``threshold`` times the largest are the excited directions; the run's weight error is
    projected on them and on the others, at the start and at the end.
    """
    ev, vec = np.linalg.eigh(regressor_gram(r))
    exc = ev >= threshold * ev[-1]
    err0, err = r.weight_errors[:, 0], r.weight_errors[:, -1]
    in_exc = (np.linalg.norm(vec[:, exc].T @ err0), np.linalg.norm(vec[:, exc].T @ err))
    out_exc = (np.linalg.norm(vec[:, ~exc].T @ err0), np.linalg.norm(vec[:, ~exc].T @ err))
    return int(exc.sum()), ev.size, in_exc, out_exc


def _condition(ev):
    if ev[0] <= 1e-12 * ev[-1]:
        return f"eigenvalues from {ev[0]:.1e} to {ev[-1]:.1e} (numerically singular)"
    return f"condition number {ev[-1] / ev[0]:.1e}"


def _excitation_sentence(excited) -> str:
    """The sentence on the excitation split (:func:`excitation_split`)."""
    n_exc, n_ev, in_exc, out_exc = excited
    moved = abs(out_exc[1] - out_exc[0]) / out_exc[0]
    return (
        f"The stall is an excitation effect: only {n_exc} of the {n_ev} eigenvalues of "
        f"the regressor Gram matrix int_0^T W W^T dt are >= 1e-3 of the largest; the (non-composite) "
        f"error in those {n_exc} excited directions falls from {in_exc[0]:.3f} to {in_exc[1]:.3f}, "
        f"the error in the other {n_ev - n_exc} goes from {out_exc[0]:.3f} to {out_exc[1]:.3f} "
        f"({100 * moved:.1f}% change): the data carry no information on them, whatever the adaptation "
        "law. "
    )


def fig_5_3_sentence(m: StallFindings) -> str:
    """Fig. 5.3's sentence: the stall and the seed's three explanations, tested."""

    def when(v):
        return "never" if np.isnan(v) else f"{v:.1f} s"

    th, half, fin, speed, refine = m.t80, m.t50, m.final, m.speed, m.refine
    step_change, rich_change = m.change(2), m.change(3)
    g0, g1 = m.gram_min["noncomposite"]
    big, true_big = m.big, m.true_weights[m.big]
    return (
        f"Initial weight error {m.e0:.3f}. Time to reach 80% of it: {th['noncomposite']:.1f} s "
        f"(non-composite) vs {th['composite']:.1f} s (composite), {speed:.1f}x "
        f"{'faster, as the seed says' if speed > 1 else 'slower, unlike the seed'}; time to halve it: "
        f"{when(half['noncomposite'])} / {when(half['composite'])}. Final errors "
        f"{fin['noncomposite']:.3f} and {fin['composite']:.3f}: "
        + ("both stall at about the same non-zero level, as in the seed. " if m.stall
           else "no common stall. ")  # fmt: skip
        + _excitation_sentence(m.excited)
        + "The seed's three explanations tested: (1) integration accuracy - refining the step "
        f"{refine}x changes the final error by at most {100 * step_change:.1f}% "
        f"({', '.join(f'{v:.4f}' for v in m.final_column(2))}): "
        f"{'not the cause' if step_change < 0.02 else 'it matters'}. (2) excitation - the cause (above); "
        f"a richer 3-tone reference does not cure it: the final error changes by at most "
        f"{100 * rich_change:.1f}% ({', '.join(f'{v:.4f}' for v in m.final_column(3))}) "
        f"({'although it raises' if g1 > g0 else 'and it does not raise'} the smallest Gram "
        f"eigenvalue, {g0:.1e} -> {g1:.1e}), so these three tones do not excite the missing directions; "
        f"the regressor Gram matrix int W W^T dt has "
        f"{_condition(m.ev)} and {100 * m.share:.1f}% of the final squared error "
        f"lies in directions with eigenvalue < 1% of the largest: the data carry almost no "
        f"information on those weight combinations. (3) small weights - the largest error "
        f"component is xi_{big + 1} (true {true_big:.2f}, error {m.err_big:+.3f}), "
        + (
            "compensated by negative small weights: it is the near-collinearity of the 9 basis "
            "regressors (a parameterisation that is insensitive to these combinations), not the "
            "smallness of a weight, that stops the estimate; "
            if true_big == m.true_weights.max()
            else "a small weight: the parameterisation is insensitive to it; "
        )
        + f"keeping the weights non-negative "
        f"(projection) lowers the final error to {float(m.rows[0][5]):.3f} / {float(m.rows[1][5]):.3f}."
    )


def fig_5_3_verdicts(m: StallFindings) -> dict[str, str]:
    """The verdicts Fig. 5.3's sentence states (the slow tests compare fast and full runs)."""
    g0, g1 = m.gram_min["noncomposite"]
    return {
        "composite reaches 80% first": "yes" if m.speed > 1 else "no",
        "common stall": "yes" if m.stall else "no",
        "excited Gram directions": str(m.excited[0]),
        "integration accuracy": "not the cause" if m.change(2) < 0.02 else "matters",
        "3-tone reference raises the smallest eigenvalue": "yes" if g1 > g0 else "no",
        "Gram matrix": "numerically singular" if m.ev[0] <= 1e-12 * m.ev[-1] else "regular",
        "largest error component": f"xi_{m.big + 1}",
        "projection lowers the final error": "yes" if float(m.rows[0][5]) < m.final["noncomposite"] else "no",
    }
