"""Seeded random streams, usable inside numba kernels.

Every stream is derived from ``numpy.random.SeedSequence(seed, spawn_key=(model, N, traj, run))``
(docs/design.md, Reproducibility): a run's numbers do not depend on job order, ``-j`` or executor.
Inside kernels each run owns a xoshiro256** state (Blackman & Vigna) seeded from that sequence, and
Gaussian draws use the Marsaglia-Tsang ziggurat, two normals per 64-bit draw (one sensor reading's
range and bearing errors): numba's own ``np.random`` has one global state per thread and a slow
normal sampler, which would dominate the uM-A step.
"""

from __future__ import annotations

import zlib

import numba as nb
import numpy as np

_U64 = np.uint64


def stream_key(*parts: object) -> tuple[int, ...]:
    """Spawn key of non-negative ints for any mix of names and numbers (names hashed with CRC32)."""
    key = []
    for part in parts:
        if isinstance(part, (int, np.integer)):
            if part < 0:
                raise ValueError(f"stream key parts must be >= 0, got {part}")
            key.append(int(part))
        else:
            key.append(zlib.crc32(str(part).encode()))
    return tuple(key)


def seed_sequence(seed: int, *parts: object) -> np.random.SeedSequence:
    """The SeedSequence of one stream: ``SeedSequence(seed, spawn_key=stream_key(*parts))``."""
    return np.random.SeedSequence(int(seed), spawn_key=stream_key(*parts))


def generator(seed: int, *parts: object) -> np.random.Generator:
    """A NumPy Generator for one stream (used outside kernels, e.g. for initial placement)."""
    return np.random.default_rng(seed_sequence(seed, *parts))


def kernel_states(seed: int, *parts: object, n_runs: int) -> np.ndarray:
    """xoshiro256** states, one row of four uint64 per run, for run = 0 .. n_runs-1."""
    states = np.empty((n_runs, 4), dtype=np.uint64)
    for run in range(n_runs):
        words = seed_sequence(seed, *parts, run).generate_state(4, dtype=np.uint64)
        if not words.any():
            words[0] = 1
        states[run] = words
    return states


@nb.njit(inline="always")
def _rotl(x, k):
    return (x << _U64(k)) | (x >> _U64(64 - k))


@nb.njit(inline="always")
def xoshiro_step(s0, s1, s2, s3):
    """One xoshiro256** step on a state held in four uint64 scalars s0..s3: (output, s0, s1, s2,
    s3), the 64-bit output and the new state.

    Kernels that draw in a loop keep the state in these scalars (registers) and call this,
    instead of :func:`next_u64` on a state array whose loads and stores each draw then waits
    for; they read the array once before the loop and write it back after it."""
    result = _rotl(s1 * _U64(5), 7) * _U64(9)
    t = s1 << _U64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    return result, s0, s1, s2, s3


@nb.njit(inline="always")
def next_u64(s):
    """Next 64-bit output of xoshiro256** with state ``s`` (uint64[4], updated in place)."""
    result, s[0], s[1], s[2], s[3] = xoshiro_step(s[0], s[1], s[2], s[3])
    return result


@nb.njit(inline="always")
def _uniform_of(u):
    """Uniform double in (0, 1) from 64 random bits (the high 53)."""
    return (float(u >> _U64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@nb.njit
def uniform(s):
    """Uniform double in the open interval (0, 1)."""
    return _uniform_of(next_u64(s))


def _ziggurat_tables(layers: int = 128, value_bits: int = 24):
    """Marsaglia & Tsang (2000) tables for 128 layers of the standard normal density, for
    signed values of ``value_bits`` magnitude bits (their 32-bit generator: 31)."""
    m1 = float(2**value_bits)
    dn = 3.442619855899
    tn = dn
    vn = 9.91256303526217e-3
    kn = np.zeros(layers, dtype=np.int64)
    wn = np.zeros(layers)
    fn = np.zeros(layers)
    q = vn / np.exp(-0.5 * dn * dn)
    kn[0] = int((dn / q) * m1)
    kn[1] = 0
    wn[0] = q / m1
    wn[layers - 1] = dn / m1
    fn[0] = 1.0
    fn[layers - 1] = np.exp(-0.5 * dn * dn)
    for i in range(layers - 2, 0, -1):
        dn = np.sqrt(-2.0 * np.log(vn / dn + np.exp(-0.5 * dn * dn)))
        kn[i + 1] = int((dn / tn) * m1)
        tn = dn
        fn[i] = np.exp(-0.5 * dn * dn)
        wn[i] = dn / m1
    return kn, wn, fn


_KN, _WN, _FN = _ziggurat_tables()
_R_TAIL = 3.442620
_LOW32 = np.uint64(0xFFFFFFFF)


@nb.njit(inline="always")
def _half(w):
    """Layer (bits 0-6) and signed 25-bit value (bits 7-31) of the 32 random bits in the low
    half of w: layer and value on separate bits, unlike Marsaglia & Tsang's RNOR, whose layer
    bits are also the value's lowest."""
    w32 = np.uint32(w & _LOW32)
    return np.int64(w32 & np.uint32(127)), np.int64(np.int32(w32)) >> np.int64(7)


@nb.njit(inline="never")
def _beyond(iz, hz, s0, s1, s2, s3):
    """The rest of a ziggurat draw whose candidate (layer iz, value hz) fell outside its
    layer's rectangle: the tail (layer 0) or the wedge test, then new candidates (the low half
    of a new 64-bit draw) until one is accepted. Out of line, so that the loop around the
    common case (97.2 % of the candidates: 128 layers, layer 1 without a rectangle) stays
    small."""
    while True:
        x = hz * _WN[iz]
        if iz == 0:
            while True:
                u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
                xt = -np.log(_uniform_of(u)) / _R_TAIL
                u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
                y = -np.log(_uniform_of(u))
                if y + y >= xt * xt:
                    break
            return (_R_TAIL + xt if hz > 0 else -_R_TAIL - xt), s0, s1, s2, s3
        u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
        if _FN[iz] + _uniform_of(u) * (_FN[iz - 1] - _FN[iz]) < np.exp(-0.5 * x * x):
            return x, s0, s1, s2, s3
        u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
        iz, hz = _half(u)
        if abs(hz) < _KN[iz]:
            return hz * _WN[iz], s0, s1, s2, s3


@nb.njit(inline="always")
def _pair_of(s0, s1, s2, s3):
    """Two independent standard normal draws from one 64-bit draw, on a state held in scalars:
    (first, second, new state). The low and the high 32 bits each make one ziggurat candidate
    (:func:`_half`): values are multiples of 2^-24 of their layer's width (at most 2.2e-7), the
    resolution of the classic 32-bit ziggurat, at half the generator steps of one draw per
    normal (1.87 against 2.15 ns per normal, filling 3,600 at a time).
    Rejected candidates go on with further draws, the first one's first."""
    u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
    iz, hz = _half(u)
    jz, gz = _half(u >> _U64(32))
    if (abs(hz) < _KN[iz]) & (abs(gz) < _KN[jz]):
        return hz * _WN[iz], gz * _WN[jz], s0, s1, s2, s3
    return _pair_beyond(iz, hz, jz, gz, s0, s1, s2, s3)


@nb.njit(inline="never")
def _pair_beyond(iz, hz, jz, gz, s0, s1, s2, s3):
    """:func:`_pair_of` when one of its candidates or both fell outside their rectangle (5.4 %
    of the pairs): :func:`_beyond` for each such, the first one's first; out of line."""
    a = hz * _WN[iz]
    b = gz * _WN[jz]
    if abs(hz) >= _KN[iz]:
        a, s0, s1, s2, s3 = _beyond(iz, hz, s0, s1, s2, s3)
    if abs(gz) >= _KN[jz]:
        b, s0, s1, s2, s3 = _beyond(jz, gz, s0, s1, s2, s3)
    return a, b, s0, s1, s2, s3


@nb.njit(inline="always")
def normal_pair(s):
    """Two standard normal draws (:func:`_pair_of`) with state ``s`` (uint64[4], updated in
    place): the range and bearing errors of one sensor reading."""
    a, b, s[0], s[1], s[2], s[3] = _pair_of(s[0], s[1], s[2], s[3])
    return a, b


@nb.njit
def fill_normal_pairs(s, out):
    """Fill ``out`` (of even size) with standard normal draws, the same as out.size / 2 calls
    of :func:`normal_pair`, with the state kept in registers for the whole loop (stores to
    ``out`` cannot force it back to memory)."""
    if out.size % 2:
        raise ValueError("fill_normal_pairs needs an even number of draws")
    s0, s1, s2, s3 = s[0], s[1], s[2], s[3]
    for r in range(out.size // 2):
        out[2 * r], out[2 * r + 1], s0, s1, s2, s3 = _pair_of(s0, s1, s2, s3)
    s[0], s[1], s[2], s[3] = s0, s1, s2, s3
