"""Kochanek–Bartels (TCB) key tracks, evaluated the way 3D Studio's keyframer does, so
converted .3DS animations match the VUE files 3D Studio wrote. The formulas (time-adjusted
tangents, natural ends, ease, squad for rotations) are in docs/convert.md, "The keyframer's
spline"."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from demokit import quaternion

ArrayLike = float | np.ndarray | list


def _per_key(x: ArrayLike, n: int) -> np.ndarray:
    """A per-key parameter: a scalar for all keys or one value per key."""
    a = np.asarray(x, dtype=np.float64)
    return np.broadcast_to(a, (n,)).copy() if a.ndim == 0 else a.reshape(n)


def tcb_factors(
    times: np.ndarray, i: int, tension: float, continuity: float, bias: float, closed: bool = False
) -> tuple[float, float, float, float]:
    """The weights (ksm, ksp, kdm, kdp) of key ``i`` in 3D Studio's tangent formula.

    incoming = ksm·(p[i]-p[i-1]) + ksp·(p[i+1]-p[i]);
    outgoing = kdm·(p[i]-p[i-1]) + kdp·(p[i+1]-p[i]).
    Valid for keys with both neighbours (interior keys, or any key when ``closed``).
    """
    n = len(times)
    if closed:
        span = times[-1] - times[0]
        prev_t = times[i - 1] if i > 0 else times[-2] - span
        next_t = times[i + 1] if i < n - 1 else times[1] + span
    else:
        prev_t, next_t = times[i - 1], times[i + 1]
    half = 0.5 * (next_t - prev_t)
    fp = (times[i] - prev_t) / half if half > 0 else 1.0
    fn = (next_t - times[i]) / half if half > 0 else 1.0
    c = abs(continuity)
    fp = fp + c - c * fp
    fn = fn + c - c * fn
    tm = 0.5 * (1.0 - tension)
    cm, cp = 1.0 - continuity, 1.0 + continuity
    bm, bp = 1.0 - bias, 1.0 + bias
    return tm * cm * bp * fp, tm * cp * bm * fp, tm * cp * bp * fn, tm * cm * bm * fn


def tcb_tangents(
    times: ArrayLike,
    values: ArrayLike,
    tension: ArrayLike = 0.0,
    continuity: ArrayLike = 0.0,
    bias: ArrayLike = 0.0,
    closed: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Incoming and outgoing tangents of every key, shaped like ``values``.

    ``times`` (n,) strictly increasing; ``values`` (n,) scalars or (n, d) vectors;
    ``tension``, ``continuity``, ``bias`` a scalar or one per key. ``closed`` makes a
    looping track (the last key equals the first; key 0's neighbours wrap around).
    """
    t = np.asarray(times, dtype=np.float64)
    p = np.asarray(values, dtype=np.float64)
    n = len(t)
    tin, tout = np.zeros_like(p), np.zeros_like(p)
    if n < 2:
        return tin, tout
    ten, con, bia = (_per_key(x, n) for x in (tension, continuity, bias))
    inner = range(n) if closed and n > 2 else range(1, n - 1)
    for i in inner:
        dm = p[i] - p[i - 1] if i > 0 else p[-1] - p[-2]
        dp = p[i + 1] - p[i] if i < n - 1 else p[1] - p[0]
        ksm, ksp, kdm, kdp = tcb_factors(t, i, ten[i], con[i], bia[i], closed)
        tin[i] = ksm * dm + ksp * dp
        tout[i] = kdm * dm + kdp * dp
    if closed and n > 2:
        return tin, tout
    if n == 2:
        d = p[1] - p[0]
        tin[0] = tout[0] = (1.0 - ten[0]) * d
        tin[1] = tout[1] = (1.0 - ten[1]) * d
        return tin, tout
    tin[0] = tout[0] = (1.0 - ten[0]) * (3.0 * (p[1] - p[0]) - tin[1]) / 2.0
    tin[-1] = tout[-1] = (1.0 - ten[-1]) * (3.0 * (p[-1] - p[-2]) - tout[-2]) / 2.0
    return tin, tout


def ease(u: float, ease_from: float, ease_to: float) -> float:
    """3D Studio's ease: remap segment parameter ``u`` (0..1) with parabolic ramps.

    ``ease_from`` (of the segment's first key) and ``ease_to`` (of its last key) are the
    fractions of the segment spent accelerating and decelerating; together at most 1
    (larger sums are scaled down). Zero for both leaves ``u`` unchanged.
    """
    a, b = ease_from, ease_to
    s = a + b
    if s <= 0.0:
        return u
    if s > 1.0:
        a, b = a / s, b / s
    k = 1.0 / (2.0 - a - b)
    if u < a:
        return k / a * u * u
    if u < 1.0 - b or b <= 0.0:
        return k * (2.0 * u - a)
    w = 1.0 - u
    return 1.0 - k / b * w * w


def hermite(p0, p1, m0, m1, u: float):
    """The cubic Hermite segment from p0 (tangent m0) to p1 (tangent m1) at ``u``."""
    u2, u3 = u * u, u * u * u
    return (2 * u3 - 3 * u2 + 1) * p0 + (3 * u2 - 2 * u3) * p1 + (u3 - 2 * u2 + u) * m0 + (u3 - u2) * m1


def locate(times: np.ndarray, t: float, wrap: bool = False) -> tuple[int, float]:
    """The segment index ``i`` (keys i, i+1) and parameter ``u`` for time ``t``.

    Before the first key: (0, 0.0); after the last: (n-2, 1.0), unless ``wrap`` folds
    ``t`` into the key range (repeating tracks).
    """
    n = len(times)
    t0, t1 = times[0], times[-1]
    if wrap and t1 > t0:
        t = t0 + math.fmod(t - t0, t1 - t0)
        if t < t0:
            t += t1 - t0
    if t <= t0:
        return 0, 0.0
    if t >= t1:
        return n - 2, 1.0
    i = int(np.searchsorted(times, t, side="right")) - 1
    return i, (t - times[i]) / (times[i + 1] - times[i])


def evaluate(
    times: ArrayLike,
    values: ArrayLike,
    tangents_in: np.ndarray,
    tangents_out: np.ndarray,
    t: float,
    ease_to: ArrayLike | None = None,
    ease_from: ArrayLike | None = None,
    wrap: bool = False,
):
    """The track value at time ``t`` (a float for scalar tracks, else an array).

    Segment i uses ``tangents_out[i]`` and ``tangents_in[i+1]``; the segment parameter is
    eased with ``ease_from[i]`` and ``ease_to[i+1]`` when given. Outside the keys the
    value holds at the first/last key (or wraps when ``wrap``).
    """
    tk = np.asarray(times, dtype=np.float64)
    p = np.asarray(values, dtype=np.float64)
    if len(tk) == 0:
        raise ValueError("a track needs at least one key")
    if len(tk) == 1:
        return p[0].copy() if p.ndim > 1 else float(p[0])
    i, u = locate(tk, t, wrap)
    if ease_to is not None or ease_from is not None:
        n = len(tk)
        ef = _per_key(0.0 if ease_from is None else ease_from, n)
        et = _per_key(0.0 if ease_to is None else ease_to, n)
        u = ease(u, ef[i], et[i + 1])
    v = hermite(p[i], p[i + 1], tangents_out[i], tangents_in[i + 1], u)
    return v if p.ndim > 1 else float(v)


@dataclass(frozen=True)
class Tcb:
    """A key's Kochanek–Bartels shape: tension, continuity and bias in -1..1 (all zero is
    Catmull-Rom), ease to and ease from in 0..1 (3D Studio's meaning). Every kind of key
    (script tracks, TCB tracks, keys read from a .3DS) carries one."""

    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0
    ease_to: float = 0.0
    ease_from: float = 0.0

    FIELDS: ClassVar[tuple[str, ...]] = ("tension", "continuity", "bias", "ease_to", "ease_from")


@dataclass
class TcbKey:
    """One key of a :class:`TcbTrack` or :class:`RotationTrack`: time, value (a float or a
    vector) and its shape."""

    time: float
    value: float | np.ndarray
    shape: Tcb = Tcb()


class TcbTrack:
    """A scalar or vector track: ``track(t)`` evaluates it (tangents computed once)."""

    def __init__(self, keys: list[TcbKey], closed: bool = False, wrap: bool = False):
        if not keys:
            raise ValueError("a track needs at least one key")
        self.keys = sorted(keys, key=lambda k: k.time)
        self.times = np.array([k.time for k in self.keys], dtype=np.float64)
        self.values = np.array([np.asarray(k.value, dtype=np.float64) for k in self.keys])
        self.ease_to = np.array([k.shape.ease_to for k in self.keys])
        self.ease_from = np.array([k.shape.ease_from for k in self.keys])
        self.wrap = wrap or closed
        self.tangents_in, self.tangents_out = tcb_tangents(
            self.times,
            self.values,
            [k.shape.tension for k in self.keys],
            [k.shape.continuity for k in self.keys],
            [k.shape.bias for k in self.keys],
            closed=closed,
        )

    def __call__(self, t: float):
        return evaluate(
            self.times,
            self.values,
            self.tangents_in,
            self.tangents_out,
            t,
            self.ease_to,
            self.ease_from,
            self.wrap,
        )


def compose_relative(angles: ArrayLike, axes: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Absolute key rotations from keys relative to the previous key.

    Key i rotates by ``angles[i]`` (radians, right-handed) about ``axes[i]`` (world
    frame) after key i-1's rotation: ``q[i] = r[i]·q[i-1]``. Also returns ``d`` (n, 3),
    ``d[i] = log(q[i-1]⁻¹·q[i])`` taken from the stored angle itself, so that keys of 180°
    or more keep their spin (``d[0]`` is zero).
    """
    ang = np.asarray(angles, dtype=np.float64)
    ax = np.asarray(axes, dtype=np.float64).reshape(-1, 3)
    q = np.zeros((len(ang), 4))
    d = np.zeros((len(ang), 3))
    prev = np.array([1.0, 0.0, 0.0, 0.0])
    for i, (a, axis) in enumerate(zip(ang, ax, strict=True)):
        r = quaternion.from_axis_angle(axis, a)
        n = float(np.linalg.norm(axis))
        if i > 0 and n > 1e-12:
            d[i] = 0.5 * a * quaternion.rotate(quaternion.conj(prev), axis / n)
        prev = quaternion.mul(r, prev)
        q[i] = prev
    return q, d


class RotationTrack:
    """A TCB rotation track; ``track(t)`` is the unit quaternion at time ``t``.

    ``angles``/``axes`` are relative keys (see :func:`compose_relative`). Control points
    for squad follow 3D Studio: with ``qm = log(q[i-1]⁻¹ q[i])`` and
    ``qp = log(q[i]⁻¹ q[i+1])``, the TCB tangents ``ts = ksm·qm + ksp·qp`` and
    ``td = kdm·qm + kdp·qp`` give ``a[i] = q[i]·exp((td - qp)/2)`` (leaving key i) and
    ``b[i] = q[i]·exp((qm - ts)/2)`` (arriving at key i). End keys use qm = qp.
    """

    def __init__(self, keys: list[TcbKey], axes: ArrayLike, wrap: bool = False):
        if not keys:
            raise ValueError("a track needs at least one key")
        self.times = np.array([k.time for k in keys], dtype=np.float64)
        self.quats, self.logs = compose_relative([float(k.value) for k in keys], axes)
        self.ease_to = np.array([k.shape.ease_to for k in keys])
        self.ease_from = np.array([k.shape.ease_from for k in keys])
        self.wrap = wrap
        n = len(keys)
        self.out_ctrl = self.quats.copy()
        self.in_ctrl = self.quats.copy()
        self.out_log = np.zeros((n, 3))
        self.in_log = np.zeros((n, 3))
        for i in range(n if n > 1 else 0):
            qm = self.logs[i] if i > 0 else self.logs[1]
            qp = self.logs[i + 1] if i < n - 1 else self.logs[i]
            k = keys[i]
            if 0 < i < n - 1:
                ksm, ksp, kdm, kdp = tcb_factors(self.times, i, k.shape.tension, k.shape.continuity, k.shape.bias)
            else:
                ksm, ksp, kdm, kdp = tcb_factors(
                    np.array([0.0, 1.0, 2.0]), 1, k.shape.tension, k.shape.continuity, k.shape.bias
                )
            self.out_log[i] = 0.5 * (kdm * qm + kdp * qp - qp)
            self.in_log[i] = 0.5 * (qm - ksm * qm - ksp * qp)
            self.out_ctrl[i] = quaternion.mul(self.quats[i], quaternion.exp(self.out_log[i]))
            self.in_ctrl[i] = quaternion.mul(self.quats[i], quaternion.exp(self.in_log[i]))

    def __call__(self, t: float) -> np.ndarray:
        if len(self.times) == 1:
            return self.quats[0].copy()
        i, u = locate(self.times, t, self.wrap)
        u = ease(u, self.ease_from[i], self.ease_to[i + 1])
        q0, d = self.quats[i], self.logs[i + 1]
        # squad: quaternion.slerp(quaternion.slerp(q0, q1, u), quaternion.slerp(a0, b1, u), 2u(1-u)), with each inner
        # slerp following the stored spin rather than the short way round.
        path = quaternion.mul(q0, quaternion.exp(u * d))
        a0 = self.out_ctrl[i]
        ctrl_log = quaternion.log(
            quaternion.mul(
                quaternion.mul(quaternion.exp(-self.out_log[i]), quaternion.exp(d)), quaternion.exp(self.in_log[i + 1])
            ),
            near=d - self.out_log[i] + self.in_log[i + 1],
        )
        ctrl = quaternion.mul(a0, quaternion.exp(u * ctrl_log))
        return quaternion.slerp(path, ctrl, 2.0 * u * (1.0 - u))
