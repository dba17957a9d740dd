"""Desired sonar paths for the inverse simulation (seed §3.2, §4 and Table 1; issue 12).

A :class:`Maneuver` is a chain of :class:`Segment` s: straights (a duration or a length) and
turns (a radius and a signed angle, with optional clothoid ``entry`` and ``exit`` lengths
over which the curvature changes linearly in arc length). Position, velocity and heading
are continuous at every joint; the curvature jumps unless the transitions are clothoids.
Each segment may end at its own ``depth`` and ``speed``, both linear in arc length along it
(omitted, they carry on); the speed profile's time is integrated exactly (ds/dt = v(s),
v = v0 + a s: t = ln(v/v0)/a).

Frames: NED, x north, y east, z down [m]. The heading psi [rad] is measured from north,
clockwise positive, so a right turn (positive angle) increases psi at the rate V/R.

Maneuvers come from the factories :func:`teardrop` (Table 1), :func:`turn90`,
:func:`turn180` and :func:`lawnmower`, or from a TOML file (:func:`load_maneuver`; the keys
are in docs/maneuvers.md)::

    name = "turn90"
    speed = 10.0            # m/s at the start
    depth = 20.0            # m, sonar depth at the start (optional: the tow-trim depth)
    altitude = 50.0         # m, helicopter
    cable_length = 240.0    # m (optional: the configuration's)
    start = [0.0, 0.0]      # m, (x north, y east) at t = 0
    heading_deg = 0.0       # deg from north at t = 0
    # start_turn_radius = 200.0  # m, start in a steady turn (+ right, - left)

    [[segment]]
    kind = "straight"
    duration = 20.0         # s (or: length [m])
    # speed = 5.0           # m/s at the segment's end (optional: carry on)
    # depth = 25.0          # m at the segment's end (optional: carry on)

    [[segment]]
    kind = "turn"
    radius = 200.0          # m
    angle_deg = 90.0        # deg, positive right, negative left (or: angle [rad])
    # entry = 50.0          # m, clothoid from the previous curvature to 1/radius
    # exit = 50.0           # m, clothoid from 1/radius to 0
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import json
import math
import os
import sys
from abc import ABCMeta, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .errors import ConfigError

__all__ = [
    "Segment",
    "Straight",
    "Turn",
    "Maneuver",
    "teardrop",
    "teardrop_angles",
    "teardrop_clothoid_angles",
    "turn90",
    "turn180",
    "lawnmower",
    "load_maneuver",
    "TABLE1_TURN_ANGLES_DEG",
]

#: Table 1's printed angular travels (turn 1 and 3, turn 2) [deg]. They do not close the
#: teardrop exactly (46.97 - 273.93 + 46.97 = -179.99 deg); :func:`teardrop_angles` gives
#: the closing ones (47.014 and -274.028 deg), which reproduce Table 1's durations.
TABLE1_TURN_ANGLES_DEG = (46.97, -273.93)

#: the largest speed a Maneuver takes [m/s]: not physics (the command line refuses speeds
#: above the configuration's limits.never_exceed_speed), a guard that keeps every
#: sample finite
_MAX_SPEED = 1000.0
_TOP_KEYS = ("name", "speed", "depth", "altitude", "cable_length", "start", "heading_deg",
             "heading", "start_turn_radius", "segment")


# --------------------------------------------------------------------------- validation

def _suggest(key: str, options) -> str:
    close = difflib.get_close_matches(key, list(options), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _number(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ConfigError(f"{key}: expected a number, got {type(v).__name__} {v!r}")
    try:
        x = float(v)
    except OverflowError:  # an integer beyond the float range (TOML allows any length)
        raise ConfigError(f"{key}: must be finite, got an integer beyond the float "
                          "range") from None
    if not math.isfinite(x):
        raise ConfigError(f"{key}: must be finite, got {v!r}")
    return x


def _positive(key: str, v: Any) -> float:
    x = _number(key, v)
    if x <= 0.0:
        raise ConfigError(f"{key}: must be > 0, got {v!r}")
    return x


def _non_negative(key: str, v: Any) -> float:
    x = _number(key, v)
    if x < 0.0:
        raise ConfigError(f"{key}: must be >= 0, got {v!r}")
    return x


# --------------------------------------------------------------------------- profiles

def _profile_time(length: float, v0: float, v1: float) -> float:
    """Time [s] to fly ``length`` [m] with the speed linear in arc length from ``v0`` to
    ``v1`` [m/s]: ds/dt = v(s) = v0 + a s, a = (v1 - v0)/length, so t = ln(v1/v0)/a."""
    if v1 == v0:
        return length / v0
    d = v1 - v0
    return length * math.log1p(d / v0) / d


def _profile_length(duration: float, v0: float, v1: float) -> float:
    """Length [m] flown in ``duration`` [s] with the speed linear in arc length from ``v0``
    to ``v1`` [m/s] (the inverse of :func:`_profile_time`: the logarithmic mean speed)."""
    if v1 == v0:
        return duration * v0
    d = v1 - v0
    return duration * d / math.log1p(d / v0)


def _speed_value(key: str, v: Any) -> float:
    x = _positive(key, v)
    if x > _MAX_SPEED:
        raise ConfigError(f"{key}: must be <= {_MAX_SPEED:g} m/s, got {x:g} (a guard against "
                          "overflow; the command line holds the speed to the helicopter's "
                          "never-exceed speed)")
    return x


def _profile_keys(obj: Any, depth: Any, speed: Any) -> None:
    """Check and set the end-of-segment ``depth`` [m] and ``speed`` [m/s] (None: carry on)."""
    object.__setattr__(obj, "depth", None if depth is None else _non_negative("depth", depth))
    object.__setattr__(obj, "speed", None if speed is None else _speed_value("speed", speed))


def _profile_dict(seg: Segment) -> dict[str, float]:
    return {k: v for k in ("depth", "speed") if (v := getattr(seg, k)) is not None}


# ------------------------------------------------------------------- clothoid quadrature

#: Gauss-Legendre nodes and weights on [-1, 1] for the clothoid's position integral
_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)
#: the largest heading change [rad] over one quadrature panel (12 nodes integrate
#: exp(i psi) to machine precision over it: the error term is ~ 0.5^24 / 24!)
_GL_PANEL = 0.5


def _clothoid_local(u: np.ndarray, k0: float, dk: float) -> tuple[np.ndarray, np.ndarray]:
    """Position (x along the start heading, y to its right) [m] at arc lengths ``u`` [m] on
    a clothoid from the origin with start curvature ``k0`` [1/m] and curvature rate ``dk``
    [1/m^2] (kappa = k0 + dk u, heading k0 u + dk u^2/2): the Fresnel integral
    int_0^u exp(i (k0 w + dk w^2/2)) dw by composite Gauss-Legendre quadrature, each panel
    turning through at most 0.5 rad (exact to rounding; tested against an independent
    quadrature and the clothoid's series)."""
    u = np.asarray(u, dtype=float)
    umax = float(np.max(np.abs(u))) if u.size else 0.0
    turn = abs(k0) * umax + 0.5 * abs(dk) * umax * umax
    m = max(1, math.ceil(turn / _GL_PANEL))
    # panel j of the point u: w in [u j/m, u (j+1)/m]
    frac = (np.arange(m)[:, None] + 0.5 * (_GL_X[None, :] + 1.0)) / m  # (m, n)
    w = u[..., None, None] * frac  # (..., m, n)
    phase = w * (k0 + 0.5 * dk * w)
    scale = 0.5 * u / m
    x = scale * np.einsum("...ij,j->...", np.cos(phase), _GL_W)
    y = scale * np.einsum("...ij,j->...", np.sin(phase), _GL_W)
    return x, y


def _arc_local(u: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """Position (x ahead, y right) [m] at arc lengths ``u`` on a circle (k != 0) or a line
    (k = 0) from the origin with curvature ``k`` [1/m]."""
    if k == 0.0:
        return np.asarray(u, float).copy(), np.zeros_like(u, dtype=float)
    h = k * u
    return np.sin(h) / k, 2.0 * np.sin(0.5 * h) ** 2 / k


# --------------------------------------------------------------------------- segments

class _SegmentMeta(ABCMeta):
    """``Segment(kind, **keys)`` (the single-class API of earlier versions) builds the
    subclass registered for ``kind``; ``Straight(...)``/``Turn(...)`` build themselves."""

    def __call__(cls, *args: Any, **kwargs: Any) -> Any:
        if cls is Segment:
            return _segment_of_kind(*args, **kwargs)
        return super().__call__(*args, **kwargs)


class Segment(metaclass=_SegmentMeta):
    """One piece of a path: the interface.

    Subclasses (:class:`Straight`, :class:`Turn`) register under their ``kind`` (the TOML
    ``kind = "..."``) and give the geometry as a function of the arc length ``s`` [m] from
    the segment's start: :meth:`pose`, :meth:`curvature`; and :attr:`heading_change`,
    :meth:`distance`, :meth:`time`, :meth:`to_dict` and :meth:`from_table` (its TOML keys).
    A new kind of segment is one subclass; nothing else branches on the kind.

    Every segment may end at a ``depth`` [m] and a ``speed`` [m/s] (None: those of the
    segment before carry on); both change linearly in arc length along the segment.
    :attr:`end_curvature` and :meth:`after` tie the curvature to the segment before (a
    clothoid entry starts from it).

    ``Segment.straight(...)``, ``Segment.turn(...)`` and ``Segment(kind, duration=...,
    length=..., radius=..., angle=..., ...)`` build them. Every segment answers
    ``duration``, ``length``, ``radius``, ``angle``, ``entry``, ``exit``, ``depth`` and
    ``speed`` (None where they do not apply or are not given).
    """

    kind: ClassVar[str]
    #: keys of the ``[[segment]]`` table besides ``kind``
    toml_keys: ClassVar[tuple[str, ...]]
    #: keyword arguments of ``Segment(kind, ...)`` that this kind takes
    init_keys: ClassVar[tuple[str, ...]]
    _registry: ClassVar[dict[str, type[Segment]]] = {}

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "kind" in cls.__dict__:
            Segment._registry[cls.kind] = cls

    # -- the interface
    @property
    @abstractmethod
    def heading_change(self) -> float:
        """Heading change over the segment [rad], positive right."""

    @abstractmethod
    def distance(self, speed: float, end_speed: float | None = None) -> float:
        """Path length [m] flown from ``speed`` to ``end_speed`` [m/s] (None: constant)."""

    def time(self, speed: float, end_speed: float | None = None) -> float:
        """Duration [s] from ``speed`` to ``end_speed`` [m/s] (None: constant ``speed``),
        the speed linear in arc length."""
        v1 = speed if end_speed is None else end_speed
        return _profile_time(self.distance(speed, end_speed), speed, v1)

    @abstractmethod
    def pose(self, s: np.ndarray, x0: float, y0: float, psi0: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position x, y [m] and heading [rad] at arc lengths ``s`` [m] from a start at
        (x0, y0) with heading psi0 (beyond the end, the end curvature continues)."""

    @abstractmethod
    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Signed curvature [1/m] at arc lengths ``s`` (positive: turning right)."""

    @property
    def end_curvature(self) -> float:
        """Curvature at the segment's end [1/m] (where the next one's entry starts)."""
        return float(self.curvature(np.array([self.distance(1.0)]))[0])

    def after(self, curvature: float) -> Segment:
        """This segment following one that ends at ``curvature`` [1/m] (only a clothoid
        entry depends on it; the default is the segment itself)."""
        return self

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """The ``[[segment]]`` table, ``kind`` first."""

    @classmethod
    @abstractmethod
    def from_table(cls, vals: dict[str, float]) -> Segment:
        """Build from the numbers of a ``[[segment]]`` table (keys of :attr:`toml_keys`
        only, already checked to be finite numbers)."""

    # -- keys of the other kinds (the single-class API): None unless the subclass has them
    duration: float | None = None
    length: float | None = None
    radius: float | None = None
    angle: float | None = None
    entry: float | None = None
    exit: float | None = None
    depth: float | None = None
    speed: float | None = None

    # -- builders
    @classmethod
    def straight(cls, duration: float | None = None, *, length: float | None = None,
                 depth: float | None = None, speed: float | None = None) -> Straight:
        """A straight of ``duration`` [s] or ``length`` [m], ending at ``depth`` [m] and
        ``speed`` [m/s] (None: carry on)."""
        return Straight(duration=duration, length=length, depth=depth, speed=speed)

    @classmethod
    def turn(cls, radius: float, angle: float | None = None, *,
             angle_deg: float | None = None, entry: float = 0.0, exit: float = 0.0,
             depth: float | None = None, speed: float | None = None) -> Turn:
        """A turn of ``radius`` [m] through ``angle`` [rad] or ``angle_deg`` [deg]
        (positive right, negative left), with clothoid ``entry`` and ``exit`` lengths [m],
        ending at ``depth`` [m] and ``speed`` [m/s] (None: carry on)."""
        if (angle is None) == (angle_deg is None):
            raise ConfigError("angle: give exactly one of angle [rad] and angle_deg [deg]")
        if angle_deg is not None:
            angle = math.radians(_number("angle_deg", angle_deg))
        return Turn(radius=radius, angle=angle, entry=entry, exit=exit, depth=depth,
                    speed=speed)

    @classmethod
    def _foreign(cls, key: str) -> ConfigError:
        return ConfigError(f"{key}: not a key of a {cls.kind} segment")


_INIT_KEYS = ("duration", "length", "radius", "angle", "entry", "exit", "depth", "speed")


def _segment_of_kind(kind: Any, duration: float | None = None, length: float | None = None,
                     radius: float | None = None, angle: float | None = None,
                     **more: Any) -> Segment:
    """``Segment(kind, ...)``: the segment class registered for ``kind``."""
    given = {"duration": duration, "length": length, "radius": radius, "angle": angle, **more}
    kinds = tuple(Segment._registry)
    cls = Segment._registry.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ConfigError(f"kind: must be one of {', '.join(kinds)}; got {kind!r}"
                          + _suggest(str(kind), kinds))
    for key, v in given.items():
        if key not in _INIT_KEYS:
            raise TypeError(f"Segment() got an unexpected keyword argument {key!r}")
        if key not in cls.init_keys and v is not None:
            raise cls._foreign(key)
    return cls(**{k: given[k] for k in cls.init_keys if given.get(k) is not None})


@dataclass(frozen=True, init=False)
class Straight(Segment):
    """A straight of ``duration`` [s] or ``length`` [m] (exactly one of the two, >= 0),
    ending at ``depth`` [m] and ``speed`` [m/s] (None: carry on)."""

    kind: ClassVar[str] = "straight"
    toml_keys: ClassVar[tuple[str, ...]] = ("duration", "length", "depth", "speed")
    init_keys: ClassVar[tuple[str, ...]] = ("duration", "length", "depth", "speed")
    duration: float | None
    length: float | None
    depth: float | None
    speed: float | None

    def __init__(self, duration: float | None = None, length: float | None = None, *,
                 depth: float | None = None, speed: float | None = None):
        if (duration is None) == (length is None):
            raise ConfigError("duration: a straight needs exactly one of duration [s] "
                              "and length [m]"
                              + (" (missing)" if duration is None else ", not both"))
        object.__setattr__(self, "duration",
                           None if duration is None else _non_negative("duration", duration))
        object.__setattr__(self, "length",
                           None if length is None else _non_negative("length", length))
        _profile_keys(self, depth, speed)

    @property
    def heading_change(self) -> float:
        return 0.0

    def distance(self, speed: float, end_speed: float | None = None) -> float:
        if self.length is not None:
            return self.length
        assert self.duration is not None  # exactly one of the two (see __init__)
        if end_speed is None:
            return self.duration * speed
        return _profile_length(self.duration, speed, end_speed)

    def time(self, speed: float, end_speed: float | None = None) -> float:
        if self.duration is not None:
            return self.duration
        return super().time(speed, end_speed)

    def pose(self, s: np.ndarray, x0: float, y0: float, psi0: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        c, sn = math.cos(psi0), math.sin(psi0)
        return x0 + s * c, y0 + s * sn, np.full_like(s, psi0)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(s, dtype=float))

    @property
    def end_curvature(self) -> float:
        return 0.0

    def to_dict(self) -> dict[str, Any]:
        key = "duration" if self.duration is not None else "length"
        return {"kind": "straight", key: getattr(self, key), **_profile_dict(self)}

    @classmethod
    def from_table(cls, vals: dict[str, float]) -> Straight:
        for k in vals:
            if k not in cls.toml_keys:
                raise cls._foreign(k)
        return cls(**vals)


@dataclass(frozen=True, init=False)
class Turn(Segment):
    """A turn of ``radius`` [m] (> 0) through ``angle`` [rad], positive right (clockwise
    seen from above), negative left; ending at ``depth`` [m] and ``speed`` [m/s] (None:
    carry on).

    Clothoid transitions: over the first ``entry`` [m] the curvature changes linearly in
    arc length from the curvature the segment before ends with (:meth:`after`; 0 after a
    straight or at the start of a maneuver) to ±1/radius, over the last ``exit`` [m] from
    ±1/radius back to 0. The heading change stays ``angle``: the constant-radius arc in
    between is shorter by the heading the transitions turn through (an error if they turn
    through more than ``angle`` allows)."""

    kind: ClassVar[str] = "turn"
    toml_keys: ClassVar[tuple[str, ...]] = ("radius", "angle_deg", "angle", "entry", "exit",
                                            "depth", "speed")
    init_keys: ClassVar[tuple[str, ...]] = ("radius", "angle", "entry", "exit", "depth",
                                            "speed")
    radius: float
    angle: float
    entry: float
    exit: float
    depth: float | None
    speed: float | None
    #: curvature at the start of the entry [1/m] (set by :meth:`after`; not a field)
    _k_in: ClassVar[float] = 0.0

    def __init__(self, radius: float | None = None, angle: float | None = None, *,
                 entry: float = 0.0, exit: float = 0.0, depth: float | None = None,
                 speed: float | None = None):
        if radius is None:
            raise ConfigError("radius: missing (a turn needs radius [m] and angle)")
        if angle is None:
            raise ConfigError("angle: missing (a turn needs radius [m] and angle)")
        r = _number("radius", radius)
        if r == 0.0:
            raise ConfigError("radius: a turn of zero radius is not flyable at constant "
                              "speed; got 0")
        if r < 0.0:
            raise ConfigError(f"radius: must be > 0, got {radius!r}; "
                              "turn left with a negative angle")
        object.__setattr__(self, "radius", r)
        object.__setattr__(self, "angle", _number("angle", angle))
        object.__setattr__(self, "entry", _non_negative("entry", entry))
        object.__setattr__(self, "exit", _non_negative("exit", exit))
        _profile_keys(self, depth, speed)
        self._pieces()  # refuse transitions that turn through more than the angle

    @property
    def _sign(self) -> float:
        return 1.0 if self.angle >= 0.0 else -1.0

    @property
    def _smooth(self) -> bool:
        return self.entry > 0.0 or self.exit > 0.0

    def _pieces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(start arc lengths (4,) [m] of entry, arc, exit and what follows; their start
        curvatures (4,) [1/m]; their curvature rates (4,) [1/m^2])."""
        k, k_in, le, lx = self._sign / self.radius, self._k_in, self.entry, self.exit
        turned = 0.5 * (k_in + k) * le + 0.5 * k * lx  # heading of entry and exit [rad]
        rest = self.angle - turned
        if rest * self._sign < -1e-12 * max(1.0, abs(self.angle)):
            raise ConfigError(
                f"entry: the clothoid entry ({le:g} m, curvature {k_in:.4g} to {k:.4g} 1/m) "
                f"and exit ({lx:g} m) turn through {math.degrees(turned):.4g} deg, more than "
                f"the turn's angle_deg = {math.degrees(self.angle):.4g}: shorter transitions "
                "or a larger angle")
        la = max(0.0, rest * self._sign) * self.radius
        starts = np.array([0.0, le, le + la, le + la + lx])
        k0 = np.array([k_in, k, k, 0.0 if lx > 0.0 else k])
        rates = np.array([(k - k_in) / le if le > 0 else 0.0, 0.0,
                          -k / lx if lx > 0 else 0.0, 0.0])
        return starts, k0, rates

    @property
    def heading_change(self) -> float:
        return float(self.angle)

    def distance(self, speed: float, end_speed: float | None = None) -> float:
        if not self._smooth:
            return self.radius * abs(self.angle)
        return float(self._pieces()[0][-1])

    def after(self, curvature: float) -> Turn:
        if self.entry == 0.0 or curvature == self._k_in:
            return self
        other = copy.copy(self)
        object.__setattr__(other, "_k_in", float(curvature))
        other._pieces()
        return other

    @property
    def end_curvature(self) -> float:
        return 0.0 if self.exit > 0.0 else self._sign / self.radius

    def pose(self, s: np.ndarray, x0: float, y0: float, psi0: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if not self._smooth:
            sign, r = self._sign, self.radius
            # centre: r to the right (sign > 0) or left of the heading; right normal
            # (-sin, cos)
            cx = x0 - sign * r * math.sin(psi0)
            cy = y0 + sign * r * math.cos(psi0)
            psi = psi0 + sign * s / r
            return cx + sign * r * np.sin(psi), cy - sign * r * np.cos(psi), psi
        s = np.asarray(s, dtype=float)
        starts, k0, rates = self._pieces()
        # the start pose of each piece, relative to the segment's start (heading 0)
        px, py, ph = np.zeros(4), np.zeros(4), np.zeros(4)
        for j in range(3):
            u = starts[j + 1] - starts[j]
            lx, ly, lh = self._local(np.array([u]), k0[j], rates[j])
            c, sn = math.cos(ph[j]), math.sin(ph[j])
            px[j + 1] = px[j] + c * lx[0] - sn * ly[0]
            py[j + 1] = py[j] + sn * lx[0] + c * ly[0]
            ph[j + 1] = ph[j] + lh[0]
        idx = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, 3)
        x, y, h = np.empty_like(s), np.empty_like(s), np.empty_like(s)
        for j in np.unique(idx):
            m = idx == j
            lx, ly, lh = self._local(s[m] - starts[j], k0[j], rates[j])
            c, sn = math.cos(ph[j]), math.sin(ph[j])
            x[m], y[m] = px[j] + c * lx - sn * ly, py[j] + sn * lx + c * ly
            h[m] = ph[j] + lh
        c, sn = math.cos(psi0), math.sin(psi0)
        return x0 + c * x - sn * y, y0 + sn * x + c * y, psi0 + h

    @staticmethod
    def _local(u: np.ndarray, k0: float, dk: float):
        """(x, y, heading) at ``u`` on one piece from the origin, heading 0."""
        h = u * (k0 + 0.5 * dk * u)
        if dk == 0.0:
            return (*_arc_local(u, k0), h)
        return (*_clothoid_local(u, k0, dk), h)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if not self._smooth:
            return np.full_like(s, self._sign / self.radius)
        starts, k0, rates = self._pieces()
        idx = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, 3)
        return k0[idx] + rates[idx] * (s - starts[idx])

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": "turn", "radius": self.radius,
                             "angle_deg": math.degrees(self.angle)}
        d.update({k: getattr(self, k) for k in ("entry", "exit") if getattr(self, k) > 0.0})
        return {**d, **_profile_dict(self)}

    @classmethod
    def _foreign(cls, key: str) -> ConfigError:
        return ConfigError(f"{key}: not a key of a turn (give radius and angle)")

    @classmethod
    def from_table(cls, vals: dict[str, float]) -> Turn:
        for k in vals:
            if k not in cls.toml_keys:
                raise cls._foreign(k)
        if "angle_deg" in vals and "angle" in vals:
            raise ConfigError("angle_deg: give angle_deg [deg] or angle [rad], not both")
        if "radius" in vals and "angle_deg" not in vals and "angle" not in vals:
            raise ConfigError("angle_deg: missing (a turn needs radius [m] and angle_deg "
                              "[deg])")
        angle = math.radians(vals["angle_deg"]) if "angle_deg" in vals else vals.get("angle")
        extra = {k: vals[k] for k in ("entry", "exit", "depth", "speed") if k in vals}
        return cls(radius=vals.get("radius"), angle=angle, **extra)


#: the straight continuation before the start and after the end of a maneuver
_CONTINUATION = Straight(length=0.0)


# --------------------------------------------------------------------------- maneuvers

@dataclass(frozen=True)
class Maneuver:
    """A desired sonar path: ``segments`` flown from ``speed`` [m/s] at ``depth`` [m].

    speed : ground speed along the path at the start [m/s] (> 0); a segment's ``speed``
        is the speed at its end, linear in arc length along it (omitted: carry on).
    segments : the :class:`Segment` s, in order.
    depth : sonar depth at the start, +z below the sea surface [m]; a segment's ``depth``
        is the depth at its end, linear in arc length (omitted: carry on). None = the
        tow-trim depth at ``speed``, to be resolved by the caller (``m.with_depth(
        trim_tow(cfg, m.speed).sonar_depth)``) before :meth:`sample`.
    altitude : helicopter (suspension point) altitude above the sea surface [m].
    cable_length : unstretched cable length [m]; None = keep the configuration's.
    start : sonar (x north, y east) at t = 0 [m].
    heading : heading at t = 0 [rad] from north, clockwise positive.
    name : a label.
    start_turn_radius : None (the system starts in straight flight) or the signed radius
        [m] (positive right, negative left) of the steady turn the system is in at t = 0:
        the inverse simulation starts from the steady-turn trim, a clothoid entry of the
        first segment starts from its curvature, and before t = 0 the path is that circle.
    """

    speed: float
    segments: tuple[Segment, ...]
    depth: float | None = None
    altitude: float = 50.0
    cable_length: float | None = None
    start: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    name: str = "maneuver"
    start_turn_radius: float | None = None
    # precomputed joints (set by _build; not in __init__, eq, hash or repr): start times
    # [s], arc lengths [m], positions [m], headings [rad], speeds [m/s] and depths [m] of
    # each segment and of the end; the segments resolved for their entry curvature
    _t0: np.ndarray = field(init=False, repr=False, compare=False)
    _s0: np.ndarray = field(init=False, repr=False, compare=False)
    _x0: np.ndarray = field(init=False, repr=False, compare=False)
    _y0: np.ndarray = field(init=False, repr=False, compare=False)
    _psi0: np.ndarray = field(init=False, repr=False, compare=False)
    _v0: np.ndarray = field(init=False, repr=False, compare=False)
    _z0: np.ndarray | None = field(init=False, repr=False, compare=False)
    _segs: tuple[Segment, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "speed", _speed_value("speed", self.speed))
        if self.depth is not None:
            set_(self, "depth", _non_negative("depth", self.depth))
        set_(self, "altitude", _non_negative("altitude", self.altitude))
        if self.cable_length is not None:
            set_(self, "cable_length", _positive("cable_length", self.cable_length))
        start = self.start
        if (isinstance(start, (str, bytes)) or not hasattr(start, "__len__")
                or len(start) != 2):
            raise ConfigError(f"start: expected a list of 2 numbers [x, y] (m), got {start!r}")
        set_(self, "start", (_number("start[0]", start[0]), _number("start[1]", start[1])))
        set_(self, "heading", _number("heading", self.heading))
        if self.start_turn_radius is not None:
            r = _number("start_turn_radius", self.start_turn_radius)
            if r == 0.0:
                raise ConfigError("start_turn_radius: must be nonzero (positive: a right "
                                  "turn, negative: left; omit it to start straight)")
            set_(self, "start_turn_radius", r)
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"name: expected a non-empty string, got {self.name!r}")
        segs = self.segments
        if isinstance(segs, Segment):
            segs = (segs,)
        segs = tuple(segs)
        for i, s in enumerate(segs):
            if not isinstance(s, Segment):
                raise ConfigError(f"segment[{i}]: expected a Segment, got {type(s).__name__}")
        if not segs:
            raise ConfigError("segment: zero-length path: no segments")
        set_(self, "segments", segs)
        self._build()

    @property
    def start_curvature(self) -> float:
        """Curvature of the path at t = 0 [1/m] (1/start_turn_radius, or 0)."""
        r = self.start_turn_radius
        return 0.0 if r is None else 1.0 / r

    def _profiles(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Speeds [m/s] and depths [m] (None if the start depth is unresolved) at the joints."""
        n = len(self.segments)
        v = np.empty(n + 1)
        v[0] = self.speed
        z: list[float | None] = [self.depth]
        for i, s in enumerate(self.segments):
            v[i + 1] = v[i] if s.speed is None else s.speed
            z.append(z[i] if s.depth is None else s.depth)
        return v, (None if self.depth is None else np.array(z, dtype=float))

    def _build(self) -> None:
        n = len(self.segments)
        v0, z0 = self._profiles()
        segs: list[Segment] = []
        k = self.start_curvature
        for i, s in enumerate(self.segments):
            try:
                segs.append(s.after(k))
            except ConfigError as e:
                raise ConfigError(f"segment[{i}].{e}") from None
            k = segs[-1].end_curvature
        object.__setattr__(self, "_segs", tuple(segs))
        vl = [float(v) for v in v0]  # Python floats: overflow is refused below, not warned
        lengths = [s.distance(vl[i], vl[i + 1]) for i, s in enumerate(segs)]
        durations = [s.time(vl[i], vl[i + 1]) for i, s in enumerate(segs)]
        if not (sum(lengths) > 0.0 and sum(durations) > 0.0):  # (tiny lengths underflow)
            raise ConfigError("segment: zero-length path: every segment has zero length at "
                              f"speed = {self.speed:g} m/s ("
                              + ", ".join(_keys_of(i, s) for i, s in enumerate(segs)) + ")")
        t0, s0, x0, y0, psi0 = (np.zeros(n + 1) for _ in range(5))
        x0[0], y0[0], psi0[0] = self.start[0], self.start[1], self.heading
        object.__setattr__(self, "_v0", v0)
        object.__setattr__(self, "_z0", z0)
        for i, s in enumerate(segs):
            dt = durations[i]
            with np.errstate(all="ignore"):  # overflow is refused just below
                p, _, psi, _ = self._eval(i, x0[i], y0[i], psi0[i], np.array([dt]))
                t0[i + 1], s0[i + 1] = t0[i] + dt, s0[i] + lengths[i]
            x0[i + 1], y0[i + 1], psi0[i + 1] = p[0][0], p[1][0], psi[0]
            _check_joint(i, s, vl[i], vl[i + 1], t0[i + 1], x0[i + 1], y0[i + 1],
                         psi0[i + 1], self.start)
        for name, arr in (("_t0", t0), ("_s0", s0), ("_x0", x0), ("_y0", y0),
                          ("_psi0", psi0)):
            object.__setattr__(self, name, arr)

    def _arc_of_time(self, i: int, tau: np.ndarray) -> tuple[np.ndarray, Any]:
        """Arc length [m] and speed [m/s] at ``tau`` [s] into segment ``i`` (i = -1: before
        the start, i = n: after the end): ds/dt = v(s) = v0 + a s with a = (v1 - v0)/L, so
        s = v0 (exp(a tau) - 1)/a and v = v0 exp(a tau)."""
        n = len(self.segments)
        if i < 0 or i >= n:
            v = float(self._v0[0] if i < 0 else self._v0[-1])
            return v * tau, v
        v0, v1 = float(self._v0[i]), float(self._v0[i + 1])
        if v1 == v0:
            return v0 * tau, v0
        length = self._segs[i].distance(v0, v1)
        if not length > 0.0:  # a speed step over no length: no time either
            return 0.0 * tau, v1
        a = (v1 - v0) / length
        return v0 * np.expm1(a * tau) / a, v0 * np.exp(a * tau)

    def _segment(self, i: int) -> Segment:
        """Segment ``i``; -1 the continuation before the start, n the one after the end."""
        n = len(self.segments)
        if 0 <= i < n:
            return self._segs[i]
        if i < 0 and self.start_turn_radius is not None:
            r = self.start_turn_radius
            return Turn(abs(r), math.copysign(1.0, r))
        return _CONTINUATION

    def _eval(self, i: int, x0: float, y0: float, psi0: float, tau: np.ndarray):
        """Position (x, y), velocity (vx, vy), heading and arc length at ``tau`` [s] into
        segment ``i`` (see :meth:`_segment`) starting at (x0, y0) [m] with heading psi0."""
        s, v = self._arc_of_time(i, tau)
        x, y, psi = self._segment(i).pose(s, x0, y0, psi0)
        return (x, y), (v * np.cos(psi), v * np.sin(psi)), psi, s

    def _depth(self, i: int, s: np.ndarray, v: Any) -> tuple[np.ndarray, np.ndarray]:
        """Depth [m] and its rate dz/dt [m/s] at arc lengths ``s`` into segment ``i``."""
        z0 = self._z0
        assert z0 is not None
        n = len(self.segments)
        if i < 0 or i >= n or z0[i + 1] == z0[i]:
            zi = z0[0] if i < 0 else z0[min(i, n)]
            return np.full_like(s, zi), np.zeros_like(s)
        slope = (z0[i + 1] - z0[i]) / (self._s0[i + 1] - self._s0[i])
        return z0[i] + slope * s, slope * v * np.ones_like(s)

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(self._t0[-1])

    @property
    def length(self) -> float:
        """Total path length [m]."""
        return float(self._s0[-1])

    @property
    def joints(self) -> np.ndarray:
        """Segment start times and the final time, (n_segments + 1,) [s]."""
        return self._t0.copy()

    @property
    def heading_change(self) -> float:
        """Net heading change, final minus initial heading [rad] (unwrapped)."""
        return float(self._psi0[-1] - self._psi0[0])

    @property
    def end(self) -> tuple[np.ndarray, float]:
        """Horizontal position (x, y) [m] and heading [rad] at :attr:`duration`."""
        return np.array([self._x0[-1], self._y0[-1]]), float(self._psi0[-1])

    @property
    def speeds(self) -> np.ndarray:
        """Speeds at the joints (n_segments + 1,) [m/s]: the start and each segment's end."""
        return self._v0.copy()

    @property
    def max_speed(self) -> float:
        """The largest speed along the path [m/s] (the speed is linear within segments)."""
        return float(self._v0.max())

    @property
    def min_speed(self) -> float:
        """The smallest speed along the path [m/s]."""
        return float(self._v0.min())

    @property
    def end_speed(self) -> float:
        """The speed at the end (and on the straight continuation after it) [m/s]."""
        return float(self._v0[-1])

    def with_depth(self, depth: float) -> Maneuver:
        """A copy starting at sonar ``depth`` [m] (e.g. the tow-trim depth); the segments'
        own depths stay."""
        return dataclasses.replace(self, depth=depth)

    def _segment_index(self, tt: np.ndarray) -> np.ndarray:
        """Index of the segment of each time: t0[i] <= t < t0[i+1]; -1 before, n after."""
        idx = np.searchsorted(self._t0, tt, side="right") - 1
        idx[tt >= self._t0[-1]] = len(self.segments)
        return idx

    def _by_segment(self, tt: np.ndarray) -> list[tuple[int, Any, np.ndarray]]:
        """(segment i, selection, time into the segment) for each segment the times ``tt``
        fall in (-1 before the start, n after the end; :meth:`_segment_index`): a slice
        when they all fall in one (no masks), none for no times."""
        idx = self._segment_index(tt)
        if idx.size == 0:
            return []
        lo, hi = int(idx.min()), int(idx.max())
        groups = ([(lo, slice(None))] if lo == hi
                  else [(int(i), idx == i) for i in np.unique(idx)])
        return [(i, m, tt[m] - (self._t0[i] if i >= 0 else 0.0)) for i, m in groups]

    def _times(self, t: npt.ArrayLike) -> tuple[np.ndarray, tuple[int, ...]]:
        t_arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t_arr)):
            raise ValueError(f"t: must be finite, got {t!r}")
        return t_arr.reshape(-1), t_arr.shape

    def speed_at(self, t: npt.ArrayLike) -> Any:
        """Along-track speed [m/s] at time(s) ``t`` [s] (a float for a scalar ``t``): the
        start speed before 0, the end speed after :attr:`duration`."""
        tt, shape = self._times(t)
        out = np.empty_like(tt)
        for i, m, tau in self._by_segment(tt):
            out[m] = self._arc_of_time(i, tau)[1]
        return float(out[0]) if not shape else out.reshape(shape)

    def sample(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, Any]:
        """Desired sonar state at time(s) ``t`` [s].

        Returns (position [m] NED, velocity [m/s] NED, heading [rad], unwrapped): for a
        scalar ``t`` shapes (3,), (3,), float; for an array of shape S, (3, *S), (3, *S), S.
        The position's z is the depth profile, the velocity the along-track speed along
        the heading with the depth rate dz/dt as its z. Outside [0, duration] the path
        goes on straight along the initial (t < 0; the start circle with
        ``start_turn_radius``) or final (t > duration) heading at the start or end speed
        and depth, so a look-ahead (the settling time of IS1) stays defined.
        Raises :class:`ConfigError` if ``depth`` is None (see :meth:`with_depth`).
        """
        if self.depth is None:
            raise ConfigError(f"depth: not set for maneuver '{self.name}'; resolve it (e.g. "
                              "with_depth(trim_tow(config, speed).sonar_depth)) first")
        tt, shape = self._times(t)
        out = np.empty((6, tt.size))  # x, y, z, vx, vy, vz
        psi = np.empty_like(tt)
        for i, m, tau in self._by_segment(tt):
            j = max(i, 0)  # (the start's values before it)
            (px, py), (qx, qy), h, s = self._eval(i, self._x0[j], self._y0[j],
                                                  self._psi0[j], tau)
            v = self._arc_of_time(i, tau)[1]
            z, vz = self._depth(i, s, v)
            out[0, m], out[1, m], out[2, m] = px, py, z
            out[3, m], out[4, m], out[5, m], psi[m] = qx, qy, vz, h
        pos = out[:3].reshape((3, *shape))
        vel = out[3:].reshape((3, *shape))
        psi = psi.reshape(shape)
        if not shape:
            return pos, vel, float(psi)
        return pos, vel, psi

    def sample_grid(self, dt: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Sample on t_k = k dt, k = 0 .. ceil(duration/dt): the grid covers the whole
        maneuver (the last point may lie up to dt past the end, on the exit continuation).
        Returns (t (n,) [s], position (3, n) [m], velocity (3, n) [m/s], heading (n,) [rad]).
        """
        if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (
                math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be a finite number > 0, got {dt!r}")
        k = math.ceil(self.duration / dt - 1e-9)
        t = dt * np.arange(k + 1)
        pos, vel, psi = self.sample(t)
        return t, pos, vel, psi

    def curvature_at(self, t: npt.ArrayLike) -> Any:
        """Signed curvature of the path [1/m] at time(s) ``t`` [s] (positive right)."""
        tt, shape = self._times(t)
        out = np.empty_like(tt)
        for i, m, tau in self._by_segment(tt):
            s = self._arc_of_time(i, tau)[0]
            out[m] = self._segment(i).curvature(s)
        return float(out[0]) if not shape else out.reshape(shape)

    # -- serialisation
    def to_dict(self) -> dict[str, Any]:
        """The TOML schema as a dict (None values left out; angles in degrees)."""
        d: dict[str, Any] = {"name": self.name, "speed": self.speed}
        if self.depth is not None:
            d["depth"] = self.depth
        d["altitude"] = self.altitude
        if self.cable_length is not None:
            d["cable_length"] = self.cable_length
        d["start"] = list(self.start)
        d["heading_deg"] = math.degrees(self.heading)
        if self.start_turn_radius is not None:
            d["start_turn_radius"] = self.start_turn_radius
        d["segment"] = [s.to_dict() for s in self.segments]
        return d

    @classmethod
    def from_dict(cls, data: Any, where: str = "maneuver", default_name: str = "maneuver"
                  ) -> Maneuver:
        """Build from the TOML schema (see the module docstring). Every problem raises
        :class:`ConfigError` naming the key (prefixed by ``where``)."""
        try:
            return cls._from_dict(data, default_name)
        except ConfigError as e:
            raise ConfigError(f"{where}: {e}") from None

    @classmethod
    def _from_dict(cls, data: Any, default_name: str) -> Maneuver:
        if not isinstance(data, dict):
            raise ConfigError(f"expected a table of keys, got {type(data).__name__}")
        for k in data:
            if k not in _TOP_KEYS:
                raise ConfigError(f"unknown key {k!r}" + _suggest(str(k), _TOP_KEYS))
        for k in ("speed", "altitude", "segment"):
            if k not in data:
                raise ConfigError(f"{k}: missing")
        if "heading" in data and "heading_deg" in data:
            raise ConfigError("heading_deg: give heading_deg [deg] or heading [rad], not both")
        heading = (math.radians(_number("heading_deg", data["heading_deg"]))
                   if "heading_deg" in data else _number("heading", data.get("heading", 0.0)))
        start = data.get("start", [0.0, 0.0])
        if not isinstance(start, (list, tuple)) or len(start) != 2:
            raise ConfigError(f"start: expected a list of 2 numbers [x, y] (m), got {start!r}")
        start = (_number("start[0]", start[0]), _number("start[1]", start[1]))
        name = data.get("name", default_name)
        if not isinstance(name, str) or not name:
            raise ConfigError(f"name: expected a non-empty string, got {name!r}")
        raw = data["segment"]
        if not isinstance(raw, (list, tuple)) or not raw:
            raise ConfigError(f"segment: expected a non-empty array of [[segment]] tables, "
                              f"got {raw!r}")
        segments = tuple(_segment_from_dict(s, i) for i, s in enumerate(raw))
        opt = {k: (None if data.get(k) is None else _number(k, data[k]))
               for k in ("depth", "cable_length", "start_turn_radius")}
        return cls(speed=_number("speed", data["speed"]), segments=segments,
                   depth=opt["depth"], altitude=_number("altitude", data["altitude"]),
                   cable_length=opt["cable_length"], start=start, heading=heading, name=name,
                   start_turn_radius=opt["start_turn_radius"])

    def to_toml(self) -> str:
        """The maneuver as TOML text, readable by :func:`load_maneuver`."""
        lines = []
        d = self.to_dict()
        for k, v in d.items():
            if k != "segment":
                lines.append(f"{k} = {_toml_value(v)}")
        for s in d["segment"]:
            lines += ["", "[[segment]]"] + [f"{k} = {_toml_value(v)}" for k, v in s.items()]
        return "\n".join(lines) + "\n"


def _keys_of(i: int, seg: Segment) -> str:
    """"segment[i].radius = 200, segment[i].angle_deg = 90": the segment's TOML keys."""
    return ", ".join(f"segment[{i}].{k} = {v:g}" for k, v in seg.to_dict().items()
                     if k != "kind")


def _check_joint(i: int, seg: Segment, v0: float, v1: float, t: float, x: float, y: float,
                 psi: float, start: tuple[float, float]) -> None:
    """Refuse a segment whose end is not finite or whose duration underflows to zero
    (values so large or so small that the path cannot be computed)."""
    d, dt = seg.distance(v0, v1), seg.time(v0, v1)
    keys = _keys_of(i, seg)
    if i == 0 or not all(math.isfinite(v) for v in (x, y)):
        keys += f" (start = [{start[0]:g}, {start[1]:g}])"
    at = f"speed = {v0:g} m/s" if v1 == v0 else f"speed = {v0:g} to {v1:g} m/s"
    if not all(math.isfinite(v) for v in (d, dt, t, x, y, psi)):
        raise ConfigError(f"{keys}: the path is not finite at the segment's end (length "
                          f"{d:g} m, {dt:g} s at {at}): values too large")
    with np.errstate(all="ignore"):
        rate = float(np.max(np.abs(seg.curvature(np.array([0.0, d]))))) * max(v0, v1)
    if seg.heading_change != 0.0 and not (dt > 0.0 and math.isfinite(rate)):
        raise ConfigError(f"{keys}: a turn of {d:g} m in {dt:g} s at {at}: "
                          "too small to compute its heading")


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        # a JSON string is a TOML basic string once DEL is escaped too (ASCII-only JSON
        # would write astral characters as surrogate pairs, which TOML refuses)
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v))


def _segment_from_dict(raw: Any, i: int) -> Segment:
    where = f"segment[{i}]"
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: expected a table, got {raw!r}")
    keys = ("kind", *dict.fromkeys(k for c in Segment._registry.values()
                                    for k in c.toml_keys))
    for k in raw:
        if k not in keys:
            raise ConfigError(f"unknown key {where + '.' + k!r}" + _suggest(str(k), keys))
    if "kind" not in raw:
        raise ConfigError(f"{where}.kind: missing ("
                          + " or ".join(f'"{k}"' for k in Segment._registry) + ")")
    kind = raw["kind"]
    if not isinstance(kind, str):
        raise ConfigError(f"{where}.kind: expected a string, got {type(kind).__name__} "
                          f"{kind!r}")
    kinds = tuple(Segment._registry)
    if kind not in kinds:
        raise ConfigError(f"{where}.kind: unknown kind {kind!r}, must be one of "
                          f"{', '.join(kinds)}" + _suggest(kind, kinds))
    cls = Segment._registry[kind]
    vals = {k: _number(f"{where}.{k}", raw[k]) for k in keys[1:] if k in raw}
    try:
        return cls.from_table(vals)
    except ConfigError as e:
        raise ConfigError(f"{where}.{e}") from None


def load_maneuver(path: str | os.PathLike[str]) -> Maneuver:
    """Load a :class:`Maneuver` from the TOML file at ``path`` (schema: module docstring;
    ``name`` defaults to the file's stem, ``start`` to [0, 0], ``heading_deg`` to 0).

    Raises :class:`ConfigError` naming the file and the key for a missing or unreadable
    file, invalid TOML, an unknown key (with the closest valid one), a missing key, a wrong
    type, a non-finite or negative value, a zero-radius turn, an unknown kind or a
    zero-length path.
    """
    source = os.fspath(path)
    try:
        with open(source, "rb") as fh:
            blob = fh.read()
    except OSError as e:
        raise ConfigError(f"cannot read maneuver file {source}: {e.strerror}") from None
    try:
        data = tomllib.loads(blob.decode("utf-8"))
    except ValueError as e:  # not UTF-8, TOMLDecodeError, an integer of > 4300 digits
        raise ConfigError(f"{source}: invalid TOML: {e}") from None
    stem = os.path.splitext(os.path.basename(source))[0] or "maneuver"
    return Maneuver.from_dict(data, where=source, default_name=stem)


# --------------------------------------------------------------------------- factories

def teardrop_angles(r_outer: float = 300.0, r_inner: float = 140.0) -> tuple[float, float]:
    """Turn angles [rad] that close a symmetric teardrop: the outer turns (right, radius
    ``r_outer`` [m]) through a = acos(r_outer / (r_outer + r_inner)), the inner turn (left,
    ``r_inner`` [m]) through -(pi + 2a), so the net heading change is exactly -pi and the
    exit straight runs back along the approach line. For Table 1's radii, a = 47.014 deg
    and 274.028 deg (Table 1 prints 46.97 and 273.93 deg, but its durations, 24.62 s and
    66.96 s, are those of the closing angles)."""
    a = math.acos(r_outer / (r_outer + r_inner))
    return a, -(math.pi + 2.0 * a)


def teardrop(speed: float = 10.0, depth: float | None = None, altitude: float = 50.0,
             cable_length: float | None = 240.0, *, r_outer: float = 300.0,
             r_inner: float = 140.0, straight: float = 20.0, table_angles: bool = False,
             start: tuple[float, float] = (0.0, 0.0), heading: float = 0.0,
             clothoid: float | None = None) -> Maneuver:
    """The teardrop of seed Table 1 and Fig. 9: a ``straight`` [s] approach, turn 1 right
    on ``r_outer`` [m], turn 2 left on ``r_inner`` [m], turn 3 right on ``r_outer``, and a
    ``straight`` [s] exit back along the approach line, all at ``speed`` [m/s].

    ``depth`` [m]: the paper does not give it; None means the tow-trim depth at ``speed``,
    which the caller resolves (``m.with_depth(trim_tow(config, speed).sonar_depth)``).
    By default the angles close the teardrop exactly (:func:`teardrop_angles`: 47.014 and
    -274.028 deg, durations 24.62 s and 66.96 s, total 156.19 s at 10 m/s).
    ``table_angles=True`` uses Table 1's printed 46.97 and -273.93 deg instead (net
    -179.99 deg; durations 24.59 and 66.93 s, total 156.12 s; the exit straight then
    starts 0.55 m left of the approach line, ends 0.59 m off it, 0.01 deg off parallel).
    With the closing angles the exit starts where the approach ended and ends at ``start``.

    ``clothoid`` [m] (not the paper's path; None or 0: the paper's): every change of
    curvature (straight to turn 1, turn 1 to 2, 2 to 3, turn 3 to straight) is a clothoid
    of that length (the entries of the turns, and the exit of turn 3), so the curvature is
    continuous. The turns' angles are then chosen so that the curvature along the path is
    symmetric and the exit straight again runs back along the approach line
    (:func:`teardrop_clothoid_angles`).
    """
    if clothoid:
        if table_angles:
            raise ConfigError("clothoid: the teardrop with clothoid transitions closes with "
                              "its own angles; table_angles=True is the paper's path only")
        length = _positive("clothoid", clothoid)
        a1, b, a3 = teardrop_clothoid_angles(r_outer, r_inner, length)
        segs = (Segment.straight(straight), Segment.turn(r_outer, a1, entry=length),
                Segment.turn(r_inner, b, entry=length),
                Segment.turn(r_outer, a3, entry=length, exit=length),
                Segment.straight(straight))
        return Maneuver(speed=speed, segments=segs, depth=depth, altitude=altitude,
                        cable_length=cable_length, start=start, heading=heading,
                        name="teardrop_clothoid")
    if table_angles:
        a, b = (math.radians(x) for x in TABLE1_TURN_ANGLES_DEG)
    else:
        a, b = teardrop_angles(r_outer, r_inner)
    segs = (Segment.straight(straight), Segment.turn(r_outer, a), Segment.turn(r_inner, b),
            Segment.turn(r_outer, a), Segment.straight(straight))
    return Maneuver(speed=speed, segments=segs, depth=depth, altitude=altitude,
                    cable_length=cable_length, start=start, heading=heading, name="teardrop")


def teardrop_clothoid_angles(r_outer: float = 300.0, r_inner: float = 140.0,
                             clothoid: float = 50.0) -> tuple[float, float, float]:
    """Angles [rad] of the three turns of :func:`teardrop` with clothoid transitions of
    ``clothoid`` [m]: turn 1 (a1, entry from straight), turn 2 (b, entry from 1/r_outer to
    -1/r_inner) and turn 3 (a3, entry back to 1/r_outer, exit to straight), with
    a1 + b + a3 = -pi (the exit antiparallel to the approach), the constant-radius arcs of
    turns 1 and 3 equal (the curvature symmetric along the path) and the exit straight on
    the approach line (a secant iteration on the arcs' heading change from the circular
    teardrop's, to 1e-9 m). Raises :class:`ConfigError` if the transitions do not fit."""
    k1, k2, length = 1.0 / r_outer, 1.0 / r_inner, clothoid
    e1, e2 = 0.5 * k1 * length, 0.5 * (k1 - k2) * length  # heading of the transitions

    def angles(alpha: float) -> tuple[float, float, float]:
        a1 = e1 + alpha
        a3 = a1 + e2
        return a1, -math.pi - a1 - a3, a3

    def offset(alpha: float) -> float:
        segs: list[Segment] = [Segment.straight(length=1.0)]
        for r, a, ex in zip((r_outer, r_inner, r_outer), angles(alpha), (0.0, 0.0, length)):
            segs.append(Segment.turn(r, a, entry=length, exit=ex))
        (x, y), _ = Maneuver(speed=1.0, segments=tuple(segs)).end
        return float(y)  # lateral offset of the exit line from the approach line (north)

    a_c, _ = teardrop_angles(r_outer, r_inner)
    x0, x1 = a_c - e1, a_c - e1 + 1e-3
    f0, f1 = offset(x0), offset(x1)
    for _ in range(50):
        if abs(f1) < 1e-9 or f1 == f0:
            break
        x0, x1, f0 = x1, x1 - f1 * (x1 - x0) / (f1 - f0), f1
        f1 = offset(x1)
    if not abs(f1) < 1e-6:
        raise ConfigError(f"clothoid: no closing teardrop with {clothoid:g} m transitions on "
                          f"r_outer = {r_outer:g} m, r_inner = {r_inner:g} m (exit line "
                          f"{f1:.3g} m off the approach)")
    return angles(x1)


def _clothoid_ends(clothoid: float | None) -> float:
    """A builder's ``clothoid`` option [m] as the turns' entry and exit lengths."""
    return 0.0 if not clothoid else _positive("clothoid", clothoid)


def _turn(angle_deg: float, name: str, speed: float, radius: float, straight: float,
          right: bool, depth: float | None, altitude: float, cable_length: float | None,
          start: tuple[float, float], heading: float, clothoid: float | None) -> Maneuver:
    sign = 1.0 if right else -1.0
    ends = _clothoid_ends(clothoid)
    segs = (Segment.straight(straight),
            Segment.turn(radius, angle_deg=sign * angle_deg, entry=ends, exit=ends),
            Segment.straight(straight))
    return Maneuver(speed=speed, segments=segs, depth=depth, altitude=altitude,
                    cable_length=cable_length, start=start, heading=heading, name=name)


def turn90(speed: float = 10.0, radius: float = 200.0, straight: float = 20.0, *,
           right: bool = True, depth: float | None = None, altitude: float = 50.0,
           cable_length: float | None = None, start: tuple[float, float] = (0.0, 0.0),
           heading: float = 0.0, clothoid: float | None = None) -> Maneuver:
    """A 90 deg turn (seed §4): ``straight`` [s], a turn of ``radius`` [m] to the right
    (or left), ``straight`` [s], at ``speed`` [m/s]. ``depth`` None: see :func:`teardrop`.
    ``clothoid`` [m]: the turn's entry and exit lengths (None: the paper's circular turn).
    """
    return _turn(90.0, "turn90", speed, radius, straight, right, depth, altitude,
                 cable_length, start, heading, clothoid)


def turn180(speed: float = 10.0, radius: float = 200.0, straight: float = 20.0, *,
            right: bool = True, depth: float | None = None, altitude: float = 50.0,
            cable_length: float | None = None, start: tuple[float, float] = (0.0, 0.0),
            heading: float = 0.0, clothoid: float | None = None) -> Maneuver:
    """A 180 deg turn, the basic element of a survey (seed §4): ``straight`` [s], a turn of
    ``radius`` [m], ``straight`` [s] back on a line displaced by 2 ``radius``, at ``speed``
    [m/s]. ``depth`` None: see :func:`teardrop`. ``clothoid`` [m]: the turn's entry and exit
    lengths (None: circular; the lines are then a little more than 2 ``radius`` apart)."""
    return _turn(180.0, "turn180", speed, radius, straight, right, depth, altitude,
                 cable_length, start, heading, clothoid)


def lawnmower(speed: float = 10.0, radius: float = 200.0, legs: int = 3,
              leg_length: float = 400.0, *, right: bool = True, depth: float | None = None,
              altitude: float = 50.0, cable_length: float | None = None,
              start: tuple[float, float] = (0.0, 0.0), heading: float = 0.0,
              clothoid: float | None = None) -> Maneuver:
    """A lawnmower survey: ``legs`` parallel straights of ``leg_length`` [m], joined by 180 deg
    turns of ``radius`` [m] alternately to the right and to the left (the first one to the
    right with ``right``), so the lines are 2 ``radius`` apart, at ``speed`` [m/s].
    ``depth`` None: see :func:`teardrop`. ``clothoid`` [m]: the turns' entry and exit
    lengths (None: circular turns)."""
    if isinstance(legs, bool) or not isinstance(legs, (int, np.integer)) or legs < 1:
        raise ConfigError(f"legs: must be an integer >= 1, got {legs!r}")
    sign = 1.0 if right else -1.0
    segs: list[Segment] = [Segment.straight(length=leg_length)]
    for i in range(int(legs) - 1):
        segs += [Segment.turn(radius, angle_deg=sign * 180.0 * (-1.0) ** i,
                              entry=_clothoid_ends(clothoid), exit=_clothoid_ends(clothoid)),
                 Segment.straight(length=leg_length)]
    return Maneuver(speed=speed, segments=tuple(segs), depth=depth, altitude=altitude,
                    cable_length=cable_length, start=start, heading=heading, name="lawnmower")
