"""
Optimal control under parameter uncertainty
===========================================

Chapter 6: find the field that makes a PZT rod's strain track a reference when the
relaxation time tau is uncertain (normal, 10 % standard deviation). The cost is evaluated
by stochastic collocation (Gauss-Hermite nodes in tau) and its exact gradient by the
discrete adjoint. The objective "var" weighs the mean output's tracking error (c1) and
the output's variance (c2); the figure shows the mean strain with its +-2 sigma band.
A 16 x 16 grid and a 1 s horizon of 20 pieces keep the example short.
"""

import numpy as np

import hemkit as hk
from hemkit.controllers.optimal import ControlParameterization, TrackingProblem, solve_tracking
from hemkit.plants import RodStrainPlant
from hemkit.plot import plot_optimal_inputs, plot_uncertain_tracking
from hemkit.uq import Normal

plant = RodStrainPlant.from_preset("pzt_90deg_smith2005", grid=hk.GridParams(16, 16))
ctrl = ControlParameterization(1.0, 20, dt=0.01)  # s, piecewise-constant field
ref = plant.simulate(ctrl.dt, 0.5e6 + 0.25e6 * np.sin(2 * np.pi * ctrl.timepts))["strain"]

prob = TrackingProblem(plant, ctrl, ref, uncertain={"relaxation_time": Normal(0.07, 0.007)},
                       objective="var", c1=1.0, c2=10.0, order=3)
res = solve_tracking(prob, maxiter=30)
o = res.objective
print(f"norm of the mean error {o.norm_mean:.3g}, of the variance {o.norm_variance:.3g}")
cases = [("objective 'var', tau ~ N(0.07 s, 0.007 s)", res)]

fig1 = plot_uncertain_tracking([cases])
fig2 = plot_optimal_inputs(cases)
