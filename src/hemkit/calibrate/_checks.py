"""Record checks of a calibration problem: input rows, measured outputs, ranges, unit slips.

:class:`RecordChecks` is a mixin of :class:`~hemkit.calibrate.problem.FitProblem` (split out
of ``problem.py`` to keep modules short); it reads the problem's ``records``, ``preset``,
``cls``, ``check_range``, ``nominal_rate`` and ``method`` and may widen ``preset``'s input range.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..exceptions import ParameterError

#: plausible max|E| / start coercive field of a record (outside: a unit-slip warning); a
#: MV/m-as-V/m slip gives 1e-6, volts without the thickness 1e-4 for a 0.1 mm sample
FIELD_RATIO = (0.05, 300.0)
#: plausible half loop height / start P_R (uC/cm^2 given as C/m^2 gives ~100)
POLARIZATION_RATIO = (0.02, 20.0)


class RecordChecks:
    """The records' consistency with the model and the preset (a FitProblem mixin)."""

    def _check_records(self) -> None:
        m = self.cls
        k = len(m.input_names)
        for r in self.records:
            if r.inputs.shape[0] != k:
                raise ParameterError(
                    f"record {r.name!r} has {r.inputs.shape[0]} input row(s); the "
                    f"{self.preset.kind} model takes {k} ({', '.join(m.input_names)})"
                )
            for n in r.output_names:
                if n not in m.output_names:
                    raise ParameterError(
                        f"record {r.name!r} measures {n!r}; the {self.preset.kind} model "
                        f"outputs {', '.join(m.output_names)}"
                    )
            if r.timepts is None and self.nominal_rate is None and self.method != "slow_input":
                raise ParameterError(
                    f"record {r.name!r} has no time base: pass nominal_rate=... (sweep rate) "
                    "or use rates='athermal', method='slow_input'"
                )
            if r.nuisance.leakage and "polarization" not in r.output_names:
                raise ParameterError(f"record {r.name!r}: leakage needs a measured polarization")
            field = m.control_input == "field"
            if (r.nuisance.leakage or r.nuisance.field_shift) and not field:
                raise ParameterError("leakage and field_shift apply to ferroelectric records only")
            span = m.control_range(self.preset.input) if self.check_range else None
            if span is not None:
                lo, hi = span
                ci = m.input_names.index(m.control_input)
                unit = m.input_units[ci]
                u = r.inputs[ci]
                tol = 1e-9 * (hi - lo)
                outside = u.min() < lo - tol or u.max() > hi + tol
                if outside and self.check_range == "auto":  # widen to the data (a note, no error)
                    lo, hi = min(lo, float(u.min())), max(hi, float(u.max()))
                    wide = {f"{m.control_input}_min": lo, f"{m.control_input}_max": hi}
                    wide_input = dataclasses.replace(self.preset.input, **wide)
                    self.preset = dataclasses.replace(self.preset, input=wide_input)
                    self.range_widened = (lo, hi)
                elif outside:
                    hint = (
                        "check the units (thickness, V vs V/m) or widen the range"
                        if field
                        else "check the units or widen the range"
                    )
                    raise ParameterError(
                        f"record {r.name!r}: the {m.control_input} spans [{u.min():.6g}, "
                        f"{u.max():.6g}] {unit}, "
                        f"outside the model's input range [{lo:.6g}, {hi:.6g}] {unit} ([input] of preset "
                        f"{self.preset.name!r}); {hint}"
                    )

    def _check_units(self) -> list[str]:
        """Warn when a record's magnitude suggests a unit slip (compared with the start values)."""
        import warnings

        from ..exceptions import HemkitWarning

        m = self.cls
        fc = getattr(self.preset.densities, "coercive_mean", None)
        pr = getattr(self.preset.material, "remanence_polarization", None)
        out = []
        for r in self.records:
            if m.control_input == "field" and fc:
                e = float(np.abs(r.inputs[m.input_names.index("field")]).max())
                ratio = e / fc
                if ratio < FIELD_RATIO[0] or ratio > FIELD_RATIO[1]:
                    out.append(
                        f"record {r.name!r}: the field reaches {e:.3g} V/m, {ratio:.3g} x the start "
                        f"coercive field {fc:.3g} V/m: "
                        + (
                            "MV/m given as V/m, or volts without --thickness?"
                            if ratio < 1
                            else "if the units are right, start coercive_mean near the data's coercive field"
                        )
                    )
            if "polarization" in r.output_names and pr:
                y = r.outputs[r.output_names.index("polarization")]
                half = 0.5 * float(np.ptp(y))
                ratio = half / pr
                if half > 0 and ratio < POLARIZATION_RATIO[0] or ratio > POLARIZATION_RATIO[1]:
                    out.append(
                        f"record {r.name!r}: the loop's half height {half:.3g} C/m^2 is {ratio:.3g} x the "
                        f"start P_R {pr:.3g} C/m^2: "
                        + (
                            "uC/cm^2 given as C/m^2 (1 uC/cm^2 = 0.01 C/m^2)?"
                            if ratio > 1
                            else "coulombs without --area, or a start P_R far from the data?"
                        )
                    )
        for msg in out:
            warnings.warn(msg, HemkitWarning, stacklevel=4)
        return out
