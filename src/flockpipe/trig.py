"""cos and sin of the small angles of the hot loops: a sensor's bearing error, a period's turn.

Taylor polynomials for |a| <= SMALL_ANGLE, exact to double rounding there, at a third of the cost
of libm's cos and sin and branch-free (a loop over readings that calls :func:`taylor_cos_sin`
can be vectorised); libm beyond.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Below this |angle| the Taylor polynomials of cos (to x^14) and sin (to x^15) are exact to double
# rounding (the first term left out is below 1e-18); larger angles use libm.
SMALL_ANGLE = 0.5
# Taylor coefficients in a^2, highest degree first: cos a = sum (-1)^k a^2k / (2k)!, and sin a =
# a * sum (-1)^k a^2k / (2k + 1)!, k = 7 .. 0.
_COS = np.array([(-1.0) ** k / math.factorial(2 * k) for k in range(7, -1, -1)])
_SIN = np.array([(-1.0) ** k / math.factorial(2 * k + 1) for k in range(7, -1, -1)])


@nb.njit(inline="always")
def taylor_cos_sin(a):
    """(cos a, sin a) by Horner polynomials, exact to rounding for |a| <= SMALL_ANGLE only.

    Branch-free, so a loop over readings that calls it can be vectorised; such a loop must
    redo the readings with |a| > SMALL_ANGLE through :func:`cos_sin`.
    """
    a2 = a * a
    c = 0.0
    sn = 0.0
    for k in range(_COS.size):  # Horner, highest degree first
        c = c * a2 + _COS[k]
        sn = sn * a2 + _SIN[k]
    return c, sn * a


@nb.njit(inline="always")
def cos_sin(a):
    """(cos a, sin a): Horner polynomials for |a| <= 0.5 (exact to rounding), libm beyond.

    Bearing errors are a few tenths of a radian at most, and so is a robot's turn in one
    period; the polynomials cost a third of libm's cos and sin.
    """
    if abs(a) > SMALL_ANGLE:
        return math.cos(a), math.sin(a)
    return taylor_cos_sin(a)
