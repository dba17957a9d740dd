//! Airframe aerodynamics of the UH-60A (GenHel, NASA CR-166309): fuselage, stabilator,
//! vertical fin and a hub/pylon drag term, with the main-rotor wash at each of them.
//!
//! Frames: body axes x forward, y right, z down, origin at the CG. All velocities are
//! velocities *of the airframe point relative to the air* (the air's own velocity is
//! subtracted), so the main-rotor wash, an air velocity down (+z) and aft (−x), is
//! *subtracted*: a point in the wash moves up and forward relative to the air.
//!
//! Data meaning (CR-166309 via the mscsim-docs transcription and the J-GenHel code,
//! `python/helitow/data/uh60/README.md` and `docs/physics-sm1.md` §6):
//! - Fuselage: dimensional tables about the reference point FS 345.5 / WL 234.0, in wind
//!   axes, against α_WF = atan2(w, |u|) (−90…90°, so backward flight reuses the forward
//!   data, as GenHel does) and ψ_WF = −β, β = asin(v/|V|). Values are ft² (force/q) and
//!   ft³ (moment/q) and are scaled here by [`FuselageParams::area_scale`] and
//!   [`FuselageParams::volume_scale`] (0.092903 and 0.0283168 for the tables as shipped).
//!   Wind axes are the standard ones: x_w along the velocity, D along −x_w, side force Y
//!   along y_w (≈ +y body), lift L along −z_w (≈ up); the moments R, M, N are about x_w,
//!   y_w, z_w (roll right, pitch nose up, yaw nose right at α = β = 0). The table signs
//!   check out physically: wind from the left (β < 0, ψ_WF > 0) gives Y > 0 (pushed
//!   right) and N > 0 (the bare fuselage is directionally unstable).
//! - Rotor wash at the fuselage: the local velocity gets (+k_x ν0ΩR, 0, −k_z ν0ΩR), with
//!   k_x = ekxwf(χ, A1) and k_z = ekzwf(χ, A1) (GenHel: VXIWF = +EKXWF·λ0ΩR,
//!   VZIWF = −EKZWF·λ0ΩR). In hover α_WF → −90° and the D/q = 150 ft² "drag" is the
//!   download.
//! - Surfaces: `C_X` is a drag coefficient (even in α, along −V), `C_Z` / `C_Y` a lift
//!   coefficient (odd in α, perpendicular to V and to the span), per the surface area;
//!   the same use as J-GenHel (`CDTAIL`, `CLTAIL`). Beyond ±90° (reverse flow) the table
//!   is mirrored, C_D(180° − α) = C_D(α), C_L(180° − α) = −C_L(α) (thin-plate symmetry).
//! - Stabilator incidence i_h [deg] is positive trailing edge down = leading edge up =
//!   a nose-up rotation of the surface about +y body, so it *adds* to the local α. In
//!   hover the wash comes from above (local α ≈ −90°) and i_h = +39° turns the surface
//!   towards the wash (local α ≈ −51°), cutting the download and its nose-up moment —
//!   which is what the low-speed schedule is for.
//! - Fin: the stabilator model rolled −90° about x (J-GenHel `PHITAIL = −90`): its local
//!   "α" is the local sideslip atan2(v, u), and a positive C_Y pushes the fin to −y. The
//!   table's C_Y(0) = −0.06 (fin camber) gives a side force to the right in forward flight,
//!   unloading the tail rotor.

use super::tables::{Table1, Table2};
use crate::math::V3;

/// [m² per ft²].
pub const FT2_TO_M2: f64 = 0.092903;
/// [m³ per ft³].
pub const FT3_TO_M3: f64 = 0.0283168;
/// [m per in].
pub const IN_TO_M: f64 = 0.0254;

/// Body-axis offset [m] of a point at stations (FS, WL, BL) [in] from the CG at
/// (FS_cg, WL_cg, BL_cg) [in]: x = −(FS − FS_cg), y = BL − BL_cg, z = −(WL − WL_cg).
pub fn station_to_body(point: [f64; 3], cg: [f64; 3]) -> V3 {
    V3::new(
        -(point[0] - cg[0]) * IN_TO_M,
        (point[2] - cg[2]) * IN_TO_M,
        -(point[1] - cg[1]) * IN_TO_M,
    )
}

/// Force [N] and moment about the CG [N m], body axes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Loads {
    pub force: V3,
    pub moment: V3,
}

impl std::ops::Add for Loads {
    type Output = Loads;
    fn add(self, o: Loads) -> Loads {
        Loads {
            force: self.force + o.force,
            moment: self.moment + o.moment,
        }
    }
}

/// Fuselage data.
#[derive(Debug, Clone)]
pub struct FuselageParams {
    /// α_WF [deg] → D/q, L/q [table area], M/q [table volume] (`uh60_aero_fuselage_alfwf`).
    pub alpha_tab: Table1,
    /// ψ_WF [deg] → Y/q [area], R/q, N/q [volume], ΔD/q [area] (`uh60_aero_fuselage_psiwf`).
    pub psi_tab: Table1,
    /// ψ_WF [deg] → ΔL/q, ΔM/q (`uh60_aero_fuselage_psiwf2`, ±30°, held constant beyond:
    /// the data book gives nothing further out).
    pub psi_lift_tab: Table1,
    /// In-plane (aft) rotor-wash factor k_x(χ [deg], A1 [deg]) (`uh60_fuselage_chipmr_ekxwf`).
    pub ekx: Table2,
    /// Downwash factor k_z(χ [deg], A1 [deg]) (`uh60_fuselage_chipmr_ekzwf`).
    pub ekz: Table2,
    /// Reference point (FS 345.5 / WL 234.0) from the CG, body axes [m].
    pub r_ref: V3,
    /// Table force/q units → m² (0.092903 for ft²).
    pub area_scale: f64,
    /// Table moment/q units → m³ (0.0283168 for ft³).
    pub volume_scale: f64,
}

/// Stabilator incidence schedule (GenHel, NASA CR-166309, as coded in J-GenHel; rate and
/// lateral-acceleration terms omitted):
/// i = i0 − clip(V − v_start, 0, v_span)·[k_v + k_c·(clip(c1 − c, 0, c1_span) +
/// clip(c2 − c, 0, c2_span))] − k_hs·clip(V − v_hs, 0, v_hs_span), clipped to
/// [i_min, i_max]; V [kt] (equivalent airspeed in GenHel), c collective stick [%], i [deg].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabSchedule {
    pub i0: f64,
    pub v_start: f64,
    pub v_span: f64,
    pub k_v: f64,
    pub k_c: f64,
    pub c1: f64,
    pub c1_span: f64,
    pub c2: f64,
    pub c2_span: f64,
    pub k_hs: f64,
    pub v_hs: f64,
    pub v_hs_span: f64,
    pub i_min: f64,
    pub i_max: f64,
    /// Fixed incidence [deg] instead of the schedule.
    pub fixed: Option<f64>,
}

impl StabSchedule {
    /// The GenHel numbers: 42, 30, 50, 0.67, 0.003286, 70, 20, 50, 50, 0.1119, 80, 67,
    /// −8, 39.
    pub fn genhel() -> Self {
        Self {
            i0: 42.0,
            v_start: 30.0,
            v_span: 50.0,
            k_v: 0.67,
            k_c: 0.003286,
            c1: 70.0,
            c1_span: 20.0,
            c2: 50.0,
            c2_span: 50.0,
            k_hs: 0.1119,
            v_hs: 80.0,
            v_hs_span: 67.0,
            i_min: -8.0,
            i_max: 39.0,
            fixed: None,
        }
    }

    /// Incidence [deg], positive trailing edge down, at airspeed `v_kt` [kt] and
    /// collective stick `collective_pct` [%].
    pub fn incidence_deg(&self, v_kt: f64, collective_pct: f64) -> f64 {
        if let Some(i) = self.fixed {
            return i;
        }
        let clip = |x: f64, hi: f64| x.clamp(0.0, hi);
        let c = collective_pct;
        let i = self.i0
            - clip(v_kt - self.v_start, self.v_span)
                * (self.k_v
                    + self.k_c
                        * (clip(self.c1 - c, self.c1_span) + clip(self.c2 - c, self.c2_span)))
            - self.k_hs * clip(v_kt - self.v_hs, self.v_hs_span);
        i.clamp(self.i_min, self.i_max)
    }
}

/// Stabilator data.
#[derive(Debug, Clone)]
pub struct StabilatorParams {
    /// Planform area [m²].
    pub area: f64,
    /// Aerodynamic centre from the CG, body axes [m].
    pub position: V3,
    /// Local α [deg] → C_X (drag), C_Z (lift) (`uh60_aero_stab_h`).
    pub coef: Table1,
    /// Aircraft α [deg] → dynamic-pressure ratio η_h (`uh60_stab_h_press_loss`).
    pub eta: Table1,
    /// Aircraft α [deg] → fuselage downwash ε_h [deg] (`uh60_stab_h_f_downwash`).
    pub eps: Table1,
    /// In-plane (aft) main-rotor wash factor at the tail (χ [deg], A1 [deg])
    /// (`uh60_stab_h_mr_inplane`).
    pub ekx: Table2,
    /// Main-rotor downwash factor at the tail (χ [deg], A1 [deg]) (`uh60_stab_h_mr_downwash`).
    pub ekz: Table2,
    pub schedule: StabSchedule,
}

/// Vertical-fin data.
#[derive(Debug, Clone)]
pub struct FinParams {
    /// Area [m²].
    pub area: f64,
    /// Aerodynamic centre from the CG, body axes [m].
    pub position: V3,
    /// Local β [deg] → C_X (drag), C_Y (lift; positive pushes the fin to −y)
    /// (`uh60_aero_stab_v`).
    pub coef: Table1,
    /// Aircraft β [deg] → sidewash σ [deg] (`uh60_stab_v_f_sidewash`; sources disagree,
    /// `data/uh60/README.md`). The local side velocity is v − u·σ·`sidewash_scale`.
    pub sidewash: Table1,
    /// Multiplies the sidewash table (1 as shipped; 0 switches it off).
    pub sidewash_scale: f64,
    /// Aircraft β [deg] → dynamic-pressure ratio η_v (`uh60_stab_v_press_loss`).
    pub eta: Table1,
    /// Apply the main-rotor wash at the tail (the stabilator's factors) to the fin too, as
    /// J-GenHel does.
    pub rotor_wash: bool,
}

/// All airframe data.
#[derive(Debug, Clone)]
pub struct AirframeParams {
    pub fuselage: FuselageParams,
    pub stabilator: StabilatorParams,
    pub fin: FinParams,
    /// Extra drag area of hub, pylon and gear [m²] (E: ≈ 10–12 ft², docs/physics-sm1.md §6).
    pub hub_drag_area: f64,
    /// Where the hub drag acts, from the CG, body axes [m] (the main-rotor hub).
    pub hub_position: V3,
}

/// The tables of [`AirframeParams::uh60`], as built from the packaged CSV files
/// (`python/helitow/data/uh60/`, unchanged: fuselage values in ft², ft³).
#[derive(Debug, Clone)]
pub struct AirframeTables {
    /// `uh60_aero_fuselage_alfwf.csv` (3 columns).
    pub fus_alpha: Table1,
    /// `uh60_aero_fuselage_psiwf.csv` (4 columns).
    pub fus_psi: Table1,
    /// `uh60_aero_fuselage_psiwf2.csv` (2 columns).
    pub fus_psi_lift: Table1,
    /// `uh60_fuselage_chipmr_ekxwf.csv`, y = A1 (−6, 0, 6).
    pub fus_ekx: Table2,
    /// `uh60_fuselage_chipmr_ekzwf.csv`, y = A1 (−6, 0, 6).
    pub fus_ekz: Table2,
    /// `uh60_aero_stab_h.csv` (2 columns).
    pub stab_coef: Table1,
    /// `uh60_stab_h_press_loss.csv`.
    pub stab_eta: Table1,
    /// `uh60_stab_h_f_downwash.csv`.
    pub stab_eps: Table1,
    /// `uh60_stab_h_mr_inplane.csv`, y = A1 (−6, 0, 6).
    pub stab_ekx: Table2,
    /// `uh60_stab_h_mr_downwash.csv`, y = A1 (−6, 0, 6).
    pub stab_ekz: Table2,
    /// `uh60_aero_stab_v.csv` (2 columns).
    pub fin_coef: Table1,
    /// `uh60_stab_v_press_loss.csv`.
    pub fin_eta: Table1,
    /// `uh60_stab_v_f_sidewash.csv`.
    pub fin_sidewash: Table1,
}

/// The A1 breakpoints [deg] of the interference tables.
pub const A1_BREAKPOINTS: [f64; 3] = [-6.0, 0.0, 6.0];

/// Geometry of [`AirframeParams::uh60`]: stations as (FS, WL, BL) [in], areas [m²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirframeGeometry {
    pub cg: [f64; 3],
    pub fuselage_ref: [f64; 3],
    pub stabilator: [f64; 3],
    pub stabilator_area: f64,
    pub fin: [f64; 3],
    pub fin_area: f64,
    pub hub: [f64; 3],
    pub hub_drag_area: f64,
}

impl AirframeParams {
    /// Assemble the UH-60A airframe from the packaged tables (fuselage tables in ft², ft³)
    /// and the geometry. Checks the column counts.
    pub fn uh60(
        t: AirframeTables,
        g: &AirframeGeometry,
        schedule: StabSchedule,
    ) -> Result<Self, String> {
        let need = |name: &str, tab: &Table1, n: usize| {
            if tab.ncols() == n {
                Ok(())
            } else {
                Err(format!("{name}: {} columns, need {n}", tab.ncols()))
            }
        };
        need("fus_alpha", &t.fus_alpha, 3)?;
        need("fus_psi", &t.fus_psi, 4)?;
        need("fus_psi_lift", &t.fus_psi_lift, 2)?;
        need("stab_coef", &t.stab_coef, 2)?;
        need("stab_eta", &t.stab_eta, 1)?;
        need("stab_eps", &t.stab_eps, 1)?;
        need("fin_coef", &t.fin_coef, 2)?;
        need("fin_eta", &t.fin_eta, 1)?;
        need("fin_sidewash", &t.fin_sidewash, 1)?;
        for (name, v) in [
            ("stabilator_area", g.stabilator_area),
            ("fin_area", g.fin_area),
            ("hub_drag_area", g.hub_drag_area),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!("{name} = {v}: must be finite and ≥ 0"));
            }
        }
        Ok(Self {
            fuselage: FuselageParams {
                alpha_tab: t.fus_alpha,
                psi_tab: t.fus_psi,
                psi_lift_tab: t.fus_psi_lift,
                ekx: t.fus_ekx,
                ekz: t.fus_ekz,
                r_ref: station_to_body(g.fuselage_ref, g.cg),
                area_scale: FT2_TO_M2,
                volume_scale: FT3_TO_M3,
            },
            stabilator: StabilatorParams {
                area: g.stabilator_area,
                position: station_to_body(g.stabilator, g.cg),
                coef: t.stab_coef,
                eta: t.stab_eta,
                eps: t.stab_eps,
                ekx: t.stab_ekx,
                ekz: t.stab_ekz,
                schedule,
            },
            fin: FinParams {
                area: g.fin_area,
                position: station_to_body(g.fin, g.cg),
                coef: t.fin_coef,
                sidewash: t.fin_sidewash,
                sidewash_scale: 1.0,
                eta: t.fin_eta,
                rotor_wash: true,
            },
            hub_drag_area: g.hub_drag_area,
            hub_position: station_to_body(g.hub, g.cg),
        })
    }
}

/// Flight condition seen by the airframe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirframeInput {
    /// Velocity of the aircraft CG relative to the air, body axes [m/s].
    pub v_b: V3,
    /// Body angular velocity [rad/s].
    pub omega_b: V3,
    /// Air density [kg/m³].
    pub rho: f64,
    /// Main-rotor uniform inflow ratio ν0 [-] (positive down through the disc).
    pub lambda0: f64,
    /// Main-rotor tip speed ΩR [m/s].
    pub omega_r: f64,
    /// Wake-skew argument of the interference tables [rad] (clamped to 0…100°); GenHel
    /// uses χ = atan2(μ_x, |ν0 − μ_z|) + A1, see [`interference_skew`].
    pub chi: f64,
    /// Longitudinal flapping A1 = −β1c [deg] (positive: disc tilted aft), the second
    /// argument of the interference tables (clamped to ±6°).
    pub a1s_deg: f64,
    /// Collective stick [%] for the stabilator schedule.
    pub collective_pct: f64,
    /// Airspeed for the stabilator schedule [kt] (GenHel: equivalent airspeed).
    pub speed_kt: f64,
}

/// Wake-skew argument [rad] of the interference tables as GenHel forms it:
/// χ = atan2(μ_x, |ν0 − μ_z|) + A1, with μ_x, μ_z the hub advance ratios in shaft axes
/// (μ_z > 0 descending), ν0 the uniform inflow and A1 [deg] as in [`AirframeInput`].
pub fn interference_skew(mu_x: f64, mu_z: f64, lambda0: f64, a1s_deg: f64) -> f64 {
    mu_x.atan2((lambda0 - mu_z).abs()) + a1s_deg.to_radians()
}

/// Component loads and the angles behind them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AirframeOut {
    pub fuselage: Loads,
    pub stabilator: Loads,
    pub fin: Loads,
    pub hub: Loads,
    pub total: Loads,
    /// α_WF, ψ_WF used in the fuselage tables [deg].
    pub alpha_wf_deg: f64,
    pub psi_wf_deg: f64,
    /// Fuselage dynamic pressure [Pa].
    pub q_fuselage: f64,
    /// Stabilator incidence [deg] and local angle of attack [deg].
    pub stab_incidence_deg: f64,
    pub stab_alpha_deg: f64,
    /// Fin local sideslip [deg].
    pub fin_beta_deg: f64,
}

/// Total airframe force [N] and moment about the CG [N m], body axes.
pub fn airframe_loads(inp: &AirframeInput, p: &AirframeParams) -> (V3, V3) {
    let o = airframe_loads_detailed(inp, p);
    (o.total.force, o.total.moment)
}

/// As [`airframe_loads`], with the components.
pub fn airframe_loads_detailed(inp: &AirframeInput, p: &AirframeParams) -> AirframeOut {
    airframe_loads_in(inp, p, &TailFlow::new(inp, &p.stabilator))
}

/// Total airframe force and moment (as [`airframe_loads`]) and the tail rotor's air
/// velocity (as [`tail_rotor_air_velocity`]), sharing the aircraft angles and the
/// main-rotor wash at the tail (the same values, computed once).
pub fn airframe_loads_and_tail_velocity(inp: &AirframeInput, p: &AirframeParams) -> ((V3, V3), V3) {
    let tf = TailFlow::new(inp, &p.stabilator);
    let o = airframe_loads_in(inp, p, &tf);
    (
        (o.total.force, o.total.moment),
        tail_rotor_air_velocity_in(inp, p, &tf),
    )
}

/// The aircraft angles [deg] ([`aircraft_angles_deg`]) and the main-rotor wash at the tail
/// (the stabilator's wash tables), shared by the stabilator, the fin and the tail rotor.
struct TailFlow {
    alpha_ac: f64,
    beta_ac: f64,
    wash: V3,
}

impl TailFlow {
    #[inline]
    fn new(inp: &AirframeInput, stab: &StabilatorParams) -> Self {
        let (alpha_ac, beta_ac) = aircraft_angles_deg(&inp.v_b);
        TailFlow {
            alpha_ac,
            beta_ac,
            wash: wash_correction(inp, &stab.ekx, &stab.ekz),
        }
    }
}

fn airframe_loads_in(inp: &AirframeInput, p: &AirframeParams, tf: &TailFlow) -> AirframeOut {
    let (fuselage, alpha_wf_deg, psi_wf_deg, q_fuselage) = fuselage_loads(inp, &p.fuselage);
    let (stabilator, stab_incidence_deg, stab_alpha_deg) =
        stabilator_loads_in(inp, &p.stabilator, tf);
    let (fin, fin_beta_deg) = fin_loads_in(inp, &p.fin, tf);
    let hub = point_drag(inp, p.hub_drag_area, p.hub_position);
    AirframeOut {
        fuselage,
        stabilator,
        fin,
        hub,
        total: fuselage + stabilator + fin + hub,
        alpha_wf_deg,
        psi_wf_deg,
        q_fuselage,
        stab_incidence_deg,
        stab_alpha_deg,
        fin_beta_deg,
    }
}

/// Main-rotor wash at a point as an air velocity would be *subtracted*: (k_x, 0, −k_z)·ν0ΩR
/// added to the point's velocity relative to the air.
#[inline]
fn wash_correction(inp: &AirframeInput, ekx: &Table2, ekz: &Table2) -> V3 {
    let vw = inp.lambda0 * inp.omega_r;
    if vw == 0.0 {
        return V3::zeros();
    }
    let chi = inp.chi.to_degrees();
    V3::new(
        ekx.eval(chi, inp.a1s_deg) * vw,
        0.0,
        -ekz.eval(chi, inp.a1s_deg) * vw,
    )
}

/// Aircraft angle of attack atan2(w, |u|) and sideslip asin(v/|V|) [deg] from the CG
/// velocity, the arguments of the tail interference tables (GenHel).
#[inline]
fn aircraft_angles_deg(v: &V3) -> (f64, f64) {
    let vxz = (v.x * v.x + v.z * v.z).sqrt();
    (
        v.z.atan2(v.x.abs()).to_degrees(),
        v.y.atan2(vxz).to_degrees(),
    )
}

/// Fuselage loads; also returns α_WF, ψ_WF [deg] and q [Pa].
pub fn fuselage_loads(inp: &AirframeInput, f: &FuselageParams) -> (Loads, f64, f64, f64) {
    let v = inp.v_b + inp.omega_b.cross(&f.r_ref) + wash_correction(inp, &f.ekx, &f.ekz);
    let vxz2 = v.x * v.x + v.z * v.z;
    let v2 = vxz2 + v.y * v.y;
    if v2 == 0.0 {
        return (Loads::default(), 0.0, 0.0, 0.0);
    }
    let vxz = vxz2.sqrt();
    let vm = v2.sqrt();
    let alpha = v.z.atan2(v.x.abs()).to_degrees();
    let beta = v.y.atan2(vxz);
    let psi = -beta.to_degrees();
    // Wind axes from the actual velocity direction.
    let (sa, ca) = if vxz > 0.0 {
        (v.z / vxz, v.x / vxz)
    } else {
        (0.0, 1.0)
    };
    let (sb, cb) = (v.y / vm, vxz / vm);
    let xw = V3::new(ca * cb, sb, sa * cb);
    let yw = V3::new(-ca * sb, cb, -sa * sb);
    let zw = V3::new(-sa, 0.0, ca);

    let ba = f.alpha_tab.bracket(alpha);
    let bp = f.psi_tab.bracket(psi);
    let bl = f.psi_lift_tab.bracket(psi);
    let drag = f.alpha_tab.eval_at(0, ba) + f.psi_tab.eval_at(3, bp);
    let lift = f.alpha_tab.eval_at(1, ba) + f.psi_lift_tab.eval_at(0, bl);
    let pitch = f.alpha_tab.eval_at(2, ba) + f.psi_lift_tab.eval_at(1, bl);
    let side = f.psi_tab.eval_at(0, bp);
    let roll = f.psi_tab.eval_at(1, bp);
    let yaw = f.psi_tab.eval_at(2, bp);

    let q = 0.5 * inp.rho * v2;
    let force = (q * f.area_scale) * (-drag * xw + side * yw - lift * zw);
    let m_ref = (q * f.volume_scale) * (roll * xw + pitch * yw + yaw * zw);
    let moment = m_ref + f.r_ref.cross(&force);
    (Loads { force, moment }, alpha, psi, q)
}

/// Drag area `area` [m²] acting at `r` [m] along −V (no rotor wash): the hub/pylon term.
pub fn point_drag(inp: &AirframeInput, area: f64, r: V3) -> Loads {
    let v = inp.v_b + inp.omega_b.cross(&r);
    let force = (-0.5 * inp.rho * area * v.norm()) * v;
    Loads {
        force,
        moment: r.cross(&force),
    }
}

/// Force [N] on a lifting surface with chord axis `xs`, span axis `ys` and normal `zs`
/// (body axes, right-handed: `zs` = `xs` × `ys`), moving at `v`
/// relative to the air; coefficients C_X (drag) and C_Z (lift) from `tab` against the
/// local α = atan2(v·zs, v·xs) [deg]. Returns the force and the local α [deg].
#[inline]
fn surface_force(v: V3, xs: V3, ys: V3, zs: V3, area: f64, tab: &Table1, rho: f64) -> (V3, f64) {
    let v2 = v.norm_squared();
    if v2 == 0.0 || area == 0.0 {
        return (V3::zeros(), 0.0);
    }
    let alpha = v.dot(&zs).atan2(v.dot(&xs)).to_degrees();
    let (a_tab, sign) = if alpha > 90.0 {
        (180.0 - alpha, -1.0)
    } else if alpha < -90.0 {
        (-180.0 - alpha, -1.0)
    } else {
        (alpha, 1.0)
    };
    let b = tab.bracket(a_tab);
    let cd = tab.eval_at(0, b);
    let cl = sign * tab.eval_at(1, b);
    let vm = v2.sqrt();
    let vhat = v / vm;
    let l = ys.cross(&vhat);
    let ln = l.norm();
    let ldir = if ln > 1e-12 { l / ln } else { V3::zeros() };
    let qs = 0.5 * rho * v2 * area;
    (qs * (cl * ldir - cd * vhat), alpha)
}

/// Stabilator loads; also returns the incidence and the local α [deg].
pub fn stabilator_loads(inp: &AirframeInput, s: &StabilatorParams) -> (Loads, f64, f64) {
    stabilator_loads_in(inp, s, &TailFlow::new(inp, s))
}

fn stabilator_loads_in(
    inp: &AirframeInput,
    s: &StabilatorParams,
    tf: &TailFlow,
) -> (Loads, f64, f64) {
    let inc = s.schedule.incidence_deg(inp.speed_kt, inp.collective_pct);
    if s.area == 0.0 {
        return (Loads::default(), inc, 0.0);
    }
    let eta = s.eta.eval(0, tf.alpha_ac).max(0.0);
    let eps = s.eps.eval(0, tf.alpha_ac).to_radians();
    let u = inp.v_b;
    let v_free = eta.sqrt() * V3::new(u.x, u.y, u.z - u.x * eps);
    let v = v_free + tf.wash + inp.omega_b.cross(&s.position);
    let (si, ci) = inc.to_radians().sin_cos();
    let xs = V3::new(ci, 0.0, -si);
    let ys = V3::new(0.0, 1.0, 0.0);
    let zs = V3::new(si, 0.0, ci);
    let (force, alpha) = surface_force(v, xs, ys, zs, s.area, &s.coef, inp.rho);
    (
        Loads {
            force,
            moment: s.position.cross(&force),
        },
        inc,
        alpha,
    )
}

/// Fin loads; also returns the local sideslip [deg]. `stab` supplies the main-rotor wash
/// factors at the tail.
pub fn fin_loads(inp: &AirframeInput, f: &FinParams, stab: &StabilatorParams) -> (Loads, f64) {
    fin_loads_in(inp, f, &TailFlow::new(inp, stab))
}

fn fin_loads_in(inp: &AirframeInput, f: &FinParams, tf: &TailFlow) -> (Loads, f64) {
    if f.area == 0.0 {
        return (Loads::default(), 0.0);
    }
    let eta = f.eta.eval(0, tf.beta_ac).max(0.0);
    let sigma = f.sidewash_scale * f.sidewash.eval(0, tf.beta_ac).to_radians();
    let u = inp.v_b;
    let mut v = eta.sqrt() * V3::new(u.x, u.y - u.x * sigma, u.z) + inp.omega_b.cross(&f.position);
    if f.rotor_wash {
        v += tf.wash;
    }
    let xs = V3::new(1.0, 0.0, 0.0);
    let ys = V3::new(0.0, 0.0, -1.0);
    let zs = V3::new(0.0, 1.0, 0.0);
    let (force, beta) = surface_force(v, xs, ys, zs, f.area, &f.coef, inp.rho);
    (
        Loads {
            force,
            moment: f.position.cross(&force),
        },
        beta,
    )
}

/// Velocity relative to the air to pass to [`super::tail_rotor::tail_rotor`] as its
/// `v_b`, with the tail interference of J-GenHel applied to the CG velocity:
/// √η_v·(u, v − u·σ, w − u·ε_h) + (k_x, 0, −k_z)·ν0ΩR (fin pressure ratio and sidewash,
/// fuselage downwash at the tail, main-rotor wash at the tail). The tail rotor adds
/// ω × r_TR itself.
pub fn tail_rotor_air_velocity(inp: &AirframeInput, p: &AirframeParams) -> V3 {
    tail_rotor_air_velocity_in(inp, p, &TailFlow::new(inp, &p.stabilator))
}

fn tail_rotor_air_velocity_in(inp: &AirframeInput, p: &AirframeParams, tf: &TailFlow) -> V3 {
    let eta = p.fin.eta.eval(0, tf.beta_ac).max(0.0);
    let sigma = p.fin.sidewash_scale * p.fin.sidewash.eval(0, tf.beta_ac).to_radians();
    let eps = p.stabilator.eps.eval(0, tf.alpha_ac).to_radians();
    let u = inp.v_b;
    eta.sqrt() * V3::new(u.x, u.y - u.x * sigma, u.z - u.x * eps) + tf.wash
}

#[cfg(test)]
mod tests {
    use super::*;

    const KT: f64 = 0.514444;

    fn tables() -> AirframeTables {
        crate::heli::fixture::airframe_tables()
    }

    fn geometry() -> AirframeGeometry {
        // GenHel's CG and an 11 ft² hub
        AirframeGeometry {
            cg: [358.0, 248.2, 0.0],
            hub_drag_area: 11.0 * FT2_TO_M2,
            ..crate::heli::fixture::airframe_geometry()
        }
    }

    fn params() -> AirframeParams {
        AirframeParams::uh60(tables(), &geometry(), StabSchedule::genhel()).unwrap()
    }

    fn input(v_b: V3) -> AirframeInput {
        AirframeInput {
            v_b,
            omega_b: V3::zeros(),
            rho: 1.225,
            lambda0: 0.0,
            omega_r: 27.0 * 8.178,
            chi: 0.0,
            a1s_deg: 0.0,
            collective_pct: 50.0,
            speed_kt: v_b.norm() / KT,
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn station_offsets() {
        let r = station_to_body([700.0, 244.0, 10.0], [358.0, 248.2, 0.0]);
        assert!(close(r.x, -342.0 * 0.0254, 1e-12));
        assert!(close(r.y, 0.254, 1e-12));
        assert!(close(r.z, 4.2 * 0.0254, 1e-12));
    }

    #[test]
    fn zero_airspeed_gives_zero_loads() {
        let p = params();
        let mut inp = input(V3::zeros());
        inp.omega_r = 220.8; // wash factors present, but λ0 = 0
        let o = airframe_loads_detailed(&inp, &p);
        assert_eq!(o.total, Loads::default());
        assert!(o.total.force.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn drag_at_zero_angles_is_table_value_plus_hub() {
        let p = params();
        let v = 60.0;
        let inp = input(V3::new(v, 0.0, 0.0));
        let q = 0.5 * 1.225 * v * v;
        let o = airframe_loads_detailed(&inp, &p);
        let want = -q * (23.58 * FT2_TO_M2 + p.hub_drag_area);
        assert!(close(o.fuselage.force.x + o.hub.force.x, want, 1e-12));
        // With the surfaces removed, the total is just that.
        let mut p0 = p.clone();
        p0.stabilator.area = 0.0;
        p0.fin.area = 0.0;
        let (f, _) = airframe_loads(&inp, &p0);
        assert!(close(f.x, want, 1e-12));
        // Fuselage lift at α = 0 is 1 ft² (up), pitching moment −90 ft³ (nose down) at the
        // reference point.
        assert!(close(o.fuselage.force.z, -q * FT2_TO_M2, 1e-12));
        let m_ref = o.fuselage.moment - p.fuselage.r_ref.cross(&o.fuselage.force);
        assert!(close(m_ref.y, -90.0 * q * FT3_TO_M3, 1e-12));
        // Whole-aircraft equivalent drag area at α = 0 [ft²]: fuselage + surfaces + hub.
        let area_ft2 = -o.total.force.x / q / FT2_TO_M2;
        assert!((33.0..37.0).contains(&area_ft2), "{area_ft2}");
    }

    #[test]
    fn fuselage_sideslip_symmetry() {
        // Side force, roll and yaw odd in sideslip; drag, lift and pitch even. Exact for
        // |β| ≤ 30°, where the ψ tables are odd/even, except ΔL/q (psiwf2 is not even:
        // 3 ft² at −10°, 5 ft² at +10°), which is symmetrised here. Fin left out: its
        // camber is asymmetric.
        let mut p = params();
        p.fin.area = 0.0;
        let real = p.clone();
        let x = p.fuselage.psi_lift_tab.x().to_vec();
        let even: Vec<f64> = x
            .iter()
            .map(|&a| p.fuselage.psi_lift_tab.eval(0, a.abs()))
            .collect();
        let dm = p.fuselage.psi_lift_tab.column(1).to_vec();
        p.fuselage.psi_lift_tab = Table1::new(x, vec![even, dm]).unwrap();
        let mk = |vm: f64, a: f64, b: f64| {
            input(V3::new(
                vm * b.cos() * a.cos(),
                vm * b.sin(),
                vm * b.cos() * a.sin(),
            ))
        };
        for beta_deg in [3.0f64, 12.0, 27.0] {
            let b = beta_deg.to_radians();
            for alpha_deg in [-8.0f64, 0.0, 6.0] {
                let a = alpha_deg.to_radians();
                let (ip, im) = (mk(50.0, a, b), mk(50.0, a, -b));
                let op = airframe_loads_detailed(&ip, &p);
                let om = airframe_loads_detailed(&im, &p);
                assert!(close(op.psi_wf_deg, -beta_deg, 1e-9));
                let (fp, fm) = (op.total.force, om.total.force);
                let (mp, mm) = (op.total.moment, om.total.moment);
                assert!(close(fp.y, -fm.y, 1e-9), "Y {} {}", fp.y, fm.y);
                assert!(close(fp.x, fm.x, 1e-9) && close(fp.z, fm.z, 1e-9));
                assert!(close(mp.x, -mm.x, 1e-9) && close(mp.z, -mm.z, 1e-9));
                assert!(close(mp.y, mm.y, 1e-9));
                // Wind from the right (β > 0) pushes the fuselage left.
                assert!(op.fuselage.force.y < 0.0);
            }
            // The shipped tables at α = 0: Y, roll, yaw odd and drag even still hold.
            let op = airframe_loads_detailed(&mk(50.0, 0.0, b), &real);
            let om = airframe_loads_detailed(&mk(50.0, 0.0, -b), &real);
            assert!(close(op.total.force.y, -om.total.force.y, 1e-9));
            assert!(close(op.total.force.x, om.total.force.x, 1e-9));
            assert!(close(op.total.moment.x, -om.total.moment.x, 1e-9));
            assert!(close(op.total.moment.z, -om.total.moment.z, 1e-9));
        }
    }

    #[test]
    fn moment_transfer_to_the_cg_is_r_cross_f() {
        let mut p = params();
        let inp = input(V3::new(40.0, 5.0, 4.0));
        let r = p.fuselage.r_ref;
        p.fuselage.r_ref = V3::zeros();
        let (l0, ..) = fuselage_loads(&inp, &p.fuselage);
        p.fuselage.r_ref = r;
        let (l1, ..) = fuselage_loads(&inp, &p.fuselage);
        assert!((l1.force - l0.force).norm() < 1e-9);
        assert!((l1.moment - (l0.moment + r.cross(&l0.force))).norm() < 1e-9);
    }

    #[test]
    fn forces_are_quadratic_in_speed_and_linear_in_density() {
        let p = params();
        let base = input(V3::new(30.0, 2.0, 3.0));
        let (f1, m1) = airframe_loads(&base, &p);
        let mut inp = base;
        inp.v_b *= 2.0; // same angles; keep the schedule speed fixed
        let (f2, m2) = airframe_loads(&inp, &p);
        assert!((f2 - 4.0 * f1).norm() < 1e-9 * f2.norm());
        assert!((m2 - 4.0 * m1).norm() < 1e-9 * m2.norm());
        let mut inp = base;
        inp.rho = 0.9;
        let (f3, _) = airframe_loads(&inp, &p);
        assert!((f3 - f1 * (0.9 / 1.225)).norm() < 1e-9 * f1.norm());
    }

    #[test]
    fn hover_rotor_wash_gives_download() {
        let p = params();
        let mut inp = input(V3::zeros());
        inp.lambda0 = 0.0533;
        inp.omega_r = 220.8;
        let o = airframe_loads_detailed(&inp, &p);
        assert!(close(o.alpha_wf_deg, -90.0, 1e-12));
        let vw = 1.12 * 0.0533 * 220.8;
        let q = 0.5 * 1.225 * vw * vw;
        // Fuselage: D/q(−90°) = 150 ft² along the relative wind, i.e. down (+z).
        assert!(close(o.fuselage.force.z, q * 150.0 * FT2_TO_M2, 1e-9));
        // L/q(−90°) = −24 ft²: lift is perpendicular to the (vertical) flow, here horizontal;
        // positive lift at α = −90° points aft, so −24 ft² pushes forward.
        assert!(close(o.fuselage.force.x, q * 24.0 * FT2_TO_M2, 1e-9));
        // Tail in hover: wash factors −0.40 in-plane (air moving forward, entrained towards
        // the wake) and 0.40 down, so the flow meets the tail from above and behind.
        assert!(close(o.stab_incidence_deg, 39.0, 1e-12));
        let (si, ci) = 39f64.to_radians().sin_cos();
        let want = (-si * 0.4 - ci * 0.4)
            .atan2(-ci * 0.4 + si * 0.4)
            .to_degrees();
        assert!(close(o.stab_alpha_deg, want, 1e-9));
        assert!(o.stabilator.force.z > 0.0);
        // With a purely vertical wash, +39° (trailing edge down) turns the surface into the
        // wash (local α −51° instead of −90°) and cuts the download.
        let mut sp = p.stabilator.clone();
        sp.ekx = Table2::new(vec![0.0], vec![0.0], vec![vec![0.0]]).unwrap();
        let (l39, _, a39) = stabilator_loads(&inp, &sp);
        sp.schedule.fixed = Some(0.0);
        let (l0, _, a0) = stabilator_loads(&inp, &sp);
        assert!(close(a39, -51.0, 1e-9) && close(a0, -90.0, 1e-9));
        assert!(l0.force.z > 0.0 && l39.force.z < 0.7 * l0.force.z);
    }

    #[test]
    fn stabilator_schedule_values() {
        let s = StabSchedule::genhel();
        assert_eq!(s.incidence_deg(0.0, 50.0), 39.0);
        assert_eq!(s.incidence_deg(30.0, 50.0), 39.0);
        // 150 kt, 50 %: 42 − 50·(0.67 + 0.003286·20) − 0.1119·67 ≈ −2.3°.
        let i = s.incidence_deg(150.0, 50.0);
        assert!(close(
            i,
            42.0 - 50.0 * (0.67 + 0.003286 * 20.0) - 0.1119 * 67.0,
            1e-12
        ));
        assert!((-3.0..-1.5).contains(&i));
        assert_eq!(s.incidence_deg(400.0, 0.0), -8.0);
        // More collective, more trailing-edge-down at speed.
        assert!(s.incidence_deg(100.0, 60.0) > s.incidence_deg(100.0, 30.0));
    }

    #[test]
    fn stabilator_incidence_raises_lift_and_pitches_nose_down() {
        let mut p = params();
        let inp = input(V3::new(100.0 * KT, 0.0, 0.0));
        let mut last: Option<(f64, f64)> = None;
        for i in [-6.0, -2.0, 2.0, 6.0] {
            p.stabilator.schedule.fixed = Some(i);
            let (l, _, a) = stabilator_loads(&inp, &p.stabilator);
            assert!(a > i - 1.0 && a < i + 1.0); // α ≈ i − ε (small fuselage downwash)
            if let Some((fz, my)) = last {
                assert!(l.force.z < fz && l.moment.y < my);
            }
            last = Some((l.force.z, l.moment.y));
        }
    }

    #[test]
    fn fin_is_weathercock_stable_and_cambered() {
        let p = params();
        let yaw = |beta_deg: f64| {
            let b = beta_deg.to_radians();
            let inp = input(V3::new(60.0 * b.cos(), 60.0 * b.sin(), 0.0));
            fin_loads(&inp, &p.fin, &p.stabilator).0
        };
        let l0 = yaw(0.0);
        assert!(l0.force.y > 0.0, "camber pushes the tail right");
        assert!(l0.moment.z < 0.0, "… i.e. nose left (anti-torque)");
        assert!(yaw(5.0).moment.z > yaw(-5.0).moment.z);
        assert!(yaw(5.0).force.y < 0.0);
    }

    #[test]
    fn reverse_flow_on_a_surface_is_mirrored() {
        // Flying backwards at a small angle: the stabilator drag still opposes V and the
        // lift follows the thin-plate symmetry.
        let mut p = params();
        p.stabilator.schedule.fixed = Some(0.0);
        let a = 5f64.to_radians();
        let fwd = input(V3::new(30.0 * a.cos(), 0.0, 30.0 * a.sin()));
        let back = input(V3::new(-30.0 * a.cos(), 0.0, 30.0 * a.sin()));
        let mut sp = p.stabilator.clone();
        sp.eta = Table1::new(vec![0.0], vec![vec![1.0]]).unwrap();
        sp.eps = Table1::new(vec![0.0], vec![vec![0.0]]).unwrap();
        let (lf, ..) = stabilator_loads(&fwd, &sp);
        let (lb, _, ab) = stabilator_loads(&back, &sp);
        assert!(close(ab, 175.0, 1e-9));
        assert!(close(lf.force.z, lb.force.z, 1e-9)); // both lift up for w > 0
        assert!(close(lf.force.x, -lb.force.x, 1e-9));
    }

    #[test]
    fn tail_rotor_air_velocity_hover_and_cruise() {
        let p = params();
        let mut inp = input(V3::zeros());
        inp.lambda0 = 0.05;
        inp.omega_r = 220.0;
        let v = tail_rotor_air_velocity(&inp, &p);
        // χ = 0, A1 = 0: in-plane −0.40, downwash 0.40 (of ν0ΩR = 11 m/s).
        assert!(close(v.x, -0.40 * 11.0, 1e-12) && close(v.z, -0.40 * 11.0, 1e-12));
        let inp = input(V3::new(60.0, 0.0, 0.0));
        let v = tail_rotor_air_velocity(&inp, &p);
        assert!(close(v.x, 60.0 * 0.62f64.sqrt(), 1e-12));
    }
}
