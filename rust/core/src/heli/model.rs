//! The 25-state UH-60A model (SM1): rigid fuselage, four flapping blades, Pitt–Peters
//! main-rotor inflow, tail rotor with one inflow state, airframe aerodynamics, an external
//! force at the suspension point and a wind (gust) input.
//!
//! State (25): u_b, v_b, w_b [m/s]; p_b, q_b, r_b [rad/s]; phi, theta, psi [rad];
//! x_e, y_e, z_e [m]; beta_dot_1..4 [rad/s]; beta_1..4 [rad]; Psi [rad];
//! nu_0, nu_s, nu_c [-] (main-rotor inflow over ΩR); nu_0_tr [-] (tail-rotor inflow).
//! Controls (4): θ0 (main-rotor collective at the root), A1s, B1s, θ0TR [rad].
//!
//! The body origin is the CG of the non-rotating part (fuselage); the blades' mass and
//! inertia enter through their hinge loads. The fuselage accelerations and the four flap
//! accelerations are coupled linearly; they are solved exactly as one 10 × 10 system whose
//! coefficients come from unit-acceleration evaluations of the inertial loads.
use nalgebra::{SMatrix, SVector};

use super::airframe::{
    airframe_loads_and_tail_velocity, interference_skew, AirframeInput, AirframeParams,
};
use super::main_rotor::{
    pitt_peters, rotor_aero, BladeAero, BladeFrame, BladeKinematics, HubMotion, MainRotorParams,
    RotorBlades, SectionAero,
};
use super::tail_rotor::{tail_rotor_with, TailRotorParams, TailTrig};
#[cfg(test)]
use crate::math::dcm_body_to_ned;
use crate::math::{dcm_from_sin_cos, euler_rates_sin_cos, put3, v3, M3, V3};
use crate::rk4::OdeSystem;

pub const N_STATES: usize = 25;
pub const N_CONTROLS: usize = 4;
/// Number of main-rotor blades: fixed by the state layout (four flap rates and angles).
pub const N_BLADES: usize = 4;
const NB: usize = N_BLADES;

/// Ordered names of the 25 helicopter states.
pub const HELI_STATE_NAMES: [&str; N_STATES] = [
    "u_b",
    "v_b",
    "w_b",
    "p_b",
    "q_b",
    "r_b",
    "phi",
    "theta",
    "psi",
    "x_e",
    "y_e",
    "z_e",
    "beta_dot_1",
    "beta_dot_2",
    "beta_dot_3",
    "beta_dot_4",
    "beta_1",
    "beta_2",
    "beta_3",
    "beta_4",
    "Psi",
    "nu_0",
    "nu_s",
    "nu_c",
    "nu_0_tr",
];

/// Ordered names of the 4 controls.
pub const HELI_CONTROL_NAMES: [&str; N_CONTROLS] = ["theta0_mr", "a1s", "b1s", "theta0_tr"];

/// Index of the first flap rate, flap angle, azimuth and inflow states.
pub const I_BDOT: usize = 12;
pub const I_BETA: usize = 16;
pub const I_PSI: usize = 20;
pub const I_NU: usize = 21;
pub const I_NU_TR: usize = 24;

/// Helicopter parameters.
pub struct HeliParams<A: SectionAero> {
    pub gravity: f64,
    pub rho: f64,
    /// Mass of the non-rotating part [kg] (the whole aircraft less the blades).
    pub fuselage_mass: f64,
    /// Its inertia tensor about its CG, body axes [kg m²] (with Ixz).
    pub inertia: M3,
    pub inertia_inv: M3,
    pub rotor: MainRotorParams,
    pub airfoil: A,
    pub tail: TailRotorParams,
    pub airframe: AirframeParams,
    /// Suspension point r_JB, body axes from the origin [m].
    pub suspension_point: V3,
    /// Collective stick: root collective [rad] at 0 % and at 100 % (stabilator schedule).
    pub collective_range: (f64, f64),
    /// Enable aerodynamics (false: pure rigid-body + blade dynamics, for momentum tests).
    pub aero: bool,
    /// Constants derived from the parameters above ([`HeliParams::derived`]).
    pub consts: HeliConsts,
}

/// The trigonometry of the model's constant angles (shaft tilt, swashplate phase, tail-rotor
/// cant and δ3), computed once at model build by [`HeliParams::derived`]. Each use checks
/// that its angles are still those of the parameters and else computes them again, so a
/// parameter changed after the build (tests do) is never paired with stale values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeliConsts {
    shaft_tilt: f64,
    swashplate_phase: f64,
    /// sin, cos of the shaft tilt and of the swashplate phase.
    tilt_sc: (f64, f64),
    phase_sc: (f64, f64),
    tail: Option<TailTrig>,
}

impl HeliConsts {
    /// Not derived yet: every use computes the values (call [`HeliParams::derived`]).
    pub const UNSET: HeliConsts = HeliConsts {
        shaft_tilt: f64::NAN,
        swashplate_phase: f64::NAN,
        tilt_sc: (f64::NAN, f64::NAN),
        phase_sc: (f64::NAN, f64::NAN),
        tail: None,
    };

    pub fn new(rotor: &MainRotorParams, tail: &TailRotorParams) -> Self {
        HeliConsts {
            shaft_tilt: rotor.shaft_tilt,
            swashplate_phase: rotor.swashplate_phase,
            tilt_sc: rotor.shaft_tilt.sin_cos(),
            phase_sc: rotor.swashplate_phase.sin_cos(),
            tail: Some(TailTrig::new(tail)),
        }
    }

    #[inline]
    fn tilt_sin_cos(&self, r: &MainRotorParams) -> (f64, f64) {
        if self.shaft_tilt.to_bits() == r.shaft_tilt.to_bits() {
            self.tilt_sc
        } else {
            r.shaft_tilt.sin_cos()
        }
    }

    #[inline]
    fn phase_sin_cos(&self, r: &MainRotorParams) -> (f64, f64) {
        if self.swashplate_phase.to_bits() == r.swashplate_phase.to_bits() {
            self.phase_sc
        } else {
            r.swashplate_phase.sin_cos()
        }
    }

    #[inline]
    fn tail_trig(&self, t: &TailRotorParams) -> TailTrig {
        match self.tail {
            Some(tt) if tt.is_for(t) => tt,
            _ => TailTrig::new(t),
        }
    }
}

impl<A: SectionAero> HeliParams<A> {
    /// These parameters with their derived constants computed (the one place they are).
    pub fn derived(mut self) -> Self {
        self.consts = HeliConsts::new(&self.rotor, &self.tail);
        self
    }
}

/// Inputs besides the state.
#[derive(Debug, Clone, Copy, Default)]
pub struct HeliInput {
    /// θ0 (root), A1s, B1s, θ0TR [rad].
    pub controls: [f64; 4],
    /// Wind / gust velocity, NED [m/s].
    pub wind: V3,
    /// External force at the suspension point, NED [N] (the cable tension).
    pub ext_force: V3,
    /// Hold the fuselage still (zero body state derivatives) while the rotor, the inflow and
    /// the tail rotor evolve: for azimuth-averaged trim guesses. `HeliOut::body_acc` then
    /// holds the accelerations the fuselage would have.
    pub frozen_body: bool,
}

/// Diagnostics of one evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct HeliOut {
    /// Main-rotor shaft power Ω e_z·M_S [W].
    pub power_mr: f64,
    /// Tail-rotor shaft power [W].
    pub power_tr: f64,
    /// Main-rotor aerodynamic thrust coefficient C_T.
    pub ct: f64,
    /// Hub force and moment (about the body origin) on the fuselage, body axes.
    pub rotor_force: V3,
    pub rotor_moment: V3,
    pub tail_force: V3,
    pub airframe_force: V3,
    pub airframe_moment: V3,
    /// Fuselage accelerations (v̇_B, ω̇_B) [m/s², rad/s²]; with `frozen_body`, those of the
    /// unbalanced force and moment (what the fuselage would do if released).
    pub body_acc: [f64; 6],
}

/// The four blades' frames: sin ψ_i, cos ψ_i of ψ_i = Ψ + i π/2 by quarter turns of
/// (sin Ψ, cos Ψ) (one sin_cos for the four; exact, where adding i π/2 to a large Ψ
/// would round).
#[inline]
fn blade_frames(x: &[f64]) -> [BladeFrame; NB] {
    let (s0, c0) = x[I_PSI].sin_cos();
    let sc = [(s0, c0), (c0, -s0), (-s0, -c0), (-c0, s0)];
    std::array::from_fn(|i| {
        let (sb, cb) = x[I_BETA + i].sin_cos();
        BladeFrame::from_sin_cos(sc[i].0, sc[i].1, sb, cb)
    })
}

/// Right-hand side of the 25-state model. No allocation.
pub fn heli_rhs<A: SectionAero>(
    x: &[f64],
    inp: &HeliInput,
    p: &HeliParams<A>,
    dx: &mut [f64],
) -> HeliOut {
    let r = &p.rotor;
    let v = v3(x, 0);
    let w = v3(x, 3);
    let (phi, theta, psi) = (x[6], x[7], x[8]);
    // one sin_cos per Euler angle, shared by T_IB and the Euler rates
    let (sc_phi, sc_theta) = (phi.sin_cos(), theta.sin_cos());
    let t_ib = dcm_from_sin_cos(sc_phi, sc_theta, psi.sin_cos());
    let t_bi = t_ib.transpose();
    let g_b = t_bi * V3::new(0.0, 0.0, p.gravity);
    let v_air = v - t_bi * inp.wind;
    let [theta0, a1s, b1s, theta_tr] = inp.controls;

    // --- main rotor aerodynamics (independent of the accelerations)
    let t_sb = MainRotorParams::t_sb_from_sin_cos(p.consts.tilt_sin_cos(r));
    let w_s = t_sb * w;
    let v_o = t_sb * (v_air + w.cross(&r.hub));
    let hub = HubMotion { v_air: v_o, w: w_s };
    let nu = [x[I_NU], x[I_NU + 1], x[I_NU + 2]];
    let frames = blade_frames(x);
    let mut aero = [BladeAero::default(); NB];
    let (mut f_aero, mut m_aero) = (V3::zeros(), V3::zeros());
    if p.aero {
        // θ_i = θ0 − A1s cos(ψ_i + δ_sp) − B1s sin(ψ_i + δ_sp)
        let (sd, cd) = p.consts.phase_sin_cos(r);
        let blades = RotorBlades {
            frames,
            beta_dot: [x[I_BDOT], x[I_BDOT + 1], x[I_BDOT + 2], x[I_BDOT + 3]],
            theta_root: std::array::from_fn(|i| {
                let (s, c) = (frames[i].e_t.x, frames[i].e_t.y);
                theta0 - a1s * (c * cd - s * sd) - b1s * (s * cd + c * sd)
            }),
        };
        aero = rotor_aero(&blades, &nu, &hub, p.rho, r, &p.airfoil);
        for a in &aero {
            f_aero += a.force;
            m_aero += a.m_hub;
        }
    }
    let omr = r.tip_speed();
    let norm = p.rho * r.disc_area() * omr * omr;
    let (ct, cl, cm) = (
        -f_aero.z / norm,
        m_aero.x / (norm * r.radius),
        m_aero.y / (norm * r.radius),
    );
    let mu = v_o / omr;
    let nu_dot = if p.aero {
        pitt_peters(&nu, &mu, ct, cl, cm, r)
    } else {
        [0.0; 3]
    };

    // --- tail rotor, airframe, external force
    let speed_kt = v_air.norm() / 0.514444;
    let (mut f_other, mut m_other) = (V3::zeros(), V3::zeros());
    let mut power_tr = 0.0;
    let mut nu_tr_dot = 0.0;
    let mut out = HeliOut {
        ct,
        ..Default::default()
    };
    if p.aero {
        // longitudinal flapping A1 = −β1c (multiblade), disc tilted aft positive [deg]
        let mut b1c = 0.0;
        for (i, fr) in frames.iter().enumerate() {
            b1c += x[I_BETA + i] * (-fr.e_r.x);
        }
        b1c *= 2.0 / NB as f64;
        let a1_deg = -b1c.to_degrees();
        let (c0, c1) = p.collective_range;
        let af_in = AirframeInput {
            v_b: v_air,
            omega_b: w,
            rho: p.rho,
            lambda0: nu[0],
            omega_r: omr,
            chi: interference_skew(mu.x, mu.z, nu[0], a1_deg),
            a1s_deg: a1_deg,
            collective_pct: 100.0 * (theta0 - c0) / (c1 - c0),
            speed_kt,
        };
        // the tail rotor sees the flow at the tail (fin pressure loss, sidewash, washes)
        let (af, v_tail) = airframe_loads_and_tail_velocity(&af_in, &p.airframe);
        f_other += af.0;
        m_other += af.1;
        out.airframe_force = af.0;
        out.airframe_moment = af.1;
        let trig = p.consts.tail_trig(&p.tail);
        let tr = tail_rotor_with(
            &v_tail, &w, theta_tr, x[I_NU_TR], p.rho, speed_kt, &p.tail, &trig,
        );
        f_other += tr.force;
        m_other += tr.moment;
        power_tr = tr.power;
        nu_tr_dot = tr.nu_dot;
        out.tail_force = tr.force;
    }
    let f_ext = t_bi * inp.ext_force;
    f_other += f_ext + g_b * p.fuselage_mass;
    m_other += p.suspension_point.cross(&f_ext);

    // --- the 10 coupled accelerations: residual(a) = r0 + A a, solved exactly
    let g_s = t_sb * g_b;
    let wxv = w.cross(&v);
    let iw = p.inertia * w;
    let wxiw = w.cross(&iw);
    let centripetal = w.cross(&w.cross(&r.hub));
    let kin: [BladeKinematics; NB] =
        std::array::from_fn(|i| BladeKinematics::new(&frames[i], x[I_BDOT + i], &w_s, r));
    let residual = |a: &[f64; 10]| -> [f64; 10] {
        let vd = V3::new(a[0], a[1], a[2]);
        let wd = V3::new(a[3], a[4], a[5]);
        let a_o = t_sb * (vd + wxv + wd.cross(&r.hub) + centripetal);
        let dw_s = t_sb * wd;
        let (mut fs, mut ms) = (V3::zeros(), V3::zeros());
        let mut res = [0.0; 10];
        for i in 0..NB {
            let bi = kin[i].inertial(a[6 + i], &dw_s, &a_o, &g_s, &aero[i], r);
            fs += bi.force;
            ms += bi.moment;
            res[6 + i] = bi.flap_residual;
        }
        let f_rot = t_sb.transpose() * fs;
        let m_rot = t_sb.transpose() * ms + r.hub.cross(&f_rot);
        let rt = (vd + wxv) * p.fuselage_mass - f_rot - f_other;
        let rr = p.inertia * wd + wxiw - m_rot - m_other;
        res[0] = rt.x;
        res[1] = rt.y;
        res[2] = rt.z;
        res[3] = rr.x;
        res[4] = rr.y;
        res[5] = rr.z;
        res
    };
    let zero = [0.0; 10];
    let r0 = residual(&zero);
    let mat = acceleration_matrix(&kin, &t_sb, p);
    let a = solve_accelerations(&mat, &r0, inp.frozen_body);
    // the residual is affine in a (exactly: residual(a) = r0 + A a), so the loads at the
    // solution follow from its rows without a third evaluation of the blades
    let res_v = mat * SVector::<f64, 10>::from_column_slice(&a);
    let res: [f64; 10] = std::array::from_fn(|j| r0[j] + res_v[j]);
    let (vd, wd) = (V3::new(a[0], a[1], a[2]), V3::new(a[3], a[4], a[5]));
    let f_rot = (vd + wxv) * p.fuselage_mass - f_other - V3::new(res[0], res[1], res[2]);
    let m_rot = p.inertia * wd + wxiw - m_other - V3::new(res[3], res[4], res[5]);
    let ms = t_sb * (m_rot - r.hub.cross(&f_rot));
    out.power_mr = r.omega * ms.z;
    out.power_tr = power_tr;
    out.rotor_moment = m_rot;
    out.rotor_force = f_rot;

    if inp.frozen_body {
        // what the fuselage would do if released: the unbalanced force and moment
        let ft = V3::new(-res[0], -res[1], -res[2]) / p.fuselage_mass;
        let mr = p.inertia_inv * V3::new(-res[3], -res[4], -res[5]);
        out.body_acc = [ft.x, ft.y, ft.z, mr.x, mr.y, mr.z];
    } else {
        out.body_acc = [a[0], a[1], a[2], a[3], a[4], a[5]];
    }
    if inp.frozen_body {
        for d in dx.iter_mut().take(12) {
            *d = 0.0;
        }
    } else {
        put3(dx, 0, &V3::new(a[0], a[1], a[2]));
        put3(dx, 3, &V3::new(a[3], a[4], a[5]));
        put3(dx, 6, &euler_rates_sin_cos(sc_phi, sc_theta, &w));
        put3(dx, 9, &(t_ib * v));
    }
    dx[I_BDOT..I_BDOT + NB].copy_from_slice(&a[6..6 + NB]);
    dx[I_BETA..I_BETA + NB].copy_from_slice(&x[I_BDOT..I_BDOT + NB]);
    dx[I_PSI] = r.omega;
    dx[I_NU] = nu_dot[0];
    dx[I_NU + 1] = nu_dot[1];
    dx[I_NU + 2] = nu_dot[2];
    dx[I_NU_TR] = nu_tr_dot;
    out
}

/// The matrix A of the coupled accelerations' residual r(a) = r0 + A a (a = v̇_B, ω̇_B,
/// β̈_1..4; rows: fuselage force and moment balances, flap equations), assembled from the
/// blades' linear parts ([`BladeKinematics::linear`]) through the hub kinematics
/// a_O = T_SB(v̇ + ω̇ × r_hub) + …, ω̇_S = T_SB ω̇ and the hub loads F_rot = T_SBᵀ ΣF,
/// M_rot = T_SBᵀ ΣM_O + r_hub × F_rot. Flap row i involves β̈_i only (a diagonal block).
fn acceleration_matrix<A: SectionAero>(
    kin: &[BladeKinematics; NB],
    t_sb: &M3,
    p: &HeliParams<A>,
) -> SMatrix<f64, 10, 10> {
    let r = &p.rotor;
    let tt = t_sb.transpose();
    let hub_x = r.hub.cross_matrix();
    // ∂a_O/∂ω̇ = −T_SB [r_hub]×
    let ao_w = -(t_sb * hub_x);
    let (mut f_dw, mut m_ao, mut m_dw) = (M3::zeros(), M3::zeros(), M3::zeros());
    let mut mat = SMatrix::<f64, 10, 10>::zeros();
    for (i, k) in kin.iter().enumerate() {
        let l = k.linear(r);
        f_dw += l.f_dw;
        m_ao += l.m_ao;
        m_dw += l.m_dw;
        let f_rot_b = tt * l.f_b;
        let m_rot_b = tt * l.m_b + r.hub.cross(&f_rot_b);
        let row_v = t_sb.transpose() * l.r_ao; // r_aoᵀ T_SB, as a column
        let row_w = ao_w.transpose() * l.r_ao + t_sb.transpose() * l.r_dw;
        for j in 0..3 {
            mat[(j, 6 + i)] = -f_rot_b[j];
            mat[(3 + j, 6 + i)] = -m_rot_b[j];
            mat[(6 + i, j)] = row_v[j];
            mat[(6 + i, 3 + j)] = row_w[j];
        }
        mat[(6 + i, 6 + i)] = l.r_b;
    }
    // ∂F_S/∂a_O = f_ao I
    let f_ao = -(NB as f64) * r.blade_mass;
    // ∂F_S/∂v̇, ∂F_S/∂ω̇, ∂M_S/∂v̇, ∂M_S/∂ω̇ (S axes), then to the body and about its origin
    let fv = tt * (t_sb * f_ao);
    let fw = tt * (ao_w * f_ao + f_dw * t_sb);
    let mv = tt * (m_ao * t_sb) + hub_x * fv;
    let mw = tt * (m_ao * ao_w + m_dw * t_sb) + hub_x * fw;
    let m_f = M3::identity() * p.fuselage_mass;
    mat.fixed_view_mut::<3, 3>(0, 0).copy_from(&(m_f - fv));
    mat.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-fw));
    mat.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-mv));
    mat.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(p.inertia - mw));
    mat
}

/// Solve r0 + A a = 0 with A from [`acceleration_matrix`]: the flap block is diagonal, so
/// the four flap accelerations are eliminated (Schur complement) and the fuselage's six
/// solved by LU; with `frozen_body` the fuselage's are zero and only the flaps solved.
/// A singular system gives NaN.
fn solve_accelerations(mat: &SMatrix<f64, 10, 10>, r0: &[f64; 10], frozen_body: bool) -> [f64; 10] {
    let mut a = [0.0; 10];
    if frozen_body {
        for i in 6..10 {
            a[i] = -r0[i] / mat[(i, i)];
        }
        return a;
    }
    let mut s = SMatrix::<f64, 6, 6>::from_fn(|j, k| mat[(j, k)]);
    let mut rhs = SVector::<f64, 6>::from_fn(|j, _| -r0[j]);
    for i in 6..10 {
        let d = mat[(i, i)];
        for j in 0..6 {
            let c = mat[(j, i)] / d;
            rhs[j] += c * r0[i];
            for k in 0..6 {
                s[(j, k)] -= c * mat[(i, k)];
            }
        }
    }
    let y = s
        .lu()
        .solve(&rhs)
        .unwrap_or_else(|| SVector::<f64, 6>::from_element(f64::NAN));
    a[..6].copy_from_slice(y.as_slice());
    for i in 6..10 {
        let mut acc = r0[i];
        for k in 0..6 {
            acc += mat[(i, k)] * y[k];
        }
        a[i] = -acc / mat[(i, i)];
    }
    a
}

/// SM1 with piecewise-constant controls (constant over one call) and constant inputs.
pub struct HeliSystem<A: SectionAero> {
    pub params: HeliParams<A>,
    pub input: HeliInput,
    pub last: HeliOut,
}

impl<A: SectionAero> OdeSystem for HeliSystem<A> {
    fn dim(&self) -> usize {
        N_STATES
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        self.last = heli_rhs(x, &self.input, &self.params, dx);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heli::fixture::uh60;
    use crate::rk4::Rk4;

    fn blade_azimuth(psi_ref: f64, i: usize) -> f64 {
        psi_ref + i as f64 * 2.0 * std::f64::consts::PI / NB as f64
    }

    /// Linear and angular momentum (about the NED origin) of fuselage + blades [SI].
    fn momentum<A: SectionAero>(x: &[f64], p: &HeliParams<A>) -> (V3, V3) {
        let r = &p.rotor;
        let t_ib = dcm_body_to_ned(x[6], x[7], x[8]);
        let t_sb = r.t_sb();
        let t_is = t_ib * t_sb.transpose();
        let v = v3(x, 0);
        let w = v3(x, 3);
        let pos = v3(x, 9);
        let w_s = t_sb * w;
        let mut lin = t_ib * v * p.fuselage_mass;
        let mut ang = pos.cross(&(t_ib * v * p.fuselage_mass)) + t_ib * (p.inertia * w);
        for i in 0..NB {
            let psi = blade_azimuth(x[I_PSI], i);
            let f = BladeFrame::new(psi, x[I_BETA + i]);
            let bd = x[I_BDOT + i];
            let w_h = w_s - V3::new(0.0, 0.0, r.omega);
            let w_b = w_h + f.h * bd;
            let hinge_s = f.e_r * r.hinge_offset;
            let r_h = pos + t_ib * r.hub + t_is * hinge_s; // hinge, NED
            let v_h = t_ib * (v + w.cross(&(r.hub + t_sb.transpose() * hinge_s)))
                + t_is * ((w_h - w_s).cross(&hinge_s));
            let e = t_is * f.e_rb;
            let wb_i = t_is * w_b;
            lin += v_h * r.blade_mass + wb_i.cross(&e) * r.s_beta;
            ang += r_h.cross(&(v_h * r.blade_mass))
                + r_h.cross(&(wb_i.cross(&e) * r.s_beta))
                + e.cross(&v_h) * r.s_beta
                + (wb_i - e * wb_i.dot(&e)) * r.i_beta;
        }
        (lin, ang)
    }

    #[test]
    fn constant_angles_changed_after_the_build_are_not_paired_with_stale_trigonometry() {
        let mut x = [0.0; N_STATES];
        x[0] = 30.0;
        x[3] = 0.1;
        x[I_BETA..I_BETA + NB].copy_from_slice(&[0.05; NB]);
        x[I_NU] = 0.04;
        let inp = HeliInput {
            controls: [0.25, 0.02, 0.03, 0.15],
            ..Default::default()
        };
        let edit = |p: &mut HeliParams<_>| {
            p.rotor.shaft_tilt += 0.05;
            p.rotor.swashplate_phase += 0.1;
            p.tail.cant += 0.1;
            p.tail.delta3 += 0.1;
        };
        let mut stale = uh60();
        edit(&mut stale);
        let mut fresh = uh60();
        edit(&mut fresh);
        fresh = fresh.derived();
        assert_ne!(stale.consts, fresh.consts);
        let (mut d1, mut d2, mut d0) = ([0.0; N_STATES], [0.0; N_STATES], [0.0; N_STATES]);
        let o1 = heli_rhs(&x, &inp, &stale, &mut d1);
        let o2 = heli_rhs(&x, &inp, &fresh, &mut d2);
        heli_rhs(&x, &inp, &uh60(), &mut d0);
        assert_eq!(d1, d2);
        assert_eq!(o1.tail_force, o2.tail_force);
        assert_ne!(d1, d0, "the edit changes the model");
    }

    #[test]
    fn rigid_body_and_blades_conserve_momentum_with_aerodynamics_off() {
        let mut p = uh60();
        p.aero = false;
        p.gravity = 0.0;
        let mut x = [0.0; N_STATES];
        x[0] = 20.0;
        x[1] = -3.0;
        x[2] = 1.0;
        x[3] = 0.3;
        x[4] = -0.2;
        x[5] = 0.25;
        x[6] = 0.1;
        x[7] = -0.05;
        x[8] = 0.4;
        for i in 0..NB {
            x[I_BETA + i] = 0.05 + 0.02 * i as f64;
            x[I_BDOT + i] = 0.3 - 0.2 * i as f64;
        }
        let (l0, h0) = momentum(&x, &p);
        let mut sys = HeliSystem {
            params: p,
            input: HeliInput::default(),
            last: HeliOut::default(),
        };
        let mut drift = |dt: f64| {
            let mut y = x;
            let n = (0.5 / dt).round() as usize;
            let mut s = Vec::new();
            Rk4::new(N_STATES)
                .integrate(&mut sys, 0.0, &mut y, dt, n, 0, &mut s)
                .unwrap();
            let (l, h) = momentum(&y, &sys.params);
            ((l - l0).norm() / l0.norm(), (h - h0).norm() / h0.norm())
        };
        let (dl1, dh1) = drift(1e-3);
        let (dl2, dh2) = drift(5e-4);
        assert!(dl1 < 1e-7 && dh1 < 1e-6, "momentum drift {dl1:e} {dh1:e}");
        // integration error only: it shrinks with the step
        assert!(dl2 < dl1 / 8.0 || dl2 < 1e-12, "{dl1:e} -> {dl2:e}");
        assert!(dh2 < dh1 / 8.0 || dh2 < 1e-12, "{dh1:e} -> {dh2:e}");
    }
}
