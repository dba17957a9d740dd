"""Frames and units: the bottom floor of the package (nothing of helitow imported here).

Frames: NED Earth axes (``_e``: x north, y east, z down) and body axes (``_b``: x forward,
y right, z down), related by 3-2-1 Euler angles (psi, theta, phi) [rad]. Units are SI
throughout; this module holds the few conversions the package needs.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["KT", "cross3", "dcm_body_to_ned", "wrap_pi"]

#: One knot [m/s] (1852 m per hour, exact).
KT = 1852.0 / 3600.0


def dcm_body_to_ned(phi: float, theta: float, psi: float) -> np.ndarray:
    """Body-to-NED direction cosines R_z(psi) R_y(theta) R_x(phi) (3-2-1 Euler, [rad])."""
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    return np.array([
        [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
        [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
        [-st, sf * ct, cf * ct],
    ])


def cross3(a, b) -> np.ndarray:
    """a × b of two 3-vectors: the products and differences ``np.cross`` takes, in the same
    order (so the same bits), without its general-shape overhead (about 2 µs against 15 to
    45 µs; IS2 takes one for every SM1 flight)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def wrap_pi(angle: float) -> float:
    """``angle`` [rad] wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
