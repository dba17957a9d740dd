//! Small 3-D helpers: direction cosines and Euler kinematics (3-2-1, yaw-pitch-roll).
use nalgebra::{Matrix3, Vector3};

pub type V3 = Vector3<f64>;
pub type M3 = Matrix3<f64>;

/// Read a 3-vector from `x[i..i+3]`.
#[inline(always)]
pub fn v3(x: &[f64], i: usize) -> V3 {
    V3::new(x[i], x[i + 1], x[i + 2])
}

/// Write a 3-vector into `out[i..i+3]`.
#[inline(always)]
pub fn put3(out: &mut [f64], i: usize, v: &V3) {
    out[i] = v.x;
    out[i + 1] = v.y;
    out[i + 2] = v.z;
}

/// Body-to-NED direction cosine matrix T_IB = R_z(ψ) R_y(θ) R_x(φ) (angles in [rad]).
#[inline]
pub fn dcm_body_to_ned(phi: f64, theta: f64, psi: f64) -> M3 {
    dcm_from_sin_cos(phi.sin_cos(), theta.sin_cos(), psi.sin_cos())
}

/// [`dcm_body_to_ned`] from (sin, cos) of φ, θ, ψ (for callers that reuse them).
#[inline]
pub fn dcm_from_sin_cos((sf, cf): (f64, f64), (st, ct): (f64, f64), (sp, cp): (f64, f64)) -> M3 {
    M3::new(
        ct * cp,
        sf * st * cp - cf * sp,
        cf * st * cp + sf * sp,
        ct * sp,
        sf * st * sp + cf * cp,
        cf * st * sp - sf * cp,
        -st,
        sf * ct,
        cf * ct,
    )
}

/// Euler-angle rates (φ̇, θ̇, ψ̇) [rad/s] from body rates (p, q, r) [rad/s].
#[inline]
pub fn euler_rates(phi: f64, theta: f64, w: &V3) -> V3 {
    euler_rates_sin_cos(phi.sin_cos(), theta.sin_cos(), w)
}

/// [`euler_rates`] from (sin, cos) of φ and θ.
#[inline]
pub fn euler_rates_sin_cos((sf, cf): (f64, f64), (st, ct): (f64, f64), w: &V3) -> V3 {
    let a = w.y * sf + w.z * cf;
    V3::new(w.x + a * st / ct, w.y * cf - w.z * sf, a / ct)
}

/// Arctangent [rad] without a libm call: [`atan_ratio`] of |x| and 1, with the sign of x.
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    let a = atan_ratio(x.abs(), 1.0);
    if x < 0.0 {
        -a
    } else {
        a
    }
}

/// atan(a/b) ∈ [0, π/2] [rad] for a, b ≥ 0 (not both 0) without a libm call; branch-free
/// (selects of constants and two divisions), so that a loop over it can vectorise.
/// Cephes `atan` (S. L. Moshier): with t = a/b, the reduction to [0, 0.66] through
/// atan t = π/4 + atan((t − 1)/(t + 1)) (0.66 < t ≤ tan 3π/8) or π/2 − atan(1/t) (larger),
/// taken here as one quotient of a and b, then r + r³P(r²)/Q(r²) of degree 4/5 (peak
/// relative error 2.6e-18 in exact arithmetic); the low part of π/2 (6.12e-17) is added
/// back. Within 2 ulp of libm's atan (tests below).
#[inline(always)]
#[allow(clippy::excessive_precision)] // Cephes' coefficients as published
pub fn atan_ratio(a: f64, b: f64) -> f64 {
    const P: [f64; 5] = [
        -8.750608600031904122785E-1,
        -1.615753718733365076637E1,
        -7.500855792314704667340E1,
        -1.228866684490136173410E2,
        -6.485021904942025371773E1,
    ];
    const Q: [f64; 5] = [
        2.485846490142306297962E1,
        1.650270098316988542046E2,
        4.328810604912902668951E2,
        4.853903996359136964868E2,
        1.945506571482613964425E2,
    ];
    const T3P8: f64 = 2.414_213_562_373_095; // tan 3π/8
    const MOREBITS: f64 = 6.123233995736765886130E-17; // π/2 − fl(π/2)
    let big = a > T3P8 * b;
    let mid = a > 0.66 * b;
    // reduced argument r = num/den and the base angle (high and low parts)
    let num = if big {
        -b
    } else if mid {
        a - b
    } else {
        a
    };
    let den = if big {
        a
    } else if mid {
        a + b
    } else {
        b
    };
    let base = if big {
        std::f64::consts::FRAC_PI_2
    } else if mid {
        std::f64::consts::FRAC_PI_4
    } else {
        0.0
    };
    let low = if big {
        MOREBITS
    } else if mid {
        0.5 * MOREBITS
    } else {
        0.0
    };
    let r = num / den;
    let z = r * r;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    base + ((r * z * (p / q) + low) + r)
}

/// sign with sign(0) = 0.
#[inline(always)]
pub fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles of one sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn atan_agrees_with_libm_to_two_ulp() {
        // dense grid over [0, 8] (all three reduction ranges and their edges), a log grid
        // from 1e-300 to 1e300, exact points, and the sign
        let mut worst = 0;
        let mut check = |x: f64| {
            let (a, b) = (atan(x), x.atan());
            assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "x = {x}");
            worst = worst.max(ulps(a, b));
            assert!(ulps(a, b) <= 2, "x = {x:e}: {a:e} vs libm {b:e}");
            assert_eq!(atan(-x), -a);
        };
        for k in 0..=800_000 {
            check(k as f64 * 1e-5);
        }
        for k in -6000..=6000 {
            check(10f64.powf(k as f64 * 0.05));
        }
        for x in [
            0.66,
            0.66f64.next_up(),
            2.414_213_562_373_095,
            1.0,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            check(x);
        }
        assert_eq!(atan(0.0), 0.0);
        assert_eq!(atan(1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(atan(f64::INFINITY), std::f64::consts::FRAC_PI_2);
        assert!(worst <= 2);
    }

    #[test]
    fn atan_ratio_agrees_with_libm_atan2_to_two_ulp() {
        // angles over the quarter plane, including the axes, at tiny to huge magnitudes
        for &m in &[1e-300, 1e-150, 1e-8, 1.0, 3.7, 1e8, 1e150, 1e300] {
            for k in 0..=20_000 {
                let th = k as f64 * std::f64::consts::FRAC_PI_2 / 20_000.0;
                let (a, b) = (m * th.sin(), m * th.cos());
                let (x, y) = (atan_ratio(a, b), a.atan2(b));
                assert!(ulps(x, y) <= 2, "a = {a:e}, b = {b:e}: {x:e} vs {y:e}");
            }
            assert_eq!(atan_ratio(m, 0.0), std::f64::consts::FRAC_PI_2);
            assert_eq!(atan_ratio(0.0, m), 0.0);
        }
    }

    #[test]
    fn dcm_is_orthonormal_and_matches_single_rotations() {
        let t = dcm_body_to_ned(0.3, -0.4, 2.0);
        let e = t.transpose() * t - M3::identity();
        assert!(e.norm() < 1e-14);
        // Pure pitch up: body x axis points up (negative z) in NED.
        let t = dcm_body_to_ned(0.0, 0.5, 0.0);
        let x_b = t * V3::x();
        assert!((x_b.z + 0.5f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn euler_rates_match_finite_difference_of_dcm() {
        // d/dt T = T [ω]x  must hold with (φ̇, θ̇, ψ̇) from euler_rates.
        let (phi, theta, psi) = (0.2, 0.3, -1.0);
        let w = V3::new(0.1, -0.2, 0.3);
        let r = euler_rates(phi, theta, &w);
        let h = 1e-6;
        let tp = dcm_body_to_ned(phi + h * r.x, theta + h * r.y, psi + h * r.z);
        let tm = dcm_body_to_ned(phi - h * r.x, theta - h * r.y, psi - h * r.z);
        let tdot = (tp - tm) / (2.0 * h);
        let t = dcm_body_to_ned(phi, theta, psi);
        let wx = M3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
        assert!((tdot - t * wx).norm() < 1e-8);
    }
}
