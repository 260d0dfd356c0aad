"""Tolerances used across the tests, in one place (passed explicitly to assert_allclose)."""

#: kernel vs. pure-Python reference with the same arithmetic order up to reassociation
KERNEL_VS_NAIVE = dict(rtol=1e-11, atol=1e-13)
#: the streaming step vs. the batch simulate (same kernel): the issue's 1e-14 requirement
STEP_VS_SIMULATE = dict(rtol=0.0, atol=1e-14)
#: erfcx against scipy.special.erfcx
ERFCX_RTOL = 2e-14
#: phase-fraction bounds may be missed by rounding in the 2x2 Cramer solve only
FRACTION_ROUNDING = 1e-12
#: discrete adjoint vs. central finite differences (the issue's 1e-6 relative requirement)
ADJOINT_VS_FD_RTOL = 1e-6
#: quadrature rules on polynomials they integrate exactly (rounding of the weights only)
QUADRATURE_EXACT = dict(rtol=1e-12, atol=1e-12)
#: calibration: a synthetic-recovery estimate must lie within this many reported standard deviations
RECOVERY_SIGMAS = 4.0
#: calibration: the stored-history (density-only) path vs. a direct simulate
STATES_VS_SIMULATE = dict(rtol=1e-12, atol=1e-14)
#: calibration: Monte Carlo moments of a sampler vs. the exact Gaussian target (relative)
SAMPLER_MOMENTS = 0.1
#: discrete heat balance of the bender: identity up to round-off of ~300 K temperatures
HEAT_BALANCE_IDENTITY = dict(rtol=0.0, atol=1e-9)
#: Bouc-Wen RK4 in the input (substeps rho h <= 0.02: global error ~1e-9) vs. closed forms
BOUC_WEN_RK4 = dict(rtol=0.0, atol=1e-8)

# ---- oracle tests (issue 22): closed forms and hand-computed steps
#: a closed form evaluated in another order (a few ulps of accumulated rounding)
CLOSED_FORM = dict(rtol=1e-12, atol=0.0)
#: a dense-sampling or brute-force oracle of a smooth extremum (sampling error ~1e-8 relative)
DENSE_SAMPLING = dict(rtol=1e-7, atol=0.0)
