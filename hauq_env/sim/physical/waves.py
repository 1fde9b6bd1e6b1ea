"""Irregular waves: a JONSWAP sea sampled into Airy components (physical mode).

Spectrum (IEC TS 62600-2, as in MHKiT), frequency ``f`` [Hz]::

    S_PM(f) = (5/16) Hs^2 Tp^-4 f^-5 exp(-1.25 (Tp f)^-4)
    S_J(f)  = (1 - 0.287 ln gamma) S_PM(f) gamma^exp(-(f - fp)^2 / (2 sigma^2 fp^2))
    sigma   = 0.07 below fp, 0.09 above;   S(omega) = S(f) / (2 pi)

sampled into ``N`` components with frequencies jittered inside equal bins over
``[0.5, 3] omega_p``, amplitudes ``a_i = sqrt(2 S(omega_i) d_omega)``, phases
uniform and headings ``beta_0 +- spread``. Kinematics are linear (Airy) with
Wheeler-type stretching ``z' = min(z - eta, 0)``::

    eta = sum a cos(theta),  theta = k (x cos b + y sin b) - omega t + phi
    u_h = sum a omega e^{k z'} cos(theta),    w = sum a omega e^{k z'} sin(theta)
    du_h/dt = sum a omega^2 e^{k z'} sin(theta),   dw/dt = -sum a omega^2 e^{k z'} cos(theta)

Drawing the components uses the caller's generator (the env's ``np_random``).
The dynamics evaluate the hull's strips with :func:`wave_line_start`,
:func:`wave_line_point_into` and :func:`wave_line_advance` (phases advanced by a
rotation along the hull) and single points (bays, rotors) with
:func:`wave_elevation_at`; :func:`wave_point_into` is the direct per-point form
they are tested against.

**Linearised waves.** Over one control step (10 ms) the sea barely changes at a point
that moves a few centimetres, so the RK4 stages need not sum every component again.
:func:`wave_line_expansion_into` and :func:`elevation_expansion_into` record, at a
point and time, the values and their first derivatives in ``x``, ``y``, the stretched
depth ``z'`` and ``t`` (a first-order Taylor expansion, ``EXPANSION_COLUMNS`` /
``ELEVATION_COLUMNS`` numbers); :func:`wave_expanded_into` and
:func:`expanded_elevation` evaluate it at a nearby point and time. The stretching
``z' = min(z - eta, 0)`` is applied to the expanded ``eta``, so a strip crossing the
surface is treated as in the full evaluation. The error is second order in the
step's motion (``docs/physical-mode.md`` gives the closed-loop figures).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS

__all__ = [
    "MAX_COMPONENTS",
    "WAVE_COLUMNS",
    "jonswap_spectrum",
    "iec_gamma",
    "wavenumber",
    "sample_components",
    "wave_point_into",
    "wave_elevation_at",
    "wave_line_start",
    "wave_line_point_into",
    "wave_line_advance",
    "wave_elevation",
    "EXPANSION_COLUMNS",
    "ELEVATION_COLUMNS",
    "wave_line_expansion_into",
    "wave_expanded_into",
    "elevation_expansion_into",
    "expanded_elevation",
]

#: Upper limit of the number of components per sea.
MAX_COMPONENTS = 64
#: Per-component columns in the parameter vector: amplitude [m], omega [rad/s],
#: wavenumber [1/m], cos(heading), sin(heading), phase [rad].
WAVE_COLUMNS = 6
_BAND = (0.5, 3.0)
#: Numbers in a linearised record of the full kinematics: the expansion point (t, x, y),
#: eta and its x, y, t derivatives, the stretched depth z' there, then for each of the
#: six velocity and acceleration components its value and x, y, z', t derivatives.
EXPANSION_COLUMNS = 38
#: Numbers in a linearised record of the elevation alone: (t, x, y), eta, its x, y, t
#: derivatives.
ELEVATION_COLUMNS = 7
_E_ETA, _E_ZS, _E_KIN = 3, 7, 8


def iec_gamma(hs: float, tp: float) -> float:
    """Peak enhancement factor of IEC TS 62600-2 from ``Tp / sqrt(Hs)``.

    5 below 3.6, ``exp(5.75 - 1.15 Tp/sqrt(Hs))`` up to 5, then 1 (Pierson-Moskowitz).
    """
    ratio = tp / math.sqrt(hs)
    if ratio <= 3.6:
        return 5.0
    if ratio < 5.0:
        return math.exp(5.75 - 1.15 * ratio)
    return 1.0


def jonswap_spectrum(f: np.ndarray, hs: float, tp: float, gamma: float) -> np.ndarray:
    """JONSWAP variance density ``S(f)`` [m^2/Hz] at frequencies ``f`` [Hz] (> 0)."""
    f = np.asarray(f, dtype=float)
    fp = 1.0 / tp
    s_pm = (5.0 / 16.0) * hs**2 * tp**-4 * f**-5 * np.exp(-1.25 * (tp * f) ** -4)
    sigma = np.where(f <= fp, 0.07, 0.09)
    peak = gamma ** np.exp(-((f - fp) ** 2) / (2.0 * sigma**2 * fp**2))
    return (1.0 - 0.287 * math.log(gamma)) * s_pm * peak


def wavenumber(omega: np.ndarray, gravity: float, depth: float) -> np.ndarray:
    """Wavenumber [1/m] of the dispersion relation ``omega^2 = g k tanh(k d)``.

    Deep water (``k d >= pi``, or ``depth = inf``): ``k = omega^2 / g``; otherwise
    Newton iterations from the deep-water value.
    """
    omega = np.asarray(omega, dtype=float)
    k = omega**2 / gravity
    if math.isinf(depth):
        return k
    shallow = k * depth < math.pi
    ks = np.where(shallow, np.maximum(k, omega / math.sqrt(gravity * depth)), k)
    for _ in range(50):
        th = np.tanh(ks * depth)
        f = gravity * ks * th - omega**2
        df = gravity * th + gravity * ks * depth * (1.0 - th**2)
        ks = ks - f / df
    return np.where(shallow, ks, k)


def sample_components(
    rng: np.random.Generator,
    hs: float,
    tp: float,
    n_components: int,
    heading: float,
    spread: float,
    gamma: float | None = None,
    gravity: float = 9.81,
    depth: float = math.inf,
) -> np.ndarray:
    """Draw the components of one sea.

    Args:
        rng: the env's generator.
        hs: significant wave height [m] (0: calm, all amplitudes 0).
        tp: peak period [s].
        n_components: ``N`` (at most ``MAX_COMPONENTS``).
        heading: mean direction the waves travel to, from +x [rad].
        spread: half-width of the uniform heading spread [rad].
        gamma: peak enhancement; ``None`` uses :func:`iec_gamma`.
        gravity: [m/s^2]. depth: water depth [m].

    Returns:
        ``(n_components, WAVE_COLUMNS)``: amplitude, omega, k, cos and sin of the
        heading, phase. Draw order: frequency jitter, phases, headings.
    """
    if n_components > MAX_COMPONENTS:
        raise ValueError(f"n_components={n_components} exceeds MAX_COMPONENTS={MAX_COMPONENTS}")
    wp = 2.0 * math.pi / tp
    edges = np.linspace(_BAND[0] * wp, _BAND[1] * wp, n_components + 1)
    d_omega = np.diff(edges)
    omega = edges[:-1] + d_omega * rng.uniform(0.0, 1.0, n_components)
    phase = rng.uniform(0.0, 2.0 * math.pi, n_components)
    beta = heading + rng.uniform(-spread, spread, n_components)
    out = np.zeros((n_components, WAVE_COLUMNS))
    if hs > 0.0:
        g = iec_gamma(hs, tp) if gamma is None else gamma
        s_omega = jonswap_spectrum(omega / (2.0 * math.pi), hs, tp, g) / (2.0 * math.pi)
        out[:, 0] = np.sqrt(2.0 * s_omega * d_omega)
    out[:, 1] = omega
    out[:, 2] = wavenumber(omega, gravity, depth)
    out[:, 3], out[:, 4] = np.cos(beta), np.sin(beta)
    out[:, 5] = phase
    return out


@njit(**INLINE_OPTIONS)
def wave_elevation_at(th: np.ndarray, off: int, n: int, t: float, px: float, py: float
                      ) -> float:
    """Surface elevation ``eta`` [m] at ``(px, py)`` and time ``t``; components in
    ``th[off:off + n * WAVE_COLUMNS]``."""
    eta = 0.0
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        a = th[c]
        if a == 0.0:
            continue
        arg = th[c + 2] * (px * th[c + 3] + py * th[c + 4]) - th[c + 1] * t + th[c + 5]
        eta += a * math.cos(arg)
    return eta


@njit(**INLINE_OPTIONS)
def _add_component_kinematics(th: np.ndarray, c: int, zs: float, cs: float, sn: float,
                              out: np.ndarray, o: int) -> None:
    """Add component ``c``'s orbital velocity and acceleration at stretched depth ``zs``
    (``cs, sn``: cosine and sine of its phase) to ``out[o + 1:o + 7]``."""
    a, w, kk = th[c], th[c + 1], th[c + 2]
    decay = a * w * math.exp(kk * zs)
    uh, duh = decay * cs, decay * w * sn
    out[o + 1] += uh * th[c + 3]
    out[o + 2] += uh * th[c + 4]
    out[o + 3] += decay * sn
    out[o + 4] += duh * th[c + 3]
    out[o + 5] += duh * th[c + 4]
    out[o + 6] -= decay * w * cs


@njit(**INLINE_OPTIONS)
def wave_point_into(th: np.ndarray, off: int, n: int, t: float, px: float, py: float,
                    pz: float, out: np.ndarray) -> None:
    """Elevation, orbital velocity and acceleration at a world point.

    Writes ``out[0] = eta`` [m], ``out[1:4]`` = water velocity (world) [m/s],
    ``out[4:7]`` = water acceleration (world) [m/s^2].
    """
    eta = wave_elevation_at(th, off, n, t, px, py)
    zs = min(pz - eta, 0.0)
    out[0] = eta
    for k in range(1, 7):
        out[k] = 0.0
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        a = th[c]
        if a == 0.0:
            continue
        arg = th[c + 2] * (px * th[c + 3] + py * th[c + 4]) - th[c + 1] * t + th[c + 5]
        _add_component_kinematics(th, c, zs, math.cos(arg), math.sin(arg), out, 0)


@njit(**INLINE_OPTIONS)
def wave_line_start(th: np.ndarray, off: int, n: int, t: float, px: float, py: float,
                    ux: float, uy: float, step: float, cs: np.ndarray) -> None:
    """Phases along a line of equally spaced points ``(px, py) + j step (ux, uy)``.

    Writes ``cos, sin`` of each component's phase at point 0 into ``cs[0:2n]`` and of its
    increment per point into ``cs[2n:4n]``; :func:`wave_line_point_into` then evaluates
    a point and :func:`wave_line_advance` moves to the next one by a rotation, so the hull's
    strips cost one exponential per component instead of four transcendentals.
    """
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        k = th[c + 2]
        arg = k * (px * th[c + 3] + py * th[c + 4]) - th[c + 1] * t + th[c + 5]
        darg = k * step * (ux * th[c + 3] + uy * th[c + 4])
        cs[2 * i], cs[2 * i + 1] = math.cos(arg), math.sin(arg)
        cs[2 * n + 2 * i], cs[2 * n + 2 * i + 1] = math.cos(darg), math.sin(darg)


@njit(**INLINE_OPTIONS)
def wave_line_point_into(th: np.ndarray, off: int, n: int, pz: float, cs: np.ndarray,
                         out: np.ndarray, o: int = 0) -> None:
    """:func:`wave_point_into` at the line's current point (height ``pz``) from ``cs``,
    into ``out[o:o + 7]``."""
    eta = 0.0
    for i in range(n):
        eta += th[off + WAVE_COLUMNS * i] * cs[2 * i]
    zs = min(pz - eta, 0.0)
    out[o] = eta
    for k in range(o + 1, o + 7):
        out[k] = 0.0
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        a = th[c]
        if a == 0.0:
            continue
        _add_component_kinematics(th, c, zs, cs[2 * i], cs[2 * i + 1], out, o)


@njit(**INLINE_OPTIONS)
def wave_line_advance(n: int, cs: np.ndarray) -> None:
    """Rotate every component's phase by its per-point increment."""
    for i in range(n):
        c, s = cs[2 * i], cs[2 * i + 1]
        dc, ds = cs[2 * n + 2 * i], cs[2 * n + 2 * i + 1]
        cs[2 * i], cs[2 * i + 1] = c * dc - s * ds, s * dc + c * ds


# Not inlined (unlike the per-stage helpers): it runs once per control step, and copies of
# it inside the derivative slowed the calm-water path.
@njit(**JIT_OPTIONS)
def wave_line_expansion_into(th: np.ndarray, off: int, n: int, t: float, px: float,
                             py: float, pz: float, cs: np.ndarray, out: np.ndarray, o: int
                             ) -> None:
    """Record the linearised kinematics at the line's current point ``(px, py, pz)``.

    ``cs`` holds the components' phases there (:func:`wave_line_start`,
    :func:`wave_line_advance`). Writes ``EXPANSION_COLUMNS`` numbers into
    ``out[o:]`` (an offset rather than a slice: the hot loops create no array views); the
    values are summed in the order of :func:`wave_line_point_into`, so evaluating the
    record at its own point gives the same numbers.
    """
    eta = eta_x = eta_y = eta_t = 0.0
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        a, sn = th[c], cs[2 * i + 1]
        eta += a * cs[2 * i]
        eta_x -= a * th[c + 2] * th[c + 3] * sn
        eta_y -= a * th[c + 2] * th[c + 4] * sn
        eta_t += a * th[c + 1] * sn
    zs = min(pz - eta, 0.0)
    out[o], out[o + 1], out[o + 2] = t, px, py
    out[o + _E_ETA], out[o + _E_ETA + 1] = eta, eta_x
    out[o + _E_ETA + 2], out[o + _E_ETA + 3] = eta_y, eta_t
    out[o + _E_ZS] = zs
    for k in range(o + _E_KIN, o + EXPANSION_COLUMNS):
        out[k] = 0.0
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        a = th[c]
        if a == 0.0:
            continue
        w, kk, cb, sb = th[c + 1], th[c + 2], th[c + 3], th[c + 4]
        decay = a * w * math.exp(kk * zs)
        cc, ss = decay * cs[2 * i], decay * cs[2 * i + 1]  # C = D cos, S = D sin
        # (value, d/dx, d/dy, d/dz', d/dt) of u_x, u_y, w, a_x, a_y, a_z
        _add5(out, o + _E_KIN, cc * cb, -kk * cb * cb * ss, -kk * cb * sb * ss, kk * cb * cc,
              w * cb * ss)
        _add5(out, o + _E_KIN + 5, cc * sb, -kk * sb * cb * ss, -kk * sb * sb * ss, kk * sb * cc,
              w * sb * ss)
        _add5(out, o + _E_KIN + 10, ss, kk * cb * cc, kk * sb * cc, kk * ss, -w * cc)
        duh = decay * w * cs[2 * i + 1]  # (the values as _add_component_kinematics forms them)
        _add5(out, o + _E_KIN + 15, duh * cb, w * kk * cb * cb * cc, w * kk * cb * sb * cc,
              w * kk * cb * ss, -w * w * cb * cc)
        _add5(out, o + _E_KIN + 20, duh * sb, w * kk * sb * cb * cc, w * kk * sb * sb * cc,
              w * kk * sb * ss, -w * w * sb * cc)
        _add5(out, o + _E_KIN + 25, -(decay * w * cs[2 * i]), w * kk * cb * ss, w * kk * sb * ss,
              -w * kk * cc, -w * w * ss)


@njit(**INLINE_OPTIONS)
def _add5(out: np.ndarray, c: int, v: float, vx: float, vy: float, vz: float, vt: float
          ) -> None:
    out[c] += v
    out[c + 1] += vx
    out[c + 2] += vy
    out[c + 3] += vz
    out[c + 4] += vt


@njit(**INLINE_OPTIONS)
def wave_expanded_into(e: np.ndarray, eo: int, t: float, px: float, py: float, pz: float,
                       out: np.ndarray, o: int) -> None:
    """:func:`wave_point_into` into ``out[o:o + 7]`` from the record at ``e[eo:]`` of
    :func:`wave_line_expansion_into` (linear in the offsets from its point and time)."""
    dt, dx, dy = t - e[eo], px - e[eo + 1], py - e[eo + 2]
    c = eo + _E_ETA
    eta = e[c] + e[c + 1] * dx + e[c + 2] * dy + e[c + 3] * dt
    dz = min(pz - eta, 0.0) - e[eo + _E_ZS]
    out[o] = eta
    for q in range(6):
        c = eo + _E_KIN + 5 * q
        out[o + 1 + q] = e[c] + e[c + 1] * dx + e[c + 2] * dy + e[c + 3] * dz + e[c + 4] * dt


@njit(**JIT_OPTIONS)
def elevation_expansion_into(th: np.ndarray, off: int, n: int, t: float, px: float,
                             py: float, out: np.ndarray, o: int) -> None:
    """Record the linearised elevation at ``(px, py)`` and ``t`` (``ELEVATION_COLUMNS``
    numbers into ``out[o:]``; eta summed as :func:`wave_elevation_at` does)."""
    eta = eta_x = eta_y = eta_t = 0.0
    for i in range(n):
        c = off + WAVE_COLUMNS * i
        a = th[c]
        if a == 0.0:
            continue
        arg = th[c + 2] * (px * th[c + 3] + py * th[c + 4]) - th[c + 1] * t + th[c + 5]
        sn = math.sin(arg)
        eta += a * math.cos(arg)
        eta_x -= a * th[c + 2] * th[c + 3] * sn
        eta_y -= a * th[c + 2] * th[c + 4] * sn
        eta_t += a * th[c + 1] * sn
    out[o], out[o + 1], out[o + 2] = t, px, py
    out[o + 3], out[o + 4], out[o + 5], out[o + 6] = eta, eta_x, eta_y, eta_t


@njit(**INLINE_OPTIONS)
def expanded_elevation(e: np.ndarray, eo: int, t: float, px: float, py: float) -> float:
    """The elevation [m] from the record at ``e[eo:]`` of :func:`elevation_expansion_into`."""
    return (e[eo + 3] + e[eo + 4] * (px - e[eo + 1]) + e[eo + 5] * (py - e[eo + 2])
            + e[eo + 6] * (t - e[eo]))


def wave_elevation(components: np.ndarray, t: np.ndarray | float, x: np.ndarray | float,
                   y: np.ndarray | float = 0.0) -> np.ndarray:
    """Surface elevation [m] of ``components`` (from :func:`sample_components`),
    vectorised over broadcastable ``t, x, y``."""
    t, x, y = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (t, x, y)))
    a, w, k, cb, sb, ph = (components[:, j][:, None] for j in range(WAVE_COLUMNS))
    arg = k * (x.ravel() * cb + y.ravel() * sb) - w * t.ravel() + ph
    return (a * np.cos(arg)).sum(axis=0).reshape(t.shape)
