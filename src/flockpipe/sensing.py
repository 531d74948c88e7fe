"""Range-and-bearing sensor models (Pugh et al., 2009).

* :func:`aggregated_reading`: the single omnidirectional sensor of uM-A and uM-R (Section 3.1):
  Gaussian multiplicative range noise and additive bearing noise, sigmas calibrated from sub-uM.
* The board model of sub-uM (per-message loss, last-reading hold and expiry) lives below it.

A reading is returned as a relative position ``z' (cos b', sin b')`` in the frame of the true
offset, which is what the controller consumes (:func:`flockpipe.control.flocking_vector`).
"""

from __future__ import annotations

import math

import numba as nb

from flockpipe.rng import normal


@nb.njit(inline="always")
def noisy_offset(dx, dy, sigma_range, sigma_bearing, s):
    """Offset (dx, dy) seen through range noise z' = z (1 + sigma_r n1) and bearing noise b' = b + sigma_b n2."""
    scale = 1.0 + sigma_range * normal(s)
    if scale < 0.0:
        scale = 0.0
    delta = sigma_bearing * normal(s)
    c = math.cos(delta) * scale
    sn = math.sin(delta) * scale
    return c * dx - sn * dy, sn * dx + c * dy


@nb.njit(inline="always")
def aggregated_reading(dx, dy, sigma_range, sigma_bearing, s):
    """uM-A / uM-R sensor: the true offset of one neighbour inside R_w, with Gaussian noise."""
    return noisy_offset(dx, dy, sigma_range, sigma_bearing, s)
