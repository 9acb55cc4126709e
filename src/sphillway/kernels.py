"""SPH smoothing kernels in 2D (SPEC §1 "Kernels").

Every kernel has compact support ``2h`` (``q = r/h <= 2``) so that one cell list with cells of
side ``2h`` serves all of them.  Each kernel is a pair of scalar ``@njit`` functions:

``w(r, h)``
    the kernel value ``W(r, h)`` in 1/m².
``f(r, h)``
    the *gradient factor* ``F = (1/r) dW/dr`` in 1/m⁴, so that
    ``∇_a W_ab = F(r_ab) · r_ab``.  Using ``F`` instead of ``dW/dr`` avoids a division by
    ``r`` in the hot loop and is finite at ``r = 0`` for the smooth kernels.

``wf(r, h)`` returns both at once (one formula per kernel; ``w`` and ``f`` are its two
components, which the compiler reduces to the part used).

A kernel is chosen once per run with :func:`get_kernel`; the solver factory compiles the chosen
pair into its fused neighbour loop.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

from numba import njit

__all__ = ["Kernel", "KERNELS", "get_kernel", "SUPPORT_RADIUS", "KERNEL_IDS", "kernel_id", "kernel_wf",
           "kernel_w"]

#: Support radius in units of ``h`` (all kernels).
SUPPORT_RADIUS = 2.0

_PI = math.pi


# --- cubic spline (Monaghan & Lattanzio 1985), the study's default --------------------------

@njit(inline="always", cache=True)
def cubic_spline_w(r, h):
    """Cubic spline ``W = α_D (1 - 1.5q² + 0.75q³)`` (q ≤ 1), ``α_D 0.25 (2-q)³`` (1 ≤ q ≤ 2),
    ``α_D = 10/(7πh²)``."""
    return cubic_spline_wf(r, h)[0]


@njit(inline="always", cache=True)
def cubic_spline_f(r, h):
    """Gradient factor ``(1/r) dW/dr`` of the cubic spline."""
    return cubic_spline_wf(r, h)[1]


# --- Wendland quintic (Wendland 1995) -----------------------------------------------------

@njit(inline="always", cache=True)
def wendland_w(r, h):
    """Wendland quintic ``W = α_D (1 - q/2)⁴ (2q + 1)``, ``α_D = 7/(4πh²)``."""
    return wendland_wf(r, h)[0]


@njit(inline="always", cache=True)
def wendland_f(r, h):
    """Gradient factor of the Wendland quintic: ``-5 α_D (1 - q/2)³ / h²``."""
    return wendland_wf(r, h)[1]


# --- quadratic (Johnson et al. 1996) -----------------------------------------------------

@njit(inline="always", cache=True)
def quadratic_w(r, h):
    """Quadratic ``W = α_D (3q²/16 - 3q/4 + 3/4)``, ``α_D = 2/(πh²)``."""
    q = r / h
    if q < 2.0:
        return 2.0 / (_PI * h * h) * (0.1875 * q * q - 0.75 * q + 0.75)
    return 0.0


@njit(inline="always", cache=True)
def quadratic_f(r, h):
    """Gradient factor of the quadratic kernel, ``α_D (3/8 - 3/(4q)) / h²``.

    The quadratic kernel has a non-zero slope at the origin, so ``F`` is singular at ``r = 0``;
    the self pair is never evaluated and coincident particles get ``F = 0``.
    """
    q = r / h
    if q < 2.0 and q > 1e-12:
        return 2.0 / (_PI * h * h) * (0.375 - 0.75 / q) / (h * h)
    return 0.0


# --- Gaussian, cut at q = 2 and renormalised ------------------------------------------------

_GAUSS_NORM = 1.0 - math.exp(-4.0)


@njit(inline="always", cache=True)
def gaussian_w(r, h):
    """Gaussian ``W = α_D exp(-q²)`` cut at ``q = 2``, ``α_D = 1/(πh²(1 - e⁻⁴))``.

    The renormalisation keeps ``∫W dA = 1`` exactly; SPHysics cuts without it and is 1.8 %
    short of mass.
    """
    return gaussian_wf(r, h)[0]


@njit(inline="always", cache=True)
def gaussian_f(r, h):
    """Gradient factor of the cut Gaussian, ``-2 α_D exp(-q²) / h²``."""
    return gaussian_wf(r, h)[1]


# --- value and gradient factor in one call (the hot loop needs both for XSPH) ---------------

@njit(inline="always", cache=True)
def cubic_spline_wf(r, h):
    """``(W, F)`` of the cubic spline in one evaluation."""
    q = r / h
    a = 10.0 / (7.0 * _PI * h * h)
    if q < 1.0:
        return a * (1.0 - 1.5 * q * q + 0.75 * q * q * q), a * (-3.0 + 2.25 * q) / (h * h)
    if q < 2.0:
        t = 2.0 - q
        return a * 0.25 * t * t * t, -0.75 * a * t * t / (q * h * h)
    return 0.0, 0.0


@njit(inline="always", cache=True)
def wendland_wf(r, h):
    """``(W, F)`` of the Wendland quintic in one evaluation."""
    q = r / h
    if q < 2.0:
        t = 1.0 - 0.5 * q
        a = 7.0 / (4.0 * _PI * h * h)
        t3 = t * t * t
        return a * t3 * t * (2.0 * q + 1.0), -5.0 * a * t3 / (h * h)
    return 0.0, 0.0


@njit(inline="always", cache=True)
def quadratic_wf(r, h):
    """``(W, F)`` of the quadratic kernel in one evaluation."""
    return quadratic_w(r, h), quadratic_f(r, h)


@njit(inline="always", cache=True)
def gaussian_wf(r, h):
    """``(W, F)`` of the cut Gaussian in one evaluation."""
    q = r / h
    if q < 2.0:
        w = math.exp(-q * q) / (_PI * h * h * _GAUSS_NORM)
        return w, -2.0 * w / (h * h)
    return 0.0, 0.0


class Kernel(NamedTuple):
    """A smoothing kernel: name, value ``w(r, h)`` and gradient factor ``f(r, h)``."""

    name: str
    w: Callable[[float, float], float]
    f: Callable[[float, float], float]
    wf: Callable[[float, float], tuple]


KERNELS: dict[str, Kernel] = {
    "cubic_spline": Kernel("cubic_spline", cubic_spline_w, cubic_spline_f, cubic_spline_wf),
    "wendland": Kernel("wendland", wendland_w, wendland_f, wendland_wf),
    "quadratic": Kernel("quadratic", quadratic_w, quadratic_f, quadratic_wf),
    "gaussian": Kernel("gaussian", gaussian_w, gaussian_f, gaussian_wf),
}


def get_kernel(name: str) -> Kernel:
    """Return the kernel called ``name`` (one of :data:`KERNELS`)."""
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(
            f"physics.kernel = {name!r} is not a kernel; allowed: {', '.join(KERNELS)}"
        ) from None


#: Integer code of each kernel for :func:`kernel_wf` / :func:`kernel_w`.  The solver factories
#: capture this code (a plain int) in their closures instead of the kernel functions, because
#: Numba's on-disk cache keys a closure by its captured values: an int gives the same key in
#: every process, a captured dispatcher does not (the loop was recompiled in each new process).
KERNEL_IDS = {"cubic_spline": 0, "wendland": 1, "quadratic": 2, "gaussian": 3}


@njit(inline="always", cache=True)
def kernel_wf(kernel_id, r, h):
    """``(W, F)`` of the kernel with code ``kernel_id`` (:data:`KERNEL_IDS`); with a constant
    code the compiler keeps only that kernel's branch."""
    if kernel_id == 0:
        return cubic_spline_wf(r, h)
    if kernel_id == 1:
        return wendland_wf(r, h)
    if kernel_id == 2:
        return quadratic_wf(r, h)
    return gaussian_wf(r, h)


@njit(inline="always", cache=True)
def kernel_w(kernel_id, r, h):
    """``W`` of the kernel with code ``kernel_id`` (:data:`KERNEL_IDS`)."""
    return kernel_wf(kernel_id, r, h)[0]


def kernel_id(name: str) -> int:
    """The :data:`KERNEL_IDS` code of kernel ``name`` (checked like :func:`get_kernel`)."""
    get_kernel(name)
    return KERNEL_IDS[name]
