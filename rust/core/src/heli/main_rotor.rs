//! UH-60A main rotor: N_b rigid articulated blades flapping about an offset hinge, driven by
//! the hub's motion; blade-element strip theory; 3-state Pitt–Peters inflow.
//!
//! Frames and signs follow `docs/physics-sm1.md` (§1–§4): shaft frame S is body B
//! pitched by −i_s (z_S down the shaft); the rotor turns counter-clockwise seen from above
//! (angular velocity −Ω e_z relative to S); ψ = 0 over the tail, 90° on the right. Blade i
//! has azimuth ψ_i = Ψ + (i−1)2π/N_b, flap β_i positive up.
//!
//! Hub loads are derived in vector form (d'Alembert) from the blade kinematics, so that the
//! implicit coupling between fuselage accelerations and flap accelerations can be solved
//! exactly (see `heli::model`).
use crate::math::{M3, V3};

/// Section aerodynamics: lift and drag coefficients at angle of attack `alpha` [rad]
/// (wrapped to (−π, π]) and Mach number.
pub trait SectionAero {
    fn cl_cd(&self, alpha: f64, mach: f64) -> (f64, f64);

    /// [`SectionAero::cl_cd`] for four sections at once (the four blades' lanes of
    /// [`rotor_aero`]); the same values as four scalar calls.
    #[inline(always)]
    fn cl_cd_lanes(&self, alpha: &Lanes, mach: &Lanes) -> (Lanes, Lanes) {
        let (mut cl, mut cd) = ([0.0; 4], [0.0; 4]);
        for l in 0..4 {
            (cl[l], cd[l]) = self.cl_cd(alpha[l], mach[l]);
        }
        (cl, cd)
    }
}

/// One `f64` per main-rotor blade: the lanes of the blade-element loop [`rotor_aero`].
pub type Lanes = [f64; 4];

/// A thin-airfoil section (linear lift, constant drag) for tests and momentum checks.
#[derive(Debug, Clone, Copy)]
pub struct ThinAirfoil {
    /// Lift slope [1/rad].
    pub lift_slope: f64,
    /// Profile drag coefficient.
    pub cd0: f64,
}

impl SectionAero for ThinAirfoil {
    fn cl_cd(&self, alpha: f64, _mach: f64) -> (f64, f64) {
        (self.lift_slope * alpha, self.cd0)
    }
}

/// Spanwise quadrature of the blade-element integral.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrature {
    /// Gauss–Legendre with `n` points on [root, tip-loss radius] and 2 on the tip segment.
    Gauss(usize),
    /// GenHel's equal-area annuli (`n` segments from the root to the tip), mid-area points.
    EqualArea(usize),
}

/// One blade-element station.
#[derive(Debug, Clone, Copy)]
pub struct Station {
    /// Distance from the hinge along the blade [m].
    pub r_h: f64,
    /// Quadrature weight [m].
    pub dr: f64,
    /// Built-in twist relative to the root [rad].
    pub twist: f64,
    /// Lift is produced (inside the tip-loss radius).
    pub lifting: bool,
}

/// Main-rotor parameters (see `data/default.toml` for values and sources).
#[derive(Debug, Clone)]
pub struct MainRotorParams {
    /// Radius R [m].
    pub radius: f64,
    /// Rotor speed Ω [rad/s].
    pub omega: f64,
    /// Blade chord [m].
    pub chord: f64,
    /// Flap hinge offset e [m].
    pub hinge_offset: f64,
    /// Blade mass [kg], first mass moment about the hinge S_β [kg m], flap inertia I_β [kg m²].
    pub blade_mass: f64,
    pub s_beta: f64,
    pub i_beta: f64,
    /// Forward shaft tilt i_s [rad].
    pub shaft_tilt: f64,
    /// Hub centre relative to the body origin, body axes [m].
    pub hub: V3,
    /// Swashplate phase δ_sp [rad].
    pub swashplate_phase: f64,
    /// Speed of sound [m/s].
    pub speed_of_sound: f64,
    /// Pitt–Peters apparent mass of the ν0 mode (8/(3π) in Peters 2009).
    pub m11: f64,
    /// Induced-power factor κ: the blades see κ ν0 (the inflow state itself is unscaled).
    pub induced_factor: f64,
    /// Section profile-drag increment added to the airfoil table's C_d (GenHel DCDMR).
    pub profile_drag_increment: f64,
    /// Stations of the spanwise integral (built once).
    pub stations: Vec<Station>,
}

impl MainRotorParams {
    /// Build the stations. `root_cutout` and `tip_loss` as fractions of R; `twist(r̄)`
    /// returns the built-in twist [rad] relative to the root at r̄ = r/R.
    pub fn stations(
        radius: f64,
        hinge_offset: f64,
        root_cutout: f64,
        tip_loss: f64,
        quadrature: Quadrature,
        twist: &dyn Fn(f64) -> f64,
    ) -> Vec<Station> {
        let mut out = Vec::new();
        let mut push = |rbar: f64, w: f64, lifting: bool| {
            out.push(Station {
                r_h: rbar * radius - hinge_offset,
                dr: w * radius,
                twist: twist(rbar),
                lifting,
            })
        };
        match quadrature {
            Quadrature::Gauss(n) => {
                let (x, w) = gauss_legendre(n);
                for k in 0..n {
                    let a = root_cutout;
                    let b = tip_loss;
                    push(
                        0.5 * (a + b) + 0.5 * (b - a) * x[k],
                        0.5 * (b - a) * w[k],
                        true,
                    );
                }
                let (x2, w2) = gauss_legendre(2);
                for k in 0..2 {
                    let a = tip_loss;
                    push(
                        0.5 * (a + 1.0) + 0.5 * (1.0 - a) * x2[k],
                        0.5 * (1.0 - a) * w2[k],
                        false,
                    );
                }
            }
            Quadrature::EqualArea(n) => {
                let a2 = root_cutout * root_cutout;
                let edge = |j: usize| (a2 + j as f64 * (1.0 - a2) / n as f64).sqrt();
                for k in 1..=n {
                    let r = (a2 + (k as f64 - 0.5) * (1.0 - a2) / n as f64).sqrt();
                    push(r, edge(k) - edge(k - 1), r <= tip_loss);
                }
            }
        }
        out
    }

    /// Body → shaft rotation T_SB (v_S = T_SB v_B).
    pub fn t_sb(&self) -> M3 {
        Self::t_sb_from_sin_cos(self.shaft_tilt.sin_cos())
    }

    /// T_SB from the sine and cosine of the shaft tilt.
    #[inline]
    pub fn t_sb_from_sin_cos((s, c): (f64, f64)) -> M3 {
        M3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }

    /// ΩR [m/s].
    pub fn tip_speed(&self) -> f64 {
        self.omega * self.radius
    }

    /// Disc area πR² [m²].
    pub fn disc_area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the Legendre polynomial).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pnm1 = if n <= 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pnm1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        x[n - 1 - i] = z;
        w[n - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Blade unit vectors in S components at azimuth ψ and flap β.
#[derive(Debug, Clone, Copy)]
pub struct BladeFrame {
    /// Radial, not flapped.
    pub e_r: V3,
    /// Direction of blade motion.
    pub e_t: V3,
    /// Blade axis (flapped).
    pub e_rb: V3,
    /// Blade normal, up.
    pub e_p: V3,
    /// Flap-hinge axis (−e_t).
    pub h: V3,
}

impl BladeFrame {
    #[inline]
    pub fn new(psi: f64, beta: f64) -> Self {
        let (sp, cp) = psi.sin_cos();
        let (sb, cb) = beta.sin_cos();
        Self::from_sin_cos(sp, cp, sb, cb)
    }

    /// From sin ψ, cos ψ, sin β, cos β.
    #[inline]
    pub fn from_sin_cos(sp: f64, cp: f64, sb: f64, cb: f64) -> Self {
        let e_r = V3::new(-cp, sp, 0.0);
        let e_t = V3::new(sp, cp, 0.0);
        let e_z = V3::new(0.0, 0.0, 1.0);
        BladeFrame {
            e_r,
            e_t,
            e_rb: e_r * cb - e_z * sb,
            e_p: -e_r * sb - e_z * cb,
            h: -e_t,
        }
    }
}

/// Motion of the hub, shaft axes.
#[derive(Debug, Clone, Copy)]
pub struct HubMotion {
    /// Hub velocity relative to the air (without induced flow) [m/s].
    pub v_air: V3,
    /// Shaft angular velocity ω_S [rad/s].
    pub w: V3,
}

/// Aerodynamic loads of one blade, S axes.
#[derive(Debug, Clone, Copy, Default)]
pub struct BladeAero {
    /// Total aerodynamic force [N].
    pub force: V3,
    /// Aerodynamic moment about the hinge [N m].
    pub m_hinge: V3,
    /// Aerodynamic moment about the hub centre O [N m] (inflow forcing).
    pub m_hub: V3,
    /// Aerodynamic flap moment h·M_hinge [N m].
    pub m_flap: f64,
}

/// Inflow ratio at shaft radius r̄ and azimuth ψ: ν0 + (νs sin ψ + νc cos ψ) r̄.
#[inline(always)]
pub fn inflow_at(nu: &[f64; 3], rbar: f64, psi: f64) -> f64 {
    let (s, c) = psi.sin_cos();
    nu[0] + (nu[1] * s + nu[2] * c) * rbar
}

/// Aerodynamic loads on one blade at azimuth ψ, flap β and flap rate β̇, with pitch
/// θ(r) = `theta_root` + twist(r), from blade-element strip theory.
#[allow(clippy::too_many_arguments)]
pub fn blade_aero<A: SectionAero + ?Sized>(
    psi: f64,
    beta: f64,
    beta_dot: f64,
    theta_root: f64,
    nu: &[f64; 3],
    hub: &HubMotion,
    rho: f64,
    p: &MainRotorParams,
    airfoil: &A,
) -> BladeAero {
    let f = BladeFrame::new(psi, beta);
    blade_aero_in(&f, beta, beta_dot, theta_root, nu, hub, rho, p, airfoil)
}

/// [`blade_aero`] with the blade frame `f` (of ψ and `beta`) already built.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn blade_aero_in<A: SectionAero + ?Sized>(
    f: &BladeFrame,
    beta: f64,
    beta_dot: f64,
    theta_root: f64,
    nu: &[f64; 3],
    hub: &HubMotion,
    rho: f64,
    p: &MainRotorParams,
    airfoil: &A,
) -> BladeAero {
    let e = p.hinge_offset;
    let omr = p.tip_speed();
    let w_h = hub.w - V3::new(0.0, 0.0, p.omega); // hub frame (rotating, not flapping)
    let w_b = w_h + f.h * beta_dot; // blade
    let q_c = 0.5 * rho * p.chord;
    let mut out = BladeAero::default();
    let hinge = f.e_r * e;
    let v_hinge = hub.v_air + w_h.cross(&hinge);
    // the inflow's azimuthal part and the flap's cosine are the same at every station
    // (sin ψ, cos ψ are e_t's components); ν0 is scaled by κ
    let (sin_psi, cos_psi) = (f.e_t.x, f.e_t.y);
    let nu_psi = nu[1] * sin_psi + nu[2] * cos_psi;
    let nu0_k = nu[0] * p.induced_factor;
    let cos_beta = beta.cos();
    for st in &p.stations {
        let r_b = f.e_rb * st.r_h;
        let pos = hinge + r_b; // from O
        let v_sec = v_hinge + w_b.cross(&r_b);
        let rbar = (e + st.r_h * cos_beta) / p.radius;
        let induced = (nu0_k + nu_psi * rbar) * omr; // down, +z_S
        let v_rel = V3::new(-v_sec.x, -v_sec.y, induced - v_sec.z);
        let ut = -v_rel.dot(&f.e_t);
        let up = v_rel.dot(&f.e_p);
        let ur = v_rel.dot(&f.e_rb);
        let u2 = ut * ut + up * up;
        let u = u2.sqrt();
        let theta = theta_root + st.twist;
        let mut alpha = theta + up.atan2(ut);
        if alpha > std::f64::consts::PI {
            alpha -= 2.0 * std::f64::consts::PI;
        } else if alpha <= -std::f64::consts::PI {
            alpha += 2.0 * std::f64::consts::PI;
        }
        let (mut cl, cd0) = airfoil.cl_cd(alpha, u / p.speed_of_sound);
        let cd = cd0 + p.profile_drag_increment;
        if !st.lifting {
            cl = 0.0;
        }
        let k = q_c * u * st.dr;
        let fp = k * (cl * ut + cd * up);
        let fx = k * (cl * up - cd * ut);
        let fr = k * cd * ur;
        let df = f.e_t * fx + f.e_p * fp + f.e_rb * fr;
        out.force += df;
        out.m_hinge += r_b.cross(&df);
        out.m_hub += pos.cross(&df);
    }
    out.m_flap = f.h.dot(&out.m_hinge);
    out
}

/// The four blades' inputs to [`rotor_aero`]: frames (of ψ_i and β_i), flap rates and root
/// pitches (lane i = blade i).
#[derive(Debug, Clone, Copy)]
pub struct RotorBlades {
    pub frames: [BladeFrame; 4],
    pub beta_dot: Lanes,
    pub theta_root: Lanes,
}

/// [`blade_aero_in`] for the four blades at once, lanes = blades, so that the strip loop
/// runs on 4-wide vectors (AVX2 when the CPU has it, else the same operations on SSE2; no
/// FMA contraction, so both give the same bits).
///
/// The same strip theory with the blade's kinematics projected once per blade: along the
/// blade (r_h from the hinge) the section velocity is affine in r_h, v_sec = v_hinge +
/// r_h ω_b × e_rβ, so its components on (e_t, e_p, e_rβ) are a + b r_h (the e_rβ part of
/// ω_b × e_rβ is zero); and the section force is e_t f_x + e_p f_p + e_rβ f_r, so the
/// blade's force and moments follow from five sums over the stations: Σf_x, Σf_p, Σf_r,
/// Σr_h f_x, Σr_h f_p (e_rβ × e_t = e_p, e_rβ × e_p = −e_t; M_hub = hinge × F + M_hinge).
/// Agrees with [`blade_aero`] to rounding (test below).
pub fn rotor_aero<A: SectionAero + ?Sized>(
    b: &RotorBlades,
    nu: &[f64; 3],
    hub: &HubMotion,
    rho: f64,
    p: &MainRotorParams,
    airfoil: &A,
) -> [BladeAero; 4] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { rotor_aero_avx2(b, nu, hub, rho, p, airfoil) };
    }
    rotor_aero_lanes(b, nu, hub, rho, p, airfoil)
}

/// [`rotor_aero_lanes`] compiled for AVX2 (4 lanes per instruction instead of 2).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rotor_aero_avx2<A: SectionAero + ?Sized>(
    b: &RotorBlades,
    nu: &[f64; 3],
    hub: &HubMotion,
    rho: f64,
    p: &MainRotorParams,
    airfoil: &A,
) -> [BladeAero; 4] {
    rotor_aero_lanes(b, nu, hub, rho, p, airfoil)
}

/// Per-blade constants of the strip loop (lane i = blade i).
struct StripLanes {
    /// Section velocity components a + b r_h on e_t, e_p; on e_rβ constant.
    at: Lanes,
    bt: Lanes,
    ap: Lanes,
    bp: Lanes,
    ar: Lanes,
    /// cos β, sin β, the inflow harmonic (νs sin ψ + νc cos ψ), root pitch.
    cb: Lanes,
    sb: Lanes,
    nu_psi: Lanes,
    theta: Lanes,
}

#[inline(always)]
fn strip_lanes(b: &RotorBlades, nu: &[f64; 3], hub: &HubMotion, p: &MainRotorParams) -> StripLanes {
    let mut s = StripLanes {
        at: [0.0; 4],
        bt: [0.0; 4],
        ap: [0.0; 4],
        bp: [0.0; 4],
        ar: [0.0; 4],
        cb: [0.0; 4],
        sb: [0.0; 4],
        nu_psi: [0.0; 4],
        theta: b.theta_root,
    };
    let w_h = hub.w - V3::new(0.0, 0.0, p.omega);
    for l in 0..4 {
        let f = &b.frames[l];
        let w_b = w_h + f.h * b.beta_dot[l];
        let v_hinge = hub.v_air + w_h.cross(&(f.e_r * p.hinge_offset));
        let wxe = w_b.cross(&f.e_rb);
        s.at[l] = v_hinge.dot(&f.e_t);
        s.bt[l] = wxe.dot(&f.e_t);
        s.ap[l] = v_hinge.dot(&f.e_p);
        s.bp[l] = wxe.dot(&f.e_p);
        s.ar[l] = v_hinge.dot(&f.e_rb);
        s.cb[l] = -f.e_p.z;
        s.sb[l] = -f.e_rb.z;
        s.nu_psi[l] = nu[1] * f.e_t.x + nu[2] * f.e_t.y;
    }
    s
}

#[inline(always)]
fn rotor_aero_lanes<A: SectionAero + ?Sized>(
    b: &RotorBlades,
    nu: &[f64; 3],
    hub: &HubMotion,
    rho: f64,
    p: &MainRotorParams,
    airfoil: &A,
) -> [BladeAero; 4] {
    let s = strip_lanes(b, nu, hub, p);
    let (e, omr, q_c) = (p.hinge_offset, p.tip_speed(), 0.5 * rho * p.chord);
    let nu0_k = nu[0] * p.induced_factor;
    let (inv_radius, inv_sound) = (1.0 / p.radius, 1.0 / p.speed_of_sound);
    let pi = std::f64::consts::PI;
    // Σf_x, Σf_p, Σf_r, Σr_h f_x, Σr_h f_p
    let mut sum = [[0.0f64; 4]; 5];
    for st in &p.stations {
        let r = st.r_h;
        let (mut ut, mut up, mut ur, mut u) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
        let mut mach = [0.0; 4];
        for l in 0..4 {
            let rbar = (e + r * s.cb[l]) * inv_radius;
            let induced = (nu0_k + s.nu_psi[l] * rbar) * omr; // down, +z_S
            ut[l] = s.at[l] + r * s.bt[l];
            up[l] = -(s.ap[l] + r * s.bp[l]) - induced * s.cb[l];
            ur[l] = -s.ar[l] - induced * s.sb[l];
            u[l] = (ut[l] * ut[l] + up[l] * up[l]).sqrt();
            mach[l] = u[l] * inv_sound;
        }
        let phi = atan2_lanes(&up, &ut);
        let mut alpha = [0.0; 4];
        for l in 0..4 {
            let a = s.theta[l] + st.twist + phi[l];
            alpha[l] = if a > pi {
                a - 2.0 * pi
            } else if a <= -pi {
                a + 2.0 * pi
            } else {
                a
            };
        }
        let (cl, cd0) = airfoil.cl_cd_lanes(&alpha, &mach);
        for l in 0..4 {
            let cd = cd0[l] + p.profile_drag_increment;
            let cl = if st.lifting { cl[l] } else { 0.0 };
            let k = q_c * u[l] * st.dr;
            let fp = k * (cl * ut[l] + cd * up[l]);
            let fx = k * (cl * up[l] - cd * ut[l]);
            sum[0][l] += fx;
            sum[1][l] += fp;
            sum[2][l] += k * cd * ur[l];
            sum[3][l] += r * fx;
            sum[4][l] += r * fp;
        }
    }
    std::array::from_fn(|l| {
        let f = &b.frames[l];
        let force = f.e_t * sum[0][l] + f.e_p * sum[1][l] + f.e_rb * sum[2][l];
        let m_hinge = f.e_p * sum[3][l] - f.e_t * sum[4][l];
        BladeAero {
            force,
            m_hinge,
            m_hub: (f.e_r * e).cross(&force) + m_hinge,
            m_flap: f.h.dot(&m_hinge),
        }
    })
}

/// atan2(y, x) on four lanes, branch-free: Cephes' atan (rational P(z)/Q(z) on
/// |t| ≤ 0.66, (t − 1)/(t + 1) reduction above; peak relative error ~2e-16) of
/// min(|x|, |y|)/max(|x|, |y|), then the octant and the quadrant. Within a few ulps of
/// libm's atan2 (test below); lanes with both arguments zero, infinite or NaN take libm's.
#[allow(clippy::excessive_precision)] // Cephes' coefficients as published
#[inline(always)]
pub fn atan2_lanes(y: &Lanes, x: &Lanes) -> Lanes {
    const P: [f64; 5] = [
        -8.750608600031904122785e-1,
        -1.615753718733365076637e1,
        -7.500855792314704667340e1,
        -1.228866684490136173410e2,
        -6.485021904942025371773e1,
    ];
    const Q: [f64; 5] = [
        2.485846490142306297962e1,
        1.650270098316988542046e2,
        4.328810604912902668951e2,
        4.853903996359136964868e2,
        1.945506571482613964425e2,
    ];
    const MOREBITS: f64 = 6.123233995736765886130e-17; // π/2 − fl(π/2)
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let mut out = [0.0; 4];
    let mut den = [0.0; 4];
    for l in 0..4 {
        let (ax, ay) = (x[l].abs(), y[l].abs());
        let swap = ay > ax;
        let (n, d) = if swap { (ax, ay) } else { (ay, ax) };
        den[l] = d;
        // t = n/d in [0, 1]; above 0.66, (t − 1)/(t + 1) = (n − d)/(n + d): one division
        let big = n > 0.66 * d;
        let tr = if big { (n - d) / (n + d) } else { n / d };
        let z = tr * tr;
        let pz = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
        let qz = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
        let a = tr * (z * pz / qz) + tr;
        let a = if big {
            FRAC_PI_4 + (a + 0.5 * MOREBITS)
        } else {
            a
        };
        let a = if swap { FRAC_PI_2 - a + MOREBITS } else { a };
        let a = if x[l] < 0.0 {
            PI - a + 2.0 * MOREBITS
        } else {
            a
        };
        out[l] = a.copysign(y[l]);
    }
    for l in 0..4 {
        if !(den[l] > 0.0 && den[l] < f64::INFINITY) {
            out[l] = y[l].atan2(x[l]);
        }
    }
    out
}

/// Inertial data of one blade's motion, S axes, for a trial set of accelerations.
#[derive(Debug, Clone, Copy)]
pub struct BladeInertial {
    /// Hinge force on the hub [N].
    pub force: V3,
    /// Moment on the hub about O [N m].
    pub moment: V3,
    /// Flap-equation residual I_β[h·α_b + (ω_b·e_rβ)(ω_b·e_p)] + S_β e_p·(a_H − g_S) − M_β,a.
    pub flap_residual: f64,
}

/// Hub loads of one blade (d'Alembert) and its flap residual, for hub acceleration `a_o`
/// (inertial, S axes), shaft angular acceleration `dw` and flap acceleration `beta_ddot`.
/// `g_s`: gravity in S axes.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn blade_inertial(
    f: &BladeFrame,
    beta_dot: f64,
    beta_ddot: f64,
    w: &V3,
    dw: &V3,
    a_o: &V3,
    g_s: &V3,
    aero: &BladeAero,
    p: &MainRotorParams,
) -> BladeInertial {
    BladeKinematics::new(f, beta_dot, w, p).inertial(beta_ddot, dw, a_o, g_s, aero, p)
}

/// The parts of one blade's inertial loads that do not depend on the accelerations (for
/// the shaft angular velocity ω_S and the flap rate β̇), built once per right-hand side
/// and reused for every trial set of accelerations.
#[derive(Debug, Clone, Copy)]
pub struct BladeKinematics {
    f: BladeFrame,
    /// The hinge from O, e e_r.
    hinge: V3,
    /// ω_S × e_z Ω (the rotating frame's part of the hub angular acceleration).
    w_x_ez: V3,
    /// ω_h × h β̇ (of the blade angular acceleration).
    wh_x_h: V3,
    /// ω_h × (ω_h × hinge) (of the hinge acceleration).
    wh_wh_hinge: V3,
    /// (ω_b · e_rβ)(ω_b · e_p).
    wr_wp: f64,
    /// ω_b × (ω_b × e_rβ) and (e_rβ × ω_b)(ω_b · e_rβ).
    wb_wb_erb: V3,
    erb_x_wb: V3,
}

impl BladeKinematics {
    #[inline]
    pub fn new(f: &BladeFrame, beta_dot: f64, w: &V3, p: &MainRotorParams) -> Self {
        let e_z = V3::new(0.0, 0.0, 1.0);
        let w_h = w - e_z * p.omega;
        let w_b = w_h + f.h * beta_dot;
        let hinge = f.e_r * p.hinge_offset;
        let wr = w_b.dot(&f.e_rb);
        BladeKinematics {
            f: *f,
            hinge,
            w_x_ez: w.cross(&e_z) * p.omega,
            wh_x_h: w_h.cross(&f.h) * beta_dot,
            wh_wh_hinge: w_h.cross(&w_h.cross(&hinge)),
            wr_wp: wr * w_b.dot(&f.e_p),
            wb_wb_erb: w_b.cross(&w_b.cross(&f.e_rb)),
            erb_x_wb: f.e_rb.cross(&w_b) * wr,
        }
    }

    /// The blade's hub loads and flap residual for a trial set of accelerations (see
    /// [`blade_inertial`]).
    #[inline]
    pub fn inertial(
        &self,
        beta_ddot: f64,
        dw: &V3,
        a_o: &V3,
        g_s: &V3,
        aero: &BladeAero,
        p: &MainRotorParams,
    ) -> BladeInertial {
        let f = &self.f;
        let a_h = dw - self.w_x_ez;
        let a_b = a_h + f.h * beta_ddot + self.wh_x_h;
        let a_hinge = a_o + a_h.cross(&self.hinge) + self.wh_wh_hinge;
        let flap_residual = p.i_beta * (f.h.dot(&a_b) + self.wr_wp)
            + p.s_beta * f.e_p.dot(&(a_hinge - g_s))
            - aero.m_flap;
        let force = aero.force + (g_s - a_hinge) * p.blade_mass
            - (a_b.cross(&f.e_rb) + self.wb_wb_erb) * p.s_beta;
        let m_h = aero.m_hinge + f.e_rb.cross(&(g_s - a_hinge)) * p.s_beta
            - (a_b - f.e_rb * a_b.dot(&f.e_rb) + self.erb_x_wb) * p.i_beta;
        BladeInertial {
            force,
            moment: self.hinge.cross(&force) + m_h,
            flap_residual,
        }
    }
}

/// The linear part of one blade's [`BladeKinematics::inertial`] loads: how its hub force,
/// its moment about O and its flap residual change with the hub acceleration a_O, the shaft
/// angular acceleration ω̇_S and the flap acceleration β̈ (the rest are constants). From
/// a_b = ω̇_S + h β̈ and a_hinge = a_O + ω̇_S × hinge (their linear parts):
/// F = −m a_hinge − S_β a_b × e_rβ, M_hinge = −S_β e_rβ × a_hinge − I_β (a_b − e_rβ(a_b·e_rβ)),
/// M_O = hinge × F + M_hinge, residual = I_β h·a_b + S_β e_p·a_hinge.
#[derive(Debug, Clone, Copy)]
pub struct BladeLinear {
    /// ∂F/∂ω̇_S, ∂F/∂β̈ (∂F/∂a_O = −m I).
    pub f_dw: M3,
    pub f_b: V3,
    /// ∂M_O/∂a_O, ∂M_O/∂ω̇_S, ∂M_O/∂β̈.
    pub m_ao: M3,
    pub m_dw: M3,
    pub m_b: V3,
    /// ∂residual/∂a_O, ∂residual/∂ω̇_S (as vectors), ∂residual/∂β̈.
    pub r_ao: V3,
    pub r_dw: V3,
    pub r_b: f64,
}

impl BladeKinematics {
    /// The linear part of [`BladeKinematics::inertial`] (see [`BladeLinear`]).
    #[inline]
    pub fn linear(&self, p: &MainRotorParams) -> BladeLinear {
        let f = &self.f;
        let (m, sb, ib) = (p.blade_mass, p.s_beta, p.i_beta);
        let (hg, e) = (&self.hinge, &f.e_rb);
        let hx = hg.cross_matrix();
        let ex = e.cross_matrix();
        let f_dw = hx * m + ex * sb;
        let f_b = -f.h.cross(e) * sb;
        // products of cross matrices by [a]×[b]× = b aᵀ − (a·b) I (no 3 × 3 products):
        // M_O/ω̇ = [hinge]× F/ω̇ + S_β [e_rβ]×[hinge]× − I_β (I − e_rβ e_rβᵀ)
        let (he, hh) = (hg.dot(e), hg.dot(hg));
        let e_ht = e * hg.transpose();
        let h_et = hg * e.transpose();
        let m_dw = (hg * hg.transpose()) * m + (e_ht + h_et) * sb + (e * e.transpose()) * ib
            - M3::identity() * (hh * m + 2.0 * he * sb + ib);
        let mh_b = -(f.h - e * f.h.dot(e)) * ib;
        BladeLinear {
            f_dw,
            f_b,
            m_ao: -(hx * m) - ex * sb,
            m_dw,
            m_b: self.hinge.cross(&f_b) + mh_b,
            r_ao: f.e_p * sb,
            r_dw: f.h * ib + self.hinge.cross(&f.e_p) * sb,
            r_b: ib * f.h.dot(&f.h),
        }
    }
}

/// Pitt–Peters 3-state inflow: ν̇ [1/s] from the state ν = (ν0, νs, νc), the hub velocity
/// ratio μ = v_air/(ΩR) in S axes (μ_z > 0: rotor moving down) and the aerodynamic
/// forcing (C_T, C_L, C_M) (roll positive right-side down, pitch nose-up, about the hub).
pub fn pitt_peters(
    nu: &[f64; 3],
    mu: &V3,
    ct: f64,
    cl: f64,
    cm: f64,
    p: &MainRotorParams,
) -> [f64; 3] {
    let mu_xy = (mu.x * mu.x + mu.y * mu.y).sqrt();
    let lam = nu[0] - mu.z;
    let vt = (mu_xy * mu_xy + lam * lam).sqrt().max(1e-3);
    let vm = ((mu_xy * mu_xy + lam * (lam + nu[0])) / vt).max(1e-3);
    // X = tan(χ/2), χ = atan2(μ_xy, λ) clamped to [0, π/2]: by the half-angle formula
    // sin χ/(1 + cos χ) = μ_xy/(|(μ_xy, λ)| + λ) for λ > 0, 1 for χ ≥ π/2
    let x = if lam > 0.0 {
        mu_xy / ((mu_xy * mu_xy + lam * lam).sqrt() + lam)
    } else if mu_xy > 0.0 || lam < 0.0 {
        1.0
    } else {
        (0.5 * mu_xy.atan2(lam).clamp(0.0, std::f64::consts::FRAC_PI_2)).tan()
    };
    // rotate the harmonics into the wind-shaft frame (ψ from downstream): the sine and
    // cosine of the wind azimuth atan2(μ_y, μ_x)
    let (sb, cb) = if mu_xy > 1e-6 {
        (mu.y / mu_xy, mu.x / mu_xy)
    } else {
        (0.0, 1.0)
    };
    let nw = [nu[0], cb * nu[1] + sb * nu[2], -sb * nu[1] + cb * nu[2]];
    // L⁻¹ ν_W (docs/physics-sm1.md §4)
    let k = 15.0 * std::f64::consts::PI / 64.0 * x;
    let c = 2.0 * (1.0 - x * x);
    let d = 0.5 * c + k * k;
    let l0 = (c * nw[0] + k * nw[2]) / d;
    let lc = (-k * nw[0] + 0.5 * nw[2]) / d;
    let ls = nw[1] / (2.0 * (1.0 + x * x));
    // V̂ L⁻¹ ν, back to S
    let r = [vt * l0, vm * ls, vm * lc];
    let rs = [r[0], cb * r[1] - sb * r[2], sb * r[1] + cb * r[2]];
    let f = [ct, -cl, -cm];
    let m_c = 16.0 / (45.0 * std::f64::consts::PI);
    [
        p.omega * (f[0] - rs[0]) / p.m11,
        p.omega * (f[1] - rs[1]) / m_c,
        p.omega * (f[2] - rs[2]) / m_c,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uh60_like(q: Quadrature) -> MainRotorParams {
        MainRotorParams {
            radius: 8.178,
            omega: 27.0,
            chord: 0.527,
            hinge_offset: 0.381,
            blade_mass: 116.5,
            s_beta: 385.7,
            i_beta: 2050.8,
            shaft_tilt: 0.0,
            hub: V3::zeros(),
            swashplate_phase: 0.0,
            speed_of_sound: 340.3,
            m11: 8.0 / (3.0 * std::f64::consts::PI),
            induced_factor: 1.0,
            profile_drag_increment: 0.0,
            // linear −18° twist, relative to the root
            stations: MainRotorParams::stations(8.178, 0.381, 0.1305, 0.97, q, &|r| {
                -18f64.to_radians() * (r - 0.1305)
            }),
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in 1..12 {
            let (x, w) = gauss_legendre(n);
            for deg in 0..(2 * n) {
                let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert!((s - exact).abs() < 1e-13, "n={n} deg={deg}: {s} vs {exact}");
            }
        }
    }

    #[test]
    fn equal_area_stations_cover_the_blade() {
        let s =
            MainRotorParams::stations(8.0, 0.4, 0.13, 0.97, Quadrature::EqualArea(10), &|_| 0.0);
        let span: f64 = s.iter().map(|s| s.dr).sum();
        assert!((span - 8.0 * (1.0 - 0.13)).abs() < 1e-12);
        // equal areas: the annuli between consecutive segment edges have equal area
        let mut edges = vec![0.13f64];
        for st in &s {
            edges.push(edges.last().unwrap() + st.dr / 8.0);
        }
        let areas: Vec<f64> = edges
            .windows(2)
            .map(|e| e[1] * e[1] - e[0] * e[0])
            .collect();
        for w in areas.windows(2) {
            assert!((w[0] - w[1]).abs() < 1e-12);
        }
    }

    /// The blade-element thrust integral converges as the number of Gauss stations grows.
    #[test]
    fn blade_element_integral_converges_with_stations() {
        let air = ThinAirfoil {
            lift_slope: 5.73,
            cd0: 0.01,
        };
        let hub = HubMotion {
            v_air: V3::new(40.0, 0.0, 2.0),
            w: V3::zeros(),
        };
        let nu = [0.03, 0.005, 0.01];
        let thrust = |n: usize| {
            let p = uh60_like(Quadrature::Gauss(n));
            let a = blade_aero(0.7, 0.05, 0.1, 0.25, &nu, &hub, 1.225, &p, &air);
            -a.force.z
        };
        let reference = thrust(40);
        let e4 = (thrust(4) - reference).abs() / reference.abs();
        let e8 = (thrust(8) - reference).abs() / reference.abs();
        let e16 = (thrust(16) - reference).abs() / reference.abs();
        assert!(e8 < e4 && e16 < e8, "{e4} {e8} {e16}");
        assert!(e8 < 1e-4, "8 Gauss points: rel. error {e8}");
        // GenHel's equal-area segments converge too, more slowly (first order: the tip-loss
        // edge falls inside a segment)
        let ea = |n: usize| {
            let p = uh60_like(Quadrature::EqualArea(n));
            let a = blade_aero(0.7, 0.05, 0.1, 0.25, &nu, &hub, 1.225, &p, &air);
            ((-a.force.z) - reference).abs() / reference.abs()
        };
        let (e10, e40, e160) = (ea(10), ea(40), ea(160));
        assert!(e40 < e10 && e160 < e40 && e160 < 0.01, "{e10} {e40} {e160}");
    }

    #[test]
    fn atan2_lanes_is_libm_atan2_to_a_few_ulps() {
        let mut worst = 0.0f64;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for k in 0..200_000 {
            let scale = 10f64.powi((k % 13) - 6);
            let y = [rnd() * scale, rnd(), rnd() * 300.0, rnd() * scale];
            let x = [rnd(), rnd() * scale, rnd() * 1e-3, -rnd().abs() * scale];
            let a = atan2_lanes(&y, &x);
            for l in 0..4 {
                let want = y[l].atan2(x[l]);
                worst = worst.max((a[l] - want).abs() / want.abs().max(f64::MIN_POSITIVE));
            }
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        // signed zeros, axes, infinities and NaN as libm
        let sp = [0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NAN, 0.0, 2.0];
        for &y in &sp {
            for &x in &sp {
                let a = atan2_lanes(&[y; 4], &[x; 4])[0];
                let want = y.atan2(x);
                assert!(
                    a == want && a.is_sign_negative() == want.is_sign_negative()
                        || (a.is_nan() && want.is_nan()),
                    "atan2({y}, {x}) = {a}, libm {want}"
                );
            }
        }
    }

    /// The four-lane strip loop is the per-blade strip theory, rearranged (sums over the
    /// stations then the blade frame): equal to rounding, for both quadratures and sections.
    #[test]
    fn rotor_aero_equals_blade_aero_per_blade() {
        let air = ThinAirfoil {
            lift_slope: 5.73,
            cd0: 0.01,
        };
        let sc1095 = crate::heli::fixture::airfoil();
        let hub = HubMotion {
            v_air: V3::new(-35.0, 6.0, 3.0),
            w: V3::new(0.2, -0.1, 0.3),
        };
        let nu = [0.03, -0.004, 0.012];
        for q in [Quadrature::Gauss(8), Quadrature::EqualArea(15)] {
            let mut p = uh60_like(q);
            p.induced_factor = 1.1;
            p.profile_drag_increment = 0.002;
            let psi0 = 0.3;
            let beta = [0.05, -0.02, 0.1, 0.07];
            let blades = RotorBlades {
                frames: std::array::from_fn(|i| {
                    BladeFrame::new(psi0 + i as f64 * std::f64::consts::FRAC_PI_2, beta[i])
                }),
                beta_dot: [0.3, -0.5, 0.1, 0.0],
                theta_root: [0.25, 0.31, 0.18, 0.22],
            };
            let check = |a: &[BladeAero; 4], sec: &dyn Fn(usize) -> BladeAero| {
                for (i, ai) in a.iter().enumerate() {
                    let b = sec(i);
                    let sc = b.force.norm();
                    let mc = b.m_hub.norm();
                    assert!((ai.force - b.force).norm() < 1e-12 * sc, "{i}");
                    assert!((ai.m_hinge - b.m_hinge).norm() < 1e-12 * mc, "{i}");
                    assert!((ai.m_hub - b.m_hub).norm() < 1e-12 * mc, "{i}");
                    assert!((ai.m_flap - b.m_flap).abs() < 1e-12 * mc, "{i}");
                }
            };
            let one = |i: usize, s: &dyn SectionAero| {
                let psi = psi0 + i as f64 * std::f64::consts::FRAC_PI_2;
                blade_aero(
                    psi,
                    beta[i],
                    blades.beta_dot[i],
                    blades.theta_root[i],
                    &nu,
                    &hub,
                    1.225,
                    &p,
                    s,
                )
            };
            check(&rotor_aero(&blades, &nu, &hub, 1.225, &p, &air), &|i| {
                one(i, &air)
            });
            check(&rotor_aero(&blades, &nu, &hub, 1.225, &p, &sc1095), &|i| {
                one(i, &sc1095)
            });
        }
    }

    /// [`BladeKinematics::linear`] is the linear part of [`BladeKinematics::inertial`].
    #[test]
    fn blade_linear_part_is_the_inertial_loads_difference() {
        let p = uh60_like(Quadrature::Gauss(8));
        let f = BladeFrame::new(2.1, 0.08);
        let w = V3::new(0.1, -0.3, 0.2);
        let k = BladeKinematics::new(&f, 0.4, &w, &p);
        let aero = BladeAero::default();
        let g = V3::new(0.5, -0.2, 9.6);
        let l = k.linear(&p);
        let base = k.inertial(0.0, &V3::zeros(), &V3::zeros(), &g, &aero, &p);
        let close = |a: V3, b: V3, s: f64| assert!((a - b).norm() < 1e-11 * s, "{a} vs {b}");
        for j in 0..3 {
            let mut u = V3::zeros();
            u[j] = 1.0;
            let d_ao = k.inertial(0.0, &V3::zeros(), &u, &g, &aero, &p);
            close(d_ao.force - base.force, -u * p.blade_mass, 1e4);
            close(d_ao.moment - base.moment, l.m_ao * u, 1e4);
            let dr = d_ao.flap_residual - base.flap_residual;
            assert!((dr - l.r_ao[j]).abs() < 1e-9);
            let d_dw = k.inertial(0.0, &u, &V3::zeros(), &g, &aero, &p);
            close(d_dw.force - base.force, l.f_dw * u, 1e4);
            close(d_dw.moment - base.moment, l.m_dw * u, 1e4);
            let dr = d_dw.flap_residual - base.flap_residual;
            assert!((dr - l.r_dw[j]).abs() < 1e-9);
        }
        let d_b = k.inertial(1.0, &V3::zeros(), &V3::zeros(), &g, &aero, &p);
        close(d_b.force - base.force, l.f_b, 1e4);
        close(d_b.moment - base.moment, l.m_b, 1e4);
        assert!((d_b.flap_residual - base.flap_residual - l.r_b).abs() < 1e-9);
    }

    #[test]
    fn hinge_moment_about_the_hinge_axis_is_the_flap_equation() {
        // h·M_H,i = −(flap residual): the hinge transmits no moment about its axis.
        let p = uh60_like(Quadrature::Gauss(8));
        let air = ThinAirfoil {
            lift_slope: 5.73,
            cd0: 0.01,
        };
        let hub = HubMotion {
            v_air: V3::new(30.0, -3.0, 1.0),
            w: V3::new(0.1, -0.2, 0.05),
        };
        let (psi, beta, bd, bdd) = (1.1, 0.07, 0.3, -2.0);
        let aero = blade_aero(
            psi,
            beta,
            bd,
            0.2,
            &[0.04, 0.0, 0.01],
            &hub,
            1.225,
            &p,
            &air,
        );
        let f = BladeFrame::new(psi, beta);
        let a_o = V3::new(0.5, -0.3, 1.0);
        let dw = V3::new(0.2, 0.1, -0.1);
        let g = V3::new(0.3, 0.1, 9.7);
        let bi = blade_inertial(&f, bd, bdd, &hub.w, &dw, &a_o, &g, &aero, &p);
        // moment about the hinge point = moment about O − hinge × F
        let m_h = bi.moment - (f.e_r * p.hinge_offset).cross(&bi.force);
        assert!(
            (f.h.dot(&m_h) + bi.flap_residual).abs() < 1e-9 * aero.m_flap.abs().max(1.0),
            "{} vs {}",
            f.h.dot(&m_h),
            bi.flap_residual
        );
    }

    #[test]
    fn pitt_peters_hover_steady_state_is_momentum_theory() {
        let p = uh60_like(Quadrature::Gauss(8));
        let ct = 0.00567;
        let mut nu = [0.01, 0.0, 0.0];
        for _ in 0..20000 {
            let d = pitt_peters(&nu, &V3::zeros(), ct, 0.0, 0.0, &p);
            for i in 0..3 {
                nu[i] += 1e-3 * d[i];
            }
        }
        assert!((nu[0] - (ct / 2.0).sqrt()).abs() < 1e-9, "{}", nu[0]);
    }

    #[test]
    fn pitt_peters_forward_flight_steady_state_is_glauert_with_skew_gradient() {
        let p = uh60_like(Quadrature::Gauss(8));
        let ct = 0.0055;
        let mu = V3::new(0.2, 0.0, -0.01); // slightly nose-down disc
        let mut nu = [0.02, 0.0, 0.0];
        for _ in 0..40000 {
            let d = pitt_peters(&nu, &mu, ct, 0.0, 0.0, &p);
            for i in 0..3 {
                nu[i] += 1e-3 * d[i];
            }
        }
        let lam = nu[0] - mu.z;
        let glauert = ct / (2.0 * (mu.x * mu.x + lam * lam).sqrt());
        assert!((nu[0] - glauert).abs() < 1e-9 * glauert.max(1.0));
        // νc/ν0 = (15π/32) tan(χ/2)
        let chi = mu.x.atan2(lam);
        let ratio = 15.0 * std::f64::consts::PI / 32.0 * (0.5 * chi).tan();
        assert!(
            (nu[2] / nu[0] - ratio).abs() < 1e-6,
            "{} vs {}",
            nu[2] / nu[0],
            ratio
        );
        assert!(nu[1].abs() < 1e-12);
        // sideward flight: the same fore–aft gradient appears along the flow (rotated)
        let mu_side = V3::new(0.0, 0.2, -0.01);
        let mut nu = [0.02, 0.0, 0.0];
        for _ in 0..40000 {
            let d = pitt_peters(&nu, &mu_side, ct, 0.0, 0.0, &p);
            for i in 0..3 {
                nu[i] += 1e-3 * d[i];
            }
        }
        // wind from the right: more downwash downstream, on the left (ψ = 270°): νs < 0
        assert!((nu[1] / nu[0] + ratio).abs() < 1e-6 && nu[2].abs() < 1e-9);
    }
}
