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
import numpy as np

from flockpipe.rng import normal_pair, uniform
from flockpipe.trig import cos_sin


@nb.njit(inline="always")
def noisy_rotation(dx, dy, n_range, sigma_range, c, sn):
    """Offset (dx, dy) scaled by 1 + s_r n_range (clamped at 0) and rotated by the bearing error
    whose cosine and sine are c, sn: the reading z' (cos b', sin b') of :func:`noisy_offset`."""
    scale = 1.0 + sigma_range * n_range
    if scale < 0.0:
        scale = 0.0
    c *= scale
    sn *= scale
    return c * dx - sn * dy, sn * dx + c * dy


@nb.njit(inline="always")
def noisy_offset(dx, dy, sigma_range, sigma_bearing, s):
    """Offset (dx, dy) seen with range noise z' = z (1 + s_r n1), bearing b' = b + s_b n2.

    n1, n2 are the standard normal pair of one draw (:func:`flockpipe.rng.normal_pair`); the
    scale 1 + s_r n1 is clamped at 0.
    """
    n_range, n_bearing = normal_pair(s)
    c, sn = cos_sin(sigma_bearing * n_bearing)
    return noisy_rotation(dx, dy, n_range, sigma_range, c, sn)


@nb.njit(inline="always")
def aggregated_reading(dx, dy, sigma_range, sigma_bearing, s):
    """uM-A / uM-R sensor: the true offset of one neighbour inside R_w, with Gaussian noise."""
    return noisy_offset(dx, dy, sigma_range, sigma_bearing, s)


# --- sub-uM: the range-and-bearing board (Pugh et al., 2009; docs/scenario.md, Sensing) ---------
#
# Every control period each neighbour j within R_w sends one message to robot i. A message is lost
# with probability p_loss; a neighbour outside R_w sends nothing that arrives. Robot i keeps, per
# neighbour, its last reading (body-frame offset at the time of receipt) and the number of periods
# missed since; a missed neighbour's last reading is reused until ``max_missed`` periods have been
# missed in a row, and it is then dropped from the neighbour set. ``missed >= max_missed`` also
# marks "never heard": board state starts with every entry at max_missed (see board_state).

NEVER_HEARD = 1 << 30


@nb.njit(inline="always")
def board_reading(dx, dy, sigma_range, sigma_bearing, s):
    """One received message: range sigma proportional to z (8 % of z), additive bearing noise."""
    return noisy_offset(dx, dy, sigma_range, sigma_bearing, s)


@nb.njit
def board_readings(
    x,
    y,
    th,
    i,
    range2,
    sigma_range,
    sigma_bearing,
    p_loss,
    max_missed,
    held_x,
    held_y,
    missed,
    s,
    rx,
    ry,
    idx,
):
    """Readings robot i uses this period (body frame), after loss, hold and expiry.

    ``held_x, held_y, missed`` are robot i's rows of the board state (length N), updated in place.
    Fills rx, ry with the readings and idx with the neighbour indices; returns their number.
    """
    c = math.cos(th[i])
    sn = math.sin(th[i])
    n = 0
    for j in range(x.size):
        if j == i:
            continue
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        if dx * dx + dy * dy <= range2 and uniform(s) >= p_loss:
            bx = c * dx + sn * dy
            by = -sn * dx + c * dy
            held_x[j], held_y[j] = board_reading(bx, by, sigma_range, sigma_bearing, s)
            missed[j] = 0
        elif missed[j] < NEVER_HEARD:
            missed[j] += 1
        if missed[j] < max_missed:
            rx[n] = held_x[j]
            ry[n] = held_y[j]
            idx[n] = j
            n += 1
    return n


@nb.njit
def reading_errors(x, y, th, i, rx, ry, idx, n, acc):
    """Add the realised errors of robot i's n used readings against the true offsets to ``acc``.

    acc[0] += count, acc[1] += sum e_r, acc[2] += sum e_r^2, acc[3] += sum e_b, acc[4] += sum e_b^2
    with e_r = z_used / z_true - 1 (multiplicative range error) and e_b = b_used - b_true (wrapped):
    the effective error of the board, noise and staleness of held readings together.
    """
    c = math.cos(th[i])
    sn = math.sin(th[i])
    for m in range(n):
        j = idx[m]
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        bx = c * dx + sn * dy
        by = -sn * dx + c * dy
        z = math.sqrt(bx * bx + by * by)
        if z == 0.0:
            continue
        er = math.sqrt(rx[m] * rx[m] + ry[m] * ry[m]) / z - 1.0
        eb = math.atan2(ry[m], rx[m]) - math.atan2(by, bx)
        eb = (eb + math.pi) % (2.0 * math.pi) - math.pi
        acc[0] += 1.0
        acc[1] += er
        acc[2] += er * er
        acc[3] += eb
        acc[4] += eb * eb


def board_state(n_robots: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Empty board state of N robots: held offsets (N, N), missed counters all at never heard."""
    held_x = np.zeros((n_robots, n_robots))
    held_y = np.zeros((n_robots, n_robots))
    missed = np.full((n_robots, n_robots), NEVER_HEARD, dtype=np.int64)
    return held_x, held_y, missed
