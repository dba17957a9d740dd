//! Towed sonar body (seed eq. 2): rigid body, six hydrodynamic elements, weight and
//! buoyancy at the CG, cable tension at the joint.
//!
//! State (12): u_b, v_b, w_b [m/s] CG velocity in body axes; p_b, q_b, r_b [rad/s];
//! phi, theta, psi [rad]; x_e, y_e, z_e [m] CG position in NED.
use crate::cable::Env;
use crate::math::{dcm_from_sin_cos, euler_rates_sin_cos, put3, v3, M3, V3};
use crate::rk4::OdeSystem;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceKind {
    /// Horizontal, with the variable incidence θ_w added.
    Wing,
    /// Horizontal tailplane.
    Horizontal,
    /// Vertical fin.
    Vertical,
}

/// One lifting surface: centre of pressure in body axes [m], area [m²], aspect ratio of
/// the surface it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct Surface {
    pub position: V3,
    pub area: f64,
    pub aspect_ratio: f64,
    pub kind: SurfaceKind,
}

/// Sonar parameters. `inertia_inv` must be the inverse of `inertia` (built by [`crate::config::Sonar::params`]).
#[derive(Debug, Clone)]
pub struct SonarParams {
    /// Mass [kg].
    pub mass: f64,
    /// Inertia tensor about the CG, body axes [kg m²].
    pub inertia: M3,
    pub inertia_inv: M3,
    /// Displaced volume [m³].
    pub volume: f64,
    /// Fuselage diameter [m] (drag reference and submergence transition).
    pub diameter: f64,
    /// Joint position r_JL in body axes [m].
    pub joint: V3,
    /// Fuselage drag coefficient on the cross-section.
    pub body_cd: f64,
    /// Section zero-lift drag coefficient.
    pub cd0: f64,
    /// Lift slope [1/rad].
    pub lift_slope: f64,
    /// Oswald factor.
    pub oswald: f64,
    /// Start of the stall blend [rad] and its width [rad].
    pub stall_angle: f64,
    pub stall_blend: f64,
    pub surfaces: Vec<Surface>,
}

/// Section lift and drag coefficients at incidence `alpha` [rad]: linear lift with a
/// parabolic polar, blended by a smoothstep past stall into the flat plate.
#[inline]
pub fn polar(alpha: f64, aspect_ratio: f64, p: &SonarParams) -> (f64, f64) {
    polar_sin_cos(alpha, alpha.sin_cos(), aspect_ratio, p)
}

/// [`polar`] with sin α and cos α given (flat plate: C_L = sin 2α, C_D = cd0 + 2 sin²α).
#[inline(always)]
fn polar_sin_cos(
    alpha: f64,
    (sa, ca): (f64, f64),
    aspect_ratio: f64,
    p: &SonarParams,
) -> (f64, f64) {
    let xs = ((alpha.abs() - p.stall_angle) / p.stall_blend).clamp(0.0, 1.0);
    let s = xs * xs * (3.0 - 2.0 * xs);
    let cl_lin = p.lift_slope * alpha;
    let cl = (1.0 - s) * cl_lin + s * 2.0 * sa * ca;
    let k = 1.0 / (std::f64::consts::PI * aspect_ratio * p.oswald);
    let cd = p.cd0 + (1.0 - s) * k * cl_lin * cl_lin + s * 2.0 * sa * sa;
    (cl, cd)
}

/// Incidence α = atan(num/den) ∈ [−π/2, π/2] of the velocity (den, num) in a surface's
/// plane, with its sine and cosine from the components (no trigonometric call):
/// cos α = |den|/|v|, sin α = ±num/|v| (den = 0: α = ±π/2 by the sign of num). `vv` = |v| > 0.
#[inline(always)]
fn incidence(num: f64, den: f64, vv: f64) -> (f64, (f64, f64)) {
    // atan(|num|/|den|) with the sign of num/den (den = 0: ±π/2 from num; num = 0: 0)
    let sgn = if den >= 0.0 { 1.0 } else { -1.0 };
    let a = (num.abs() / den.abs()).atan();
    let a = if (num < 0.0) != (den < 0.0) { -a } else { a };
    let inv = 1.0 / vv;
    (a, (sgn * num * inv, den.abs() * inv))
}

/// Hydrodynamic force and moment about the CG, body axes, for velocity relative to the
/// water `vr` [m/s], body rates `w` [rad/s], fluid density `rho`, wing incidence `theta_w`.
pub fn hydrodynamics(vr: &V3, w: &V3, rho: f64, theta_w: f64, p: &SonarParams) -> (V3, V3) {
    let s_body = std::f64::consts::PI * p.diameter * p.diameter / 4.0;
    let mut f = vr * (-0.5 * rho * p.body_cd * s_body * vr.norm());
    let mut m = V3::zeros();
    let (sw, cw) = theta_w.sin_cos();
    for srf in &p.surfaces {
        let vk = vr + w.cross(&srf.position);
        let fk = match srf.kind {
            SurfaceKind::Wing | SurfaceKind::Horizontal => {
                let vv = (vk.x * vk.x + vk.z * vk.z).sqrt();
                if vv == 0.0 {
                    continue;
                }
                let (mut a, (mut sa, mut ca)) = incidence(vk.z, vk.x, vv);
                if srf.kind == SurfaceKind::Wing {
                    // α + θ_w, its sine and cosine by the angle-sum formulas
                    a += theta_w;
                    (sa, ca) = (sa * cw + ca * sw, ca * cw - sa * sw);
                }
                let (cl, cd) = polar_sin_cos(a, (sa, ca), srf.aspect_ratio, p);
                let c = 0.5 * rho * srf.area * vv;
                V3::new(
                    c * (cl * vk.z - cd * vk.x),
                    0.0,
                    c * (-cl * vk.x - cd * vk.z),
                )
            }
            SurfaceKind::Vertical => {
                let vv = (vk.x * vk.x + vk.y * vk.y).sqrt();
                if vv == 0.0 {
                    continue;
                }
                let (b, sc) = incidence(vk.y, vk.x, vv);
                let (cl, cd) = polar_sin_cos(b, sc, srf.aspect_ratio, p);
                let c = 0.5 * rho * srf.area * vv;
                V3::new(
                    c * (cl * vk.y - cd * vk.x),
                    c * (-cl * vk.x - cd * vk.y),
                    0.0,
                )
            }
        };
        f += fk;
        m += srf.position.cross(&fk);
    }
    (f, m)
}

/// The sonar's attitude and joint kinematics at one state: (sin, cos) of φ, θ, ψ, the
/// body-to-NED DCM and the joint's position and velocity in NED. Computed once per
/// right-hand side and shared by the cable's bottom end and the sonar's equations.
#[derive(Debug, Clone, Copy)]
pub struct SonarKin {
    pub sc_phi: (f64, f64),
    pub sc_theta: (f64, f64),
    pub dcm: M3,
    pub joint_r: V3,
    pub joint_v: V3,
}

/// [`SonarKin`] of the sonar state `x` (12).
#[inline]
pub fn sonar_kinematics(x: &[f64], p: &SonarParams) -> SonarKin {
    let (sc_phi, sc_theta) = (x[6].sin_cos(), x[7].sin_cos());
    let t_il = dcm_from_sin_cos(sc_phi, sc_theta, x[8].sin_cos());
    let v = v3(x, 0);
    let w = v3(x, 3);
    let r = v3(x, 9);
    SonarKin {
        sc_phi,
        sc_theta,
        dcm: t_il,
        joint_r: r + t_il * p.joint,
        joint_v: t_il * (v + w.cross(&p.joint)),
    }
}

/// Joint position and velocity in NED, and the body-to-NED DCM, from the sonar state.
#[inline]
pub fn joint_motion(x: &[f64], p: &SonarParams) -> (V3, V3, M3) {
    let k = sonar_kinematics(x, p);
    (k.joint_r, k.joint_v, k.dcm)
}

/// Sonar right-hand side. `tension`: force the cable exerts on the joint, NED [N];
/// `current`: water velocity NED [m/s]; `theta_w`: wing incidence [rad].
pub fn sonar_rhs(
    x: &[f64],
    tension: &V3,
    current: &V3,
    theta_w: f64,
    p: &SonarParams,
    env: &Env,
    dx: &mut [f64],
) {
    let k = sonar_kinematics(x, p);
    sonar_rhs_kin(x, &k, tension, current, theta_w, p, env, dx)
}

/// [`sonar_rhs`] with the state's [`SonarKin`] given (bit-identical).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn sonar_rhs_kin(
    x: &[f64],
    kin: &SonarKin,
    tension: &V3,
    current: &V3,
    theta_w: f64,
    p: &SonarParams,
    env: &Env,
    dx: &mut [f64],
) {
    let t_il = kin.dcm;
    let t_li = t_il.transpose();
    let v = v3(x, 0);
    let w = v3(x, 3);
    let z = x[11];
    let sub = (z / p.diameter + 0.5).clamp(0.0, 1.0);
    let rho = sub * env.rho_water + (1.0 - sub) * env.rho_air;

    let vr = v - t_li * current;
    let (fh, mh) = hydrodynamics(&vr, &w, rho, theta_w, p);
    let g_b = t_li * V3::new(0.0, 0.0, env.gravity);
    let t_b = t_li * tension;
    let force = fh + g_b * (p.mass - rho * p.volume) + t_b;
    let moment = mh + p.joint.cross(&t_b);

    let vdot = force / p.mass - w.cross(&v);
    let wdot = p.inertia_inv * (moment - w.cross(&(p.inertia * w)));
    let edot = euler_rates_sin_cos(kin.sc_phi, kin.sc_theta, &w);
    let rdot = t_il * v;
    put3(dx, 0, &vdot);
    put3(dx, 3, &wdot);
    put3(dx, 6, &edot);
    put3(dx, 9, &rdot);
}

/// The sonar alone with a constant joint force (zero: no cable).
pub struct SonarSystem {
    pub params: SonarParams,
    pub env: Env,
    pub tension: V3,
    pub current: V3,
    pub theta_w: f64,
}

impl OdeSystem for SonarSystem {
    fn dim(&self) -> usize {
        12
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        sonar_rhs(
            x,
            &self.tension,
            &self.current,
            self.theta_w,
            &self.params,
            &self.env,
            dx,
        );
    }
}
