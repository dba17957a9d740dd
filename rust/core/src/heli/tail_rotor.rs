//! Tail rotor: closed-form (Bailey) thrust with δ3 pitch–cone coupling, cant, fin
//! blockage, and one Pitt–Peters uniform inflow state (`docs/physics-sm1.md` §5).
//!
//! Geometry and signs (body axes, x forward, y right, z down):
//! - Thrust direction n_T = (0, cos Γ, −sin Γ): right and up (cant Γ = 20°).
//! - Hub velocity relative to the air v = v_b + ω × r_TR; μ_z = −(v·n_T)/(Ω_T R_T)
//!   (μ_z < 0 when the hub moves along the thrust), μ² = (|v|² − (v·n_T)²)/(Ω_T R_T)².
//! - ν is the induced inflow ratio, positive against n_T (air pushed to the left); λ =
//!   μ_z − ν is the flow ratio along n_T, negative in normal operation.
//! - Pitch: the collective input `theta75` is the blade pitch at 0.75 R from the controls,
//!   *before* the δ3 coupling; the Bailey polynomials use the pitch at the centre,
//!   θ_0 = θ_75 − 0.75 θ_tw + bias − tan δ3·β_0 with β_0 = K_β·T_rotor (GenHel).
//!   Because C_T is linear in θ_0 and T = C_T ρπR²(ΩR)², the coupling is solved exactly:
//!   C_T = G(λ b1 + θ_a b2 + θ_tw b3)/(1 + G b2 tan δ3 K_β ρπR²(ΩR)²),
//!   G = aσ/2, θ_a = θ_75 − 0.75 θ_tw + bias,
//!   b1 = B²/2 + μ²/4, b2 = B³/3 + Bμ²/2, b3 = B⁴/4 + B²μ²/4.
//! - Inflow (Pitt–Peters uniform mode, τ = Ω_T t): M dν/dτ + 2 V_T ν = C_T,
//!   V_T = √(μ² + (ν − μ_z)²), M = 8/(3π); steady state = momentum theory. C_T here is
//!   the rotor's own thrust; the fin blockage f_blk (0.9 in hover, (1 − 0.9)(V/30 kt)² +
//!   0.9 below 30 kt, then 1) scales only the force passed to the airframe, as in GenHel.
//! - Torque: C_Q = (ν − μ_z) C_T + (σ/8) C̄_d (1 + 3μ²) (induced and climb power plus
//!   profile power including the profile H-force term), with the profile drag polynomial
//!   C_d(α) = δ0 + δ1 α + δ2 α² averaged exactly over the hover blade,
//!   C̄_d = 4∫₀¹ r³ C_d(θ_0 + θ_tw r + λ/r) dr (closed form below). The in-plane profile
//!   H-force σ C̄_d μ/4 · ρπR²(ΩR)² acts against the in-plane hub velocity.
//! - Torque reaction: the aerodynamic torque on the rotor opposes its rotation, so the
//!   moment on the aircraft is −Q ω̂_TR, with ω̂_TR = `rotation_sign`·n_T. `rotation_sign`
//!   = +1 is the tail rotor turning with its top blades moving aft (angular velocity along
//!   +n_T); −1 is J-GenHel's choice (+Q along n_T). The UH-60A's sense was not found in a
//!   source; top-blade-aft is the sense Prouty recommends and most modern designs use
//!   (E, recalled, unverified).

use crate::math::V3;
use std::f64::consts::PI;

/// Tail-rotor parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TailRotorParams {
    /// Radius R_T [m].
    pub radius: f64,
    /// Rotor speed Ω_T [rad/s].
    pub omega: f64,
    /// Solidity σ [-].
    pub solidity: f64,
    /// Blade lift slope a [1/rad].
    pub lift_slope: f64,
    /// Tip-loss factor B [-] (lift inboard of B·R only).
    pub tip_loss: f64,
    /// Linear twist θ_tw, tip minus centre [rad] (negative washout).
    pub twist: f64,
    /// Pitch–flap coupling angle δ3 [rad].
    pub delta3: f64,
    /// Cant angle Γ [rad] (thrust tilted up from the body y axis).
    pub cant: f64,
    /// Hub from the CG, body axes [m].
    pub position: V3,
    /// Profile drag polynomial C_d = cd0 + cd1 α + cd2 α² (α [rad]).
    pub cd0: f64,
    pub cd1: f64,
    pub cd2: f64,
    /// Coning per unit rotor thrust K_β [rad/N].
    pub k_beta: f64,
    /// Pitch added to the collective input [rad] (J-GenHel adds 5° to its mixer output).
    pub rigging_bias: f64,
    /// Fin blockage factor in hover [-] and the airspeed where it reaches 1 [kt].
    pub blockage_hover: f64,
    pub blockage_speed_kt: f64,
    /// +1: rotor angular velocity along +n_T (top blades moving aft); −1: along −n_T.
    pub rotation_sign: f64,
    /// Apparent-mass coefficient of the inflow equation (8/(3π) for Pitt–Peters).
    pub apparent_mass: f64,
}

impl TailRotorParams {
    /// Thrust direction n_T = (0, cos Γ, −sin Γ), body axes.
    pub fn thrust_dir(&self) -> V3 {
        TailTrig::new(self).thrust_dir
    }

    /// Tip speed Ω_T R_T [m/s].
    pub fn tip_speed(&self) -> f64 {
        self.omega * self.radius
    }

    /// Thrust per unit C_T at density `rho`: ρπR²(ΩR)² [N].
    pub fn thrust_scale(&self, rho: f64) -> f64 {
        let vt = self.tip_speed();
        rho * PI * self.radius * self.radius * vt * vt
    }

    /// Fin blockage factor at airspeed `speed_kt` [kt].
    pub fn blockage(&self, speed_kt: f64) -> f64 {
        let v = speed_kt.abs();
        if v < self.blockage_speed_kt {
            let r = v / self.blockage_speed_kt;
            (1.0 - self.blockage_hover) * r * r + self.blockage_hover
        } else {
            1.0
        }
    }
}

/// Pitch at the centre [rad] from the pitch at 0.75 R, linear twist `twist` [rad].
pub fn theta_centre_from_75(theta75: f64, twist: f64) -> f64 {
    theta75 - 0.75 * twist
}

/// Pitch at 0.75 R [rad] from the pitch at the centre.
pub fn theta_75_from_centre(theta_centre: f64, twist: f64) -> f64 {
    theta_centre + 0.75 * twist
}

/// Tail-rotor loads and inflow derivative.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TailRotorOut {
    /// Force on the aircraft, body axes [N] (blocked thrust along n_T plus the H-force).
    pub force: V3,
    /// Moment about the CG, body axes [N m] (r_TR × force plus the torque reaction).
    pub moment: V3,
    /// Net thrust along n_T after fin blockage [N].
    pub thrust: f64,
    /// Rotor thrust before blockage [N] (drives the inflow and the coning).
    pub rotor_thrust: f64,
    /// Aerodynamic torque on the rotor [N m] (positive opposes its rotation).
    pub torque: f64,
    /// Shaft power Q Ω_T [W].
    pub power: f64,
    /// dν/dt [1/s].
    pub nu_dot: f64,
    /// Rotor thrust and torque coefficients [-].
    pub ct: f64,
    pub cq: f64,
    /// Effective pitch at the centre after bias and δ3 [rad].
    pub theta_centre: f64,
    /// Advance ratios μ (in-plane) and μ_z (along −n_T) [-].
    pub mu: f64,
    pub mu_z: f64,
    /// Fin blockage factor applied [-].
    pub blockage: f64,
}

/// The tail rotor's constant trigonometry: the thrust direction n_T = (0, cos Γ, −sin Γ)
/// and tan δ3, from the cant Γ and δ3 (computed once at model build, see
/// [`super::model::HeliConsts`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TailTrig {
    cant: f64,
    delta3: f64,
    pub thrust_dir: V3,
    pub tan_delta3: f64,
}

impl TailTrig {
    pub fn new(p: &TailRotorParams) -> Self {
        let (s, c) = p.cant.sin_cos();
        TailTrig {
            cant: p.cant,
            delta3: p.delta3,
            thrust_dir: V3::new(0.0, c, -s),
            tan_delta3: p.delta3.tan(),
        }
    }

    /// Whether these are the values for `p` (its angles unchanged since).
    #[inline]
    pub fn is_for(&self, p: &TailRotorParams) -> bool {
        self.cant.to_bits() == p.cant.to_bits() && self.delta3.to_bits() == p.delta3.to_bits()
    }
}

/// Disc kinematics: (n_T, hub velocity, μ², μ_z).
#[inline]
fn kinematics(v_b: &V3, omega_b: &V3, p: &TailRotorParams, trig: &TailTrig) -> (V3, V3, f64, f64) {
    let n = trig.thrust_dir;
    let v = v_b + omega_b.cross(&p.position);
    let vt = p.tip_speed();
    let vn = v.dot(&n);
    let mu2 = (v.norm_squared() - vn * vn).max(0.0) / (vt * vt);
    (n, v, mu2, -vn / vt)
}

/// C_T = c0 + c1·λ (δ3 solved), and the centre pitch before the δ3 term.
#[inline]
fn ct_coeffs(
    mu2: f64,
    theta75: f64,
    rho: f64,
    p: &TailRotorParams,
    trig: &TailTrig,
) -> (f64, f64, f64, f64) {
    let b = p.tip_loss;
    let b2 = b * b;
    let c1 = b2 / 2.0 + mu2 / 4.0;
    let c2 = b2 * b / 3.0 + b * mu2 / 2.0;
    let c3 = b2 * b2 / 4.0 + b2 * mu2 / 4.0;
    let g = 0.5 * p.lift_slope * p.solidity;
    let kappa = trig.tan_delta3 * p.k_beta;
    let theta_a = theta_centre_from_75(theta75, p.twist) + p.rigging_bias;
    let den = 1.0 + g * c2 * kappa * p.thrust_scale(rho);
    (
        g * (theta_a * c2 + p.twist * c3) / den,
        g * c1 / den,
        theta_a,
        kappa,
    )
}

/// Tail-rotor loads at aircraft velocity `v_b` relative to the air (body axes [m/s]; pass
/// [`super::airframe::tail_rotor_air_velocity`] to include the tail interference), body
/// rates `omega_b` [rad/s], collective pitch at 0.75 R `theta75` [rad] (before δ3),
/// inflow state `nu` [-], density `rho` [kg/m³] and airspeed `speed_kt` [kt] (for the
/// fin blockage; GenHel uses √(u² + w²)).
pub fn tail_rotor(
    v_b: &V3,
    omega_b: &V3,
    theta75: f64,
    nu: f64,
    rho: f64,
    speed_kt: f64,
    p: &TailRotorParams,
) -> TailRotorOut {
    tail_rotor_with(
        v_b,
        omega_b,
        theta75,
        nu,
        rho,
        speed_kt,
        p,
        &TailTrig::new(p),
    )
}

/// As [`tail_rotor`], with the constant trigonometry `trig` of `p` given.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn tail_rotor_with(
    v_b: &V3,
    omega_b: &V3,
    theta75: f64,
    nu: f64,
    rho: f64,
    speed_kt: f64,
    p: &TailRotorParams,
    trig: &TailTrig,
) -> TailRotorOut {
    let (n, v, mu2, mu_z) = kinematics(v_b, omega_b, p, trig);
    let (c0, c1, theta_a, kappa) = ct_coeffs(mu2, theta75, rho, p, trig);
    let lam = mu_z - nu;
    let ct = c0 + c1 * lam;
    let kt = p.thrust_scale(rho);
    let rotor_thrust = ct * kt;
    let theta_c = theta_a - kappa * rotor_thrust;
    let blockage = p.blockage(speed_kt);
    let thrust = blockage * rotor_thrust;

    let vt_flow = (mu2 + (nu - mu_z) * (nu - mu_z)).sqrt();
    let nu_dot = p.omega * (ct - 2.0 * vt_flow * nu) / p.apparent_mass;

    let cd_mean = mean_profile_drag(theta_c, p.twist, lam, p);
    let cq = -lam * ct + p.solidity / 8.0 * cd_mean * (1.0 + 3.0 * mu2);
    let torque = cq * kt * p.radius;
    let power = torque * p.omega;

    let mu = mu2.sqrt();
    let v_ip = v - v.dot(&n) * n;
    let vip = v_ip.norm();
    let h_force = if vip > 0.0 {
        (-(p.solidity * cd_mean * mu / 4.0) * kt / vip) * v_ip
    } else {
        V3::zeros()
    };
    let force = thrust * n + h_force;
    let moment = p.position.cross(&force) - (p.rotation_sign * torque) * n;
    TailRotorOut {
        force,
        moment,
        thrust,
        rotor_thrust,
        torque,
        power,
        nu_dot,
        ct,
        cq,
        theta_centre: theta_c,
        mu,
        mu_z,
        blockage,
    }
}

/// C̄_d = 4∫₀¹ r³ C_d(α(r)) dr with α = θ_c + θ_tw r + λ/r (hover blade, uniform inflow).
#[inline]
fn mean_profile_drag(theta_c: f64, twist: f64, lam: f64, p: &TailRotorParams) -> f64 {
    let (tc, tt, l) = (theta_c, twist, lam);
    let i1 = tc / 4.0 + tt / 5.0 + l / 3.0;
    let i2 = tc * tc / 4.0
        + tt * tt / 6.0
        + l * l / 2.0
        + 0.4 * tc * tt
        + 2.0 * tc * l / 3.0
        + 0.5 * tt * l;
    4.0 * (p.cd0 / 4.0 + p.cd1 * i1 + p.cd2 * i2)
}

/// Steady inflow ratio ν [-]: a root of 2ν√(μ² + (ν − μ_z)²) = C_T(ν) (momentum theory with
/// the blade-element C_T, δ3 included). Unique outside descent along −n_T; in vortex-ring
/// conditions one of the roots. For trim initial guesses; not allocation- or speed-critical.
pub fn tail_rotor_steady_inflow(
    v_b: &V3,
    omega_b: &V3,
    theta75: f64,
    rho: f64,
    p: &TailRotorParams,
) -> f64 {
    let trig = TailTrig::new(p);
    let (_, _, mu2, mu_z) = kinematics(v_b, omega_b, p, &trig);
    let (c0, c1, _, _) = ct_coeffs(mu2, theta75, rho, p, &trig);
    // f(ν) = 2ν V_T(ν) − C_T(ν), C_T = c0 + c1(μ_z − ν).
    let f = |nu: f64| 2.0 * nu * (mu2 + (nu - mu_z) * (nu - mu_z)).sqrt() - c0 - c1 * (mu_z - nu);
    let f0 = f(0.0);
    if f0 == 0.0 {
        return 0.0;
    }
    let dir = if f0 < 0.0 { 1.0 } else { -1.0 };
    let (mut lo, mut hi) = (0.0, dir * 0.01);
    let mut k = 0;
    while f(hi) * f0 > 0.0 && k < 200 {
        lo = hi;
        hi *= 2.0;
        k += 1;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) * f0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if (hi - lo).abs() < 1e-15 {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LBF: f64 = 4.448222;

    fn uh60() -> TailRotorParams {
        TailRotorParams {
            radius: 1.676,
            omega: 124.62,
            solidity: 0.1875,
            lift_slope: 5.73,
            tip_loss: 0.92,
            twist: (-18.0f64).to_radians(),
            delta3: 35f64.to_radians(),
            cant: 20f64.to_radians(),
            position: V3::new(
                -(732.0 - 358.0) * 0.0254,
                14.0 * 0.0254,
                -(324.7 - 248.2) * 0.0254,
            ),
            cd0: 0.0087,
            cd1: -0.0216,
            cd2: 0.4,
            k_beta: 0.001455f64.to_radians() / LBF,
            rigging_bias: 0.0,
            blockage_hover: 0.9,
            blockage_speed_kt: 30.0,
            rotation_sign: 1.0,
            apparent_mass: 8.0 / (3.0 * PI),
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    /// Integrate the inflow ODE (RK4) from ν = 0.01 until steady.
    fn settle(v_b: V3, theta75: f64, speed_kt: f64, p: &TailRotorParams) -> f64 {
        let dt = 1e-4;
        let mut nu = 0.01;
        let d = |nu: f64| tail_rotor(&v_b, &V3::zeros(), theta75, nu, 1.225, speed_kt, p).nu_dot;
        for _ in 0..20_000 {
            let k1 = d(nu);
            let k2 = d(nu + 0.5 * dt * k1);
            let k3 = d(nu + 0.5 * dt * k2);
            let k4 = d(nu + dt * k3);
            nu += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        nu
    }

    #[test]
    fn hover_inflow_settles_to_momentum_theory() {
        let p = uh60();
        let th = 15f64.to_radians();
        let nu = settle(V3::zeros(), th, 0.0, &p);
        let o = tail_rotor(&V3::zeros(), &V3::zeros(), th, nu, 1.225, 0.0, &p);
        assert!(o.ct > 0.0);
        assert!(
            close(nu, (o.ct / 2.0).sqrt(), 1e-9),
            "ν {nu} vs √(C_T/2) {}",
            (o.ct / 2.0).sqrt()
        );
        assert!(o.nu_dot.abs() < 1e-8);
        // The steady solver finds the same root.
        let nu_s = tail_rotor_steady_inflow(&V3::zeros(), &V3::zeros(), th, 1.225, &p);
        assert!(close(nu, nu_s, 1e-9));
        // C_T is the Bailey expression at this ν with the δ3-coupled pitch.
        let b = p.tip_loss;
        let bailey = 0.5
            * p.lift_slope
            * p.solidity
            * (-nu * b * b / 2.0 + o.theta_centre * b.powi(3) / 3.0 + p.twist * b.powi(4) / 4.0);
        assert!(close(o.ct, bailey, 1e-12));
        // Thrust = momentum thrust × blockage: 2ρA(νΩR)² · 0.9.
        let vi = nu * p.tip_speed();
        let a = PI * p.radius * p.radius;
        assert!(close(o.thrust, 0.9 * 2.0 * 1.225 * a * vi * vi, 1e-9));
        assert!(close(
            o.theta_centre,
            th + 0.75 * 18f64.to_radians() - p.delta3.tan() * p.k_beta * o.rotor_thrust,
            1e-12
        ));
    }

    #[test]
    fn forward_flight_inflow_is_lower_than_hover() {
        let p = uh60();
        let th = 10f64.to_radians();
        let nh = tail_rotor_steady_inflow(&V3::zeros(), &V3::zeros(), th, 1.225, &p);
        let v = V3::new(60.0, 0.0, 0.0);
        let nf = tail_rotor_steady_inflow(&v, &V3::zeros(), th, 1.225, &p);
        assert!(nf > 0.0 && nf < 0.6 * nh);
        let o = tail_rotor(&v, &V3::zeros(), th, nf, 1.225, 117.0, &p);
        assert!(o.nu_dot.abs() < 1e-6);
        assert!(close(
            o.ct,
            2.0 * nf * (o.mu * o.mu + (nf - o.mu_z).powi(2)).sqrt(),
            1e-9
        ));
        assert!(o.blockage == 1.0);
        // Edgewise flow: μ = 60/(Ω R), H-force aft.
        assert!(close(o.mu, 60.0 / p.tip_speed(), 1e-12));
        assert!(o.force.x < 0.0);
    }

    #[test]
    fn thrust_rises_with_pitch_and_delta3_lowers_the_slope() {
        let p = uh60();
        let mut p0 = p;
        p0.delta3 = 0.0;
        let thrust = |th_deg: f64, p: &TailRotorParams| {
            let th = th_deg.to_radians();
            let nu = tail_rotor_steady_inflow(&V3::zeros(), &V3::zeros(), th, 1.225, p);
            tail_rotor(&V3::zeros(), &V3::zeros(), th, nu, 1.225, 0.0, p).thrust
        };
        let mut last = f64::NEG_INFINITY;
        for th in [4.0, 8.0, 12.0, 16.0, 20.0] {
            let t = thrust(th, &p);
            assert!(t > last);
            last = t;
        }
        let s = thrust(13.0, &p) - thrust(11.0, &p);
        let s0 = thrust(13.0, &p0) - thrust(11.0, &p0);
        assert!(s > 0.0 && s < 0.9 * s0, "slope {s} vs {s0} without δ3");
        // At fixed inflow the reduction is exactly 1/(1 + G b2 tanδ3 K_β ρπR²(ΩR)²).
        let o = |p: &TailRotorParams, th: f64| {
            tail_rotor(&V3::zeros(), &V3::zeros(), th, 0.05, 1.225, 0.0, p).ct
        };
        let r = (o(&p, 0.2) - o(&p, 0.1)) / (o(&p0, 0.2) - o(&p0, 0.1));
        let g = 0.5 * p.lift_slope * p.solidity;
        let b2 = p.tip_loss.powi(3) / 3.0;
        let want = 1.0 / (1.0 + g * b2 * p.delta3.tan() * p.k_beta * p.thrust_scale(1.225));
        assert!(close(r, want, 1e-12));
    }

    #[test]
    fn power_exceeds_induced_power() {
        let p = uh60();
        for th_deg in [2.0, 8.0, 15.0, 22.0] {
            for v in [
                V3::zeros(),
                V3::new(20.0, 0.0, 0.0),
                V3::new(70.0, -3.0, 2.0),
            ] {
                let th = f64::to_radians(th_deg);
                let nu = tail_rotor_steady_inflow(&v, &V3::zeros(), th, 1.225, &p);
                let kt = v.norm() / 0.514444;
                let o = tail_rotor(&v, &V3::zeros(), th, nu, 1.225, kt, &p);
                assert!(close(o.power, o.torque * p.omega, 1e-14));
                let induced = o.rotor_thrust * nu * p.tip_speed();
                if o.mu_z.abs() < 1e-12 {
                    assert!(o.power > induced && o.power >= o.thrust * nu * p.tip_speed());
                }
                // Profile part positive: C_d > 0 for this polynomial.
                assert!(o.cq - (nu - o.mu_z) * o.ct > 0.0);
            }
        }
    }

    #[test]
    fn mean_profile_drag_matches_quadrature() {
        let p = uh60();
        let (tc, tt, l) = (0.35, p.twist, -0.07);
        let n = 200_000;
        let mut s = 0.0;
        for k in 0..n {
            let r = (k as f64 + 0.5) / n as f64;
            let a = tc + tt * r + l / r;
            s += r.powi(3) * (p.cd0 + p.cd1 * a + p.cd2 * a * a) / n as f64;
        }
        assert!(close(mean_profile_drag(tc, tt, l, &p), 4.0 * s, 1e-6));
    }

    #[test]
    fn loads_directions_and_torque_reaction() {
        let p = uh60();
        let th = 12f64.to_radians();
        let nu = tail_rotor_steady_inflow(&V3::zeros(), &V3::zeros(), th, 1.225, &p);
        let o = tail_rotor(&V3::zeros(), &V3::zeros(), th, nu, 1.225, 0.0, &p);
        let n = p.thrust_dir();
        assert!(o.force.y > 0.0 && o.force.z < 0.0); // right and up
        assert!(close(
            o.force.z / o.force.y,
            -(20f64.to_radians().tan()),
            1e-12
        ));
        // Tail behind the CG pushed right: nose-left yaw.
        assert!(o.moment.z < 0.0);
        let m_arm = p.position.cross(&o.force);
        assert!(close((o.moment - m_arm).dot(&n), -o.torque, 1e-12));
        let mut pj = p;
        pj.rotation_sign = -1.0;
        let oj = tail_rotor(&V3::zeros(), &V3::zeros(), th, nu, 1.225, 0.0, &pj);
        assert!(close((oj.moment - m_arm).dot(&n), o.torque, 1e-12));
        // Moving along the thrust (μ_z < 0) lowers the thrust at the same ν.
        let o2 = tail_rotor(&(5.0 * n), &V3::zeros(), th, nu, 1.225, 0.0, &p);
        assert!(o2.mu_z < 0.0 && o2.thrust < o.thrust);
        // Yaw rate: r > 0 moves the tail to the left, against n_T → μ_z > 0.
        let o3 = tail_rotor(
            &V3::zeros(),
            &V3::new(0.0, 0.0, 0.5),
            th,
            nu,
            1.225,
            0.0,
            &p,
        );
        assert!(o3.mu_z > 0.0 && o3.thrust > o.thrust);
    }

    #[test]
    fn blockage_schedule() {
        let p = uh60();
        assert_eq!(p.blockage(0.0), 0.9);
        assert!(close(p.blockage(15.0), 0.925, 1e-12));
        assert_eq!(p.blockage(30.0), 1.0);
        assert_eq!(p.blockage(100.0), 1.0);
    }

    #[test]
    fn pitch_conversions_round_trip() {
        let tw = (-18f64).to_radians();
        let t = 0.2;
        assert!(close(
            theta_75_from_centre(theta_centre_from_75(t, tw), tw),
            t,
            1e-15
        ));
        assert!(theta_centre_from_75(t, tw) > t);
    }

    #[test]
    fn hover_magnitudes_for_the_record() {
        // Hilbert's hover trim θ_TR,0.75 = 9.48° (NASA TM-85890 Table 4): thrust with and without
        // the coupling and the J-GenHel bias. Printed for the parameter file; the only
        // assertion is a broad plausibility band (1–12 kN).
        let p = uh60();
        for (d3, bias) in [(35.0, 0.0), (35.0, 5.0), (0.0, 0.0)] {
            let mut q = p;
            q.delta3 = f64::to_radians(d3);
            q.rigging_bias = f64::to_radians(bias);
            let th = 9.48f64.to_radians();
            let nu = tail_rotor_steady_inflow(&V3::zeros(), &V3::zeros(), th, 1.225, &q);
            let o = tail_rotor(&V3::zeros(), &V3::zeros(), th, nu, 1.225, 0.0, &q);
            println!(
                "δ3 {d3}°, bias {bias}°: T = {:.0} N, ν = {:.4}, P = {:.0} kW, θ_c = {:.2}°",
                o.thrust,
                nu,
                o.power / 1e3,
                o.theta_centre.to_degrees()
            );
            assert!(o.thrust > 1000.0 && o.thrust < 12000.0);
        }
    }
}
