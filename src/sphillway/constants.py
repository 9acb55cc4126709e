"""Physical and numerical constants shared by the solver and the analysis (SI units)."""

#: Gravitational acceleration g (m/s²); 9.81 as in the 2013 study and SPHysics.
GRAVITY = 9.81
#: Reference density of water ρ0 (kg/m³).
RHO0 = 1000.0
#: Tait exponent γ (SPEC §1, equation of state).
TAIT_GAMMA = 7.0
#: Kinematic viscosity of water ν0 (m²/s) for the laminar term (Lo & Shao 2002).
NU0 = 1.0e-6
#: Smagorinsky constant C_s of the SPS model (Gotoh et al. 2004).
SPS_CS = 0.12
#: Isotropic-part constant C_I of the SPS model (Gotoh et al. 2004).
SPS_CI = 0.0066
#: Atmospheric pressure (Pa) for absolute pressures (cavitation index).
P_ATM = 101325.0
#: Default of ``physics.gradient_fallback``: the smallest singular value of ``M_a`` at or below
#: which gradient correction falls back to ``∇W``.  ``σ_min(M_a)`` is 1 in the bulk, about ½
#: at a flat free surface, 0.27 at the corner of a regular block (0.21 jittered) and near 0 for
#: a splash particle.  Why 0.3: the Koshizuka & Oka dam break's front tip on the floor is such a corner,
#: and with the fallback at 0.2 (or on ``|det M_a| <= 0.01``, the earlier test) ``L_a``
#: amplifies one direction there 3-5 times and the run fails; at 0.3 gradient correction +
#: Riemann solver runs it within 4 % (docs/numerics.md).  The price: corners of the water use
#: the plain gradient; a gentle flow that needs them exact can set 0.1.
GRADIENT_FALLBACK_SIGMA = 0.3
