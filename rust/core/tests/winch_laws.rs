//! Laws of the cable of varying length (`helitow_core::winch`): the winch at the suspension
//! point, nodes added and removed at the top.
mod common;

use std::sync::Arc;

use helitow_core::cable::{straight_line_state, CableEnds, Env};
use helitow_core::coupled::{suspension_point, CoupledInput, CoupledParams};
use helitow_core::heli::fixture::uh60;
use helitow_core::math::{v3, V3};
use helitow_core::sim::{Coupled, Run, Simulate, Steps, Trajectory};
use helitow_core::states::Layout;
use helitow_core::winch::{embed_state, CoupledWinch, Schedule, Sm2Winch, WinchCable, WinchLimits};
use helitow_core::{DragModel, Fluid, OdeSystem, PointPath, Sm2Params, Sm2System};

fn limits(max_length: f64) -> WinchLimits {
    WinchLimits {
        max_rate: 2.0,
        max_acceleration: 0.5,
        min_length: 60.0,
        max_length,
    }
}

/// A trapezoid of pay-out rate: from 0 up to `rate` in `ramp` s at `t0`, held, down to 0:
/// `dl` [m] paid out in all (negative: hauled in).
fn trapezoid(t0: f64, dl: f64, rate: f64, ramp: f64) -> (Vec<f64>, Vec<f64>) {
    let r = rate.abs() * dl.signum();
    let hold = dl.abs() / rate.abs() - ramp;
    assert!(hold >= 0.0);
    let t = vec![t0, t0 + ramp, t0 + ramp + hold, t0 + 2.0 * ramp + hold];
    (t, vec![0.0, r, r, 0.0])
}

fn schedule(pieces: &[(Vec<f64>, Vec<f64>)]) -> Schedule {
    let (mut t, mut v) = (Vec::new(), Vec::new());
    for (pt, pv) in pieces {
        t.extend_from_slice(pt);
        v.extend_from_slice(pv);
    }
    Schedule::new(t, v, "rate").unwrap()
}

// ---------------------------------------------------------------------------------------
// SM2 tows
// ---------------------------------------------------------------------------------------

const SPEED: f64 = 5.0;

fn sm2_params(n: usize) -> Sm2Params {
    Sm2Params {
        env: common::env(),
        cable: common::cable(n, 0.8, DragModel::AblowSchechter),
        sonar: common::sonar(),
    }
}

fn tow_path() -> PointPath {
    PointPath::Linear {
        r0: V3::new(0.0, 0.0, -50.0),
        v: V3::new(SPEED, 0.0, 0.0),
        t0: 0.0,
    }
}

/// A rough tow: the cable straight at 50° below the horizontal, trailing, every body
/// moving at the tow speed (the sonar level, its joint at the cable's end).
fn rough_tow(p: &Sm2Params, t: f64) -> Vec<f64> {
    let c = &p.cable;
    let nc = c.n_states();
    let mut x = vec![0.0; nc + 12];
    let (r0, _) = tow_path().eval(t);
    let a = 50f64.to_radians();
    let rn = r0 + V3::new(-a.cos(), 0.0, a.sin()) * c.length;
    straight_line_state(c, &r0, &rn, &V3::new(SPEED, 0.0, 0.0), &mut x[..nc]);
    let s = &mut x[nc..];
    s[0] = SPEED;
    let cg = rn - p.sonar.joint;
    s[9..12].copy_from_slice(cg.as_slice());
    x
}

fn sm2_winch(p: &Sm2Params, winch: WinchCable) -> Sm2Winch {
    Sm2Winch {
        params: p.clone(),
        path: tow_path(),
        fluid: Fluid::default(),
        theta_w: Schedule::constant(0.0),
        winch,
        last: Default::default(),
    }
}

fn steps(dt: f64, t0: f64, t_end: f64, sample_every: usize) -> Steps {
    Steps {
        t0,
        dt,
        n_steps: ((t_end - t0) / dt).round() as usize,
        sample_every,
    }
}

/// The steady tow of the configured cable: `settle` s of the fixed cable from
/// [`rough_tow`] (the transients decay by drag and damping).
fn settled(p: &Sm2Params, dt: f64, settle: f64) -> Vec<f64> {
    let sys = Sm2System {
        params: p.clone(),
        path: tow_path(),
        fluid: Fluid::default(),
        theta_w: 0.0,
        last: Default::default(),
    };
    let tr = Run::new(sys, &rough_tow(p, -settle), steps(dt, -settle, 0.0, 0))
        .unwrap()
        .run();
    assert!(tr.failure.is_none(), "{:?}", tr.failure);
    tr.x
}

/// The SM2 tows of the laws below: N0 = 4 (ℓ0 = 60 m, few nodes: a debug `cargo test`
/// stays short), RK4 step 1/160 s (below the winch's stable step, 0.55 × 13 ms), and the
/// steady tow on 240 m at 5 m/s (200 s from [`rough_tow`], computed once).
const DT: f64 = 1.0 / 160.0;
fn tow_params() -> Sm2Params {
    sm2_params(4)
}
fn steady_240() -> &'static [f64] {
    static X: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    X.get_or_init(|| settled(&tow_params(), DT, 200.0))
}

/// Law (no winch, today's results): the winch system with a constant length and a constant
/// wing incidence is the fixed cable bit for bit, whether the winch allocates no extra
/// node (N_max = N0) or parks extra nodes at the suspension point (the active nodes are
/// then the last states of the cable block, and evolve exactly as the fixed cable's).
#[test]
fn a_winch_at_rest_is_the_fixed_cable_bit_for_bit() {
    let p = sm2_params(6);
    let x0 = rough_tow(&p, 0.0);
    let st = steps(0.005, 0.0, 20.0, 40);
    let fixed = Sm2System {
        params: p.clone(),
        path: tow_path(),
        fluid: Fluid::default(),
        theta_w: 0.05,
        last: Default::default(),
    };
    let a = Run::new(fixed, &x0, st).unwrap().run();
    let mut w = sm2_winch(&p, WinchCable::fixed(p.cable));
    w.theta_w = Schedule::constant(0.05);
    let b = Run::new(w, &x0, st).unwrap().run();
    assert_eq!(a.samples, b.samples);
    assert_eq!(a.x, b.x);
    for k in 0..a.t.len() {
        assert_eq!(a.outputs[6 * k..6 * k + 6], b.outputs[10 * k..10 * k + 6]);
        assert_eq!(b.outputs[10 * k + 6..10 * k + 10], [240.0, 6.0, 0.05, 0.0]);
    }
    // with parked nodes: N_max = 10 for 400 m
    let wc = WinchCable::new(p.cable, &limits(400.0), Schedule::constant(0.0), 0.0, 20.0);
    let wc = wc.unwrap();
    assert_eq!(wc.n_max, 10);
    let (r0, v0) = tow_path().eval(0.0);
    let mut x0w = vec![0.0; wc.n_states() + 12];
    embed_state(&wc, &x0, &r0, &v0, &mut x0w);
    let mut w = sm2_winch(&p, wc);
    w.theta_w = Schedule::constant(0.05);
    let c = Run::new(w, &x0w, st).unwrap().run();
    let off = 6 * 4;
    assert_eq!(&c.x[off..], &a.x[..]);
    let (r_end, v_end) = tow_path().eval(20.0);
    assert_eq!(v3(&c.x, 0), v_end);
    assert_eq!(v3(&c.x, off - 3), r_end);
}

/// Law (no winch, the coupled model): the coupled model with a winch at rest and a constant
/// wing incidence is `sim::Coupled` bit for bit.
#[test]
fn the_coupled_model_with_a_winch_at_rest_is_unchanged_bit_for_bit() {
    let p = CoupledParams {
        heli: Arc::new(uh60()),
        sm2: sm2_params(6),
    };
    let mut x = vec![0.0; p.n_states()];
    x[0] = SPEED;
    x[11] = -50.0;
    for i in 0..4 {
        x[16 + i] = 0.05;
    }
    x[21] = 0.05;
    let (r0, _) = suspension_point(&x[..25], &p.heli);
    let tow = rough_tow(&p.sm2, 0.0);
    let shift = r0 - V3::new(0.0, 0.0, -50.0);
    x[25..].copy_from_slice(&tow);
    for j in 0..5 {
        for k in 0..3 {
            x[25 + 6 * j + 3 + k] += shift[k];
        }
    }
    for k in 0..3 {
        x[25 + 30 + 9 + k] += shift[k];
    }
    let input = CoupledInput {
        controls: [0.3, 0.0, 0.02, 0.15],
        theta_w: 0.03,
        ..Default::default()
    };
    let gusts = vec![V3::new(0.5, 0.0, 0.1), V3::new(0.0, 0.3, 0.0)];
    let st = steps(0.002, 0.0, 0.2, 10);
    let a = Run::new(
        Coupled {
            params: &p,
            input,
            gusts: gusts.clone(),
        },
        &x,
        st,
    )
    .unwrap()
    .run();
    let w = CoupledWinch {
        params: &p,
        input,
        gusts,
        theta_w: Schedule::constant(0.03),
        winch: WinchCable::fixed(p.sm2.cable),
    };
    assert_eq!(w.layout(), Layout::coupled(6));
    let b = Run::new(w, &x, st).unwrap().run();
    assert!(a.failure.is_none());
    assert_eq!(a.samples, b.samples);
    for k in 0..a.t.len() {
        assert_eq!(a.outputs[8 * k..8 * k + 8], b.outputs[12 * k..12 * k + 8]);
    }
}

/// Sonar CG relative to the suspension point (3) and force on the suspension point (3)
/// of sample k of an SM2 run (fixed or winch: the sonar's states are the last 12).
fn tow_at(tr: &Trajectory, k: usize) -> (V3, V3) {
    let (n, m) = (tr.n_states, tr.n_outputs);
    let x = &tr.samples[n * k..n * (k + 1)];
    let o = &tr.outputs[m * k..m * (k + 1)];
    (v3(x, n - 3) - v3(o, 3), v3(o, 0))
}

/// Law: paying out and hauling back to the same length returns to the same steady tow.
/// From the steady tow on 240 m (N0 = 4, ℓ0 = 60 m, 5 m/s), 42 m are paid out at up to
/// 2 m/s (a node added at 270 m) and hauled back (removed at 267 m); once the transients
/// have decayed, the node count and the tow (sonar position, tension) are those of the same
/// cable never moved, and the difference shrinks geometrically (to zero, not to an offset).
#[test]
fn paying_out_and_hauling_back_returns_to_the_same_steady_tow() {
    let p = tow_params();
    let x0 = steady_240();
    let rate = schedule(&[
        trapezoid(0.0, 42.0, 2.0, 4.0),
        trapezoid(30.0, -42.0, 2.0, 4.0),
    ]);
    let wc = WinchCable::new(p.cable, &limits(300.0), rate, 0.0, 300.0).unwrap();
    let (r0, v0) = tow_path().eval(0.0);
    let mut xw = vec![0.0; wc.n_states() + 12];
    embed_state(&wc, x0, &r0, &v0, &mut xw);
    let st = steps(DT, 0.0, 300.0, 3200); // samples every 20 s
    let tw = Run::new(sm2_winch(&p, wc), &xw, st).unwrap().run();
    let tf = Run::new(sm2_winch(&p, WinchCable::fixed(p.cable)), x0, st)
        .unwrap()
        .run();
    assert!(tw.failure.is_none() && tf.failure.is_none());
    let out = |k: usize, j: usize| tw.outputs[10 * k + j];
    let n_peak = (0..tw.t.len()).map(|k| out(k, 7)).fold(0.0, f64::max);
    assert_eq!(n_peak, 5.0, "282 m on 60 m elements: 5 elements");
    let mut errs = Vec::new();
    for (k, &t) in tw.t.iter().enumerate() {
        let ((sw, fw), (sf, ff)) = (tow_at(&tw, k), tow_at(&tf, k));
        let (e_pos, e_f) = ((sw - sf).norm(), (fw - ff).norm());
        assert!(
            t < 60.0 || (out(k, 6), out(k, 7)) == (240.0, 4.0),
            "back at {t} s"
        );
        errs.push((t, e_pos, e_f));
        eprintln!("t = {t:5.0} s: sonar position differs by {e_pos:.3e} m, tension by {e_f:.3e} N");
    }
    let at = |t: f64| *errs.iter().find(|e| e.0 == t).unwrap();
    let (e60, e140, e220, e300) = (at(60.0), at(140.0), at(220.0), at(300.0));
    assert!(e60.1 > 0.1, "the pay-out must disturb the tow: {} m", e60.1);
    assert!(e300.1 < 2e-3 && e300.2 < 0.05, "not back: {e300:?}");
    let (r1, r2) = (e220.1 / e140.1, e300.1 / e220.1);
    assert!(
        r2 < 0.1 && r2 < 1.5 * r1,
        "decay ratios per 80 s: {r1:.3e}, {r2:.3e}"
    );
}

// ---------------------------------------------------------------------------------------
// Balances of momentum and energy through nodes added and removed
// ---------------------------------------------------------------------------------------

/// The cable alone on a winch, both ends prescribed, with the sources of momentum and
/// energy integrated as 4 extra states.
struct Balance {
    w: WinchCable,
    env: Env,
    top: PointPath,
    bottom: PointPath,
}

impl Balance {
    fn ends(&self, t: f64) -> CableEnds {
        let ((r0, v0), (rn, vn)) = (self.top.eval(t), self.bottom.eval(t));
        CableEnds { r0, v0, rn, vn }
    }
    fn momentum(&self, t: f64, x: &[f64]) -> V3 {
        self.w.momentum(t, x).1
    }
    /// (kinetic, potential, elastic) [J], all in water.
    fn energy(&self, t: f64, x: &[f64]) -> [f64; 3] {
        self.w
            .energy(t, x, &self.ends(t), &self.env, self.env.rho_water)
    }
}

impl OdeSystem for Balance {
    fn dim(&self) -> usize {
        self.w.n_states() + 4
    }
    /// dP/dt = Σ(m_j − ρV_j) g ẑ − F_top − F_bottom + ṁ v_in (no drag here: C_D = 0) and
    /// dE/dt = P_damp + P_drag − F_top·v0 − F_bottom·vN + P_winch, with ṁ = μ L̇/ℓ0 the
    /// mass rate of node 1, v_in = v0 paying out and v1 hauling in, and
    /// P_winch = ½ṁ|v1|² + ṁ⁺ v1·(v0 − v1) − (ṁ − ρV̇1) g z1 − L̇ (EAε + ½EAε²)
    ///           − C ε̇ (1 + ε) L̇
    /// (the kinetic and potential energy the mass brings or takes, the rest length's work on
    /// the spring and the damper of the top element: ε and ε̇ its strain and material
    /// strain rate, ε̇ = (ḋ − (1+ε) L̇)/ℓ_t).
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let nc = self.w.n_states();
        let e = self.ends(t);
        let (xc, dxc) = (&x[..nc], &mut dx[..nc]);
        let l = self.w.rhs(t, xc, &e, &Fluid::default(), &self.env, dxc);
        let (g, rho) = (self.env.gravity, self.env.rho_water);
        let lp = self.w.lumping(t);
        let (m_tot, _) = self.w.momentum(t, xc);
        let sub = m_tot * (1.0 - rho * lp.node_volume / lp.node_mass);
        let rate = self.w.rate.eval(t);
        let mdot = lp.node_mass / lp.l0 * rate;
        let vdot = lp.node_volume / lp.l0 * rate;
        let off = self.w.offset();
        let (v1, r1) = (v3(xc, off), v3(xc, off + 3));
        let v_in = if rate > 0.0 { e.v0 } else { v1 };
        let f = V3::new(0.0, 0.0, sub * g) - l.top - l.bottom + v_in * mdot;
        dx[nc..nc + 3].copy_from_slice(f.as_slice());
        let lt = lp.top.rest_length;
        let d = r1 - e.r0;
        let len = d.norm();
        let eps = len / lt - 1.0;
        let eps_dot = ((v1 - e.v0).dot(&(d / len)) - len * rate / lt) / lt;
        let ea = self.w.base.axial_stiffness;
        let cvd = self.w.base.damping;
        let mut p_w = 0.5 * mdot * v1.norm_squared()
            - (mdot - rho * vdot) * g * r1.z
            - rate * (ea * eps.max(0.0) + 0.5 * ea * eps.max(0.0).powi(2))
            - cvd * eps_dot * (1.0 + eps) * rate;
        if rate > 0.0 {
            p_w += mdot * v1.dot(&(e.v0 - v1));
        }
        dx[nc + 3] = l.damping_power + l.drag_power - l.top.dot(&e.v0) - l.bottom.dot(&e.vn) + p_w;
    }
}

/// What one balance run measured.
#[derive(Debug)]
struct BalanceRun {
    /// |P(T) − P(0) − ∫ sources| [N s], and the scale ∫|sources| dt.
    dp: f64,
    impulse: f64,
    /// E(T) − E(0) − ∫ P dt − Σ jumps at the node changes [J], and the scale ∫|P| dt.
    de: f64,
    work: f64,
    splits: usize,
    merges: usize,
    /// Largest |Δp| at a node change [N s].
    event_dp: f64,
    /// At the splits: largest |ΔKE|, |ΔU| [J]; the PE change minus the moved mass's
    /// submerged weight times its rise [J].
    split_dke: f64,
    split_du: f64,
    split_dpe: f64,
    /// At the merges: ΔKE + ½ m1m2/(m1+m2)|v1 − v2|² [J] (0 for an inelastic merge), the
    /// energy lost [J] and the PE change minus the merged mass's weight times its fall [J].
    merge_dke: f64,
    merge_loss: f64,
    merge_dpe: f64,
    /// Jump of the top tension at a split and at a merge, relative.
    split_dt: f64,
    merge_dt: f64,
}

/// Pays out 40 m at 1 m/s (a node added at 270 m), hauls in 20 m (removed at 267 m), over
/// 70 s with step `dt`: N0 = 4, ℓ0 = 60 m, all under water, no drag (C_D = 0, so that the
/// momentum sources are known), the damping on, the top end moving at 1 m/s and the bottom
/// end receding along the 30° chord as the cable grows (chord 1.003 L: taut), a transverse
/// disturbance on the nodes.
fn balance_run(dt: f64) -> BalanceRun {
    let mut base = common::cable(4, 0.8, DragModel::AblowSchechter);
    base.drag_coefficient = 0.0;
    let rate = schedule(&[
        trapezoid(0.0, 40.0, 1.0, 2.0),
        trapezoid(45.0, -20.0, 1.0, 2.0),
    ]);
    let w = WinchCable::new(base, &limits(400.0), rate.clone(), 0.0, 70.0).unwrap();
    let (r0, v_top) = (V3::new(0.0, 0.0, 10.0), V3::new(1.0, 0.0, 0.0));
    let dir = V3::new(-30f64.to_radians().cos(), 0.0, 30f64.to_radians().sin());
    let knots: Vec<f64> = (0..=14)
        .map(|k| 5.0 * k as f64)
        .chain([2.0, 42.0, 47.0, 63.0])
        .collect();
    let mut knots = knots;
    knots.sort_by(f64::total_cmp);
    let r: Vec<V3> = knots
        .iter()
        .map(|&t| r0 + v_top * t + dir * (1.003 * w.length(t)))
        .collect();
    let v: Vec<V3> = knots
        .iter()
        .map(|&t| v_top + dir * (1.003 * rate.eval(t)))
        .collect();
    let mut sys = Balance {
        w,
        env: common::env(),
        top: PointPath::Linear {
            r0,
            v: v_top,
            t0: 0.0,
        },
        bottom: PointPath::Hermite { t: knots, r, v },
    };
    let nc = sys.w.n_states();
    let mut x = vec![0.0; nc + 4];
    let e0 = sys.ends(0.0);
    let mut fixed = vec![0.0; 6 * 3];
    straight_line_state(&base, &e0.r0, &e0.rn, &v_top, &mut fixed);
    for j in 1..4 {
        let s = j as f64 / 4.0;
        fixed[6 * (j - 1) + 1] = 1.5 * (std::f64::consts::PI * s).sin();
        fixed[6 * (j - 1) + 2] += 0.5 * (2.0 * std::f64::consts::PI * s).sin();
    }
    embed_state(&sys.w, &fixed, &e0.r0, &e0.v0, &mut x[..nc]);
    let (p0, en0) = (
        sys.momentum(0.0, &x[..nc]),
        sys.energy(0.0, &x[..nc]).iter().sum::<f64>(),
    );
    let mut rk = helitow_core::Rk4::new(nc + 4);
    let n_steps = (70.0 / dt).round() as usize;
    let (mut impulse, mut work, mut jumps) = (0.0, 0.0, 0.0);
    let mut out = BalanceRun {
        dp: 0.0,
        impulse: 0.0,
        de: 0.0,
        work: 0.0,
        splits: 0,
        merges: 0,
        event_dp: 0.0,
        split_dke: 0.0,
        split_du: 0.0,
        split_dpe: 0.0,
        merge_dke: 0.0,
        merge_loss: 0.0,
        merge_dpe: 0.0,
        split_dt: 0.0,
        merge_dt: 0.0,
    };
    let mut dx = vec![0.0; nc + 4];
    for k in 0..n_steps {
        let t = k as f64 * dt;
        let before = x[nc..].to_vec();
        rk.step(&mut sys, t, &mut x, dt);
        impulse += V3::new(
            x[nc] - before[0],
            x[nc + 1] - before[1],
            x[nc + 2] - before[2],
        )
        .norm();
        work += (x[nc + 3] - before[3]).abs();
        let t = (k + 1) as f64 * dt;
        let (lt, l0) = (sys.w.top_rest_length(t), sys.w.base.l0());
        if (0.45 * l0..=1.5 * l0).contains(&lt) {
            let e = sys.ends(t); // no node change due: park only
            sys.w.after_step(t, &mut x[..nc], &e.r0, &e.v0);
            continue;
        }
        let (pb, eb) = (sys.momentum(t, &x[..nc]), sys.energy(t, &x[..nc]));
        let (splits, off) = (sys.w.splits, sys.w.offset());
        let (m1, v1, z1) = (sys.w.node_mass(t, 1), v3(&x, off), x[off + 5]);
        let (v2, z2) = (v3(&x, off + 6), x[off + 11]);
        sys.rhs(t, &x, &mut dx);
        let tension_before = sys
            .w
            .rhs(
                t,
                &x[..nc],
                &sys.ends(t),
                &Fluid::default(),
                &sys.env,
                &mut dx[..nc],
            )
            .top
            .norm();
        let e = sys.ends(t);
        if sys.w.after_step(t, &mut x[..nc], &e.r0, &e.v0) == 0 {
            continue;
        }
        let (pa, ea) = (sys.momentum(t, &x[..nc]), sys.energy(t, &x[..nc]));
        out.event_dp = out.event_dp.max((pa - pb).norm());
        jumps += ea.iter().sum::<f64>() - eb.iter().sum::<f64>();
        let sub =
            1.0 - sys.env.rho_water * sys.w.lumping(t).node_volume / sys.w.lumping(t).node_mass;
        let g = sys.env.gravity;
        if sys.w.splits > splits {
            let off2 = sys.w.offset();
            let (m_new, z_new) = (sys.w.node_mass(t, 1), x[off2 + 5]);
            out.split_dke = out.split_dke.max((ea[0] - eb[0]).abs());
            out.split_du = out.split_du.max((ea[2] - eb[2]).abs());
            let rise = -(m_new * sub) * g * (z_new - z1);
            out.split_dpe = out.split_dpe.max((ea[1] - eb[1] - rise).abs());
            let tension_after = sys
                .w
                .rhs(t, &x[..nc], &e, &Fluid::default(), &sys.env, &mut dx[..nc])
                .top
                .norm();
            out.split_dt = out
                .split_dt
                .max((tension_after / tension_before - 1.0).abs());
        } else {
            let m2 = sys.w.lumping(t).node_mass;
            let loss = 0.5 * m1 * m2 / (m1 + m2) * (v1 - v2).norm_squared();
            out.merge_loss = out.merge_loss.max(loss);
            out.merge_dke = out.merge_dke.max((ea[0] - eb[0] + loss).abs());
            let fall = -(m1 * sub) * g * (z2 - z1);
            out.merge_dpe = out.merge_dpe.max((ea[1] - eb[1] - fall).abs());
            let tension_after = sys
                .w
                .rhs(t, &x[..nc], &e, &Fluid::default(), &sys.env, &mut dx[..nc])
                .top
                .norm();
            out.merge_dt = out
                .merge_dt
                .max((tension_after / tension_before - 1.0).abs());
        }
    }
    let t_end = n_steps as f64 * dt;
    let p1 = sys.momentum(t_end, &x[..nc]);
    let en1: f64 = sys.energy(t_end, &x[..nc]).iter().sum();
    out.dp = (p1 - p0 - v3(&x, nc)).norm();
    out.impulse = impulse;
    out.de = en1 - en0 - x[nc + 3] - jumps;
    out.work = work;
    out.splits = sys.w.splits;
    out.merges = sys.w.merges;
    out
}

/// Law: through a node added (pay-out) and removed (haul-in), the cable's momentum obeys
/// dP/dt = external forces + the momentum flux of the paid-out cable (ṁ v0; hauled-in
/// cable leaves with its node's velocity), and its energy dE/dt = the power of the ends,
/// of the damping and of the winch (see [`Balance`]). Both integrated as extra RK4 states,
/// so that the residuals are the integrator's error: < 1e-8 of the impulse and < 1e-7 of
/// the work at dt = 5 ms, and shrinking at least 8× with dt/2 (RK4). At the split,
/// momentum, kinetic and elastic energy are unchanged (rounding) and the potential energy
/// changes by the moved mass's submerged weight times its rise; at the merge, momentum is
/// unchanged, the kinetic energy drops by ½ m1m2/(m1+m2)|v1 − v2|² (inelastic) and the
/// potential energy by the merged weight times its fall.
#[test]
fn momentum_and_energy_balances_hold_through_a_node_added_and_removed() {
    let a = balance_run(0.005);
    let b = balance_run(0.0025);
    eprintln!("{a:#?}\n{b:#?}");
    assert_eq!((a.splits, a.merges), (1, 1));
    assert!(
        a.dp < 1e-8 * a.impulse && a.de.abs() < 1e-7 * a.work,
        "{a:?}"
    );
    assert!(
        a.dp > 8.0 * b.dp || b.dp < 1e-12 * b.impulse,
        "momentum: {} -> {}",
        a.dp,
        b.dp
    );
    assert!(
        a.de.abs() > 8.0 * b.de.abs() || b.de.abs() < 1e-12 * b.work,
        "energy: {} -> {}",
        a.de,
        b.de
    );
    let scale = a.work; // J
    assert!(
        a.event_dp < 1e-12 * a.impulse,
        "momentum at a node change: {}",
        a.event_dp
    );
    assert!(
        a.split_dke < 1e-12 * scale && a.split_du < 1e-12 * scale,
        "{a:?}"
    );
    assert!(
        a.split_dpe < 1e-12 * scale && a.merge_dpe < 1e-12 * scale,
        "{a:?}"
    );
    assert!(a.merge_dke < 1e-12 * scale && a.merge_loss > 0.0, "{a:?}");
    // no jump in the tension at the suspension point (the elastic part is continuous at a
    // split; a merge straightens the two top elements into one)
    assert!(a.split_dt < 0.01 && a.merge_dt < 0.01, "{a:?}");
}

// ---------------------------------------------------------------------------------------
// A slow pay-out is a sequence of steady tows
// ---------------------------------------------------------------------------------------

/// (sonar CG relative to the suspension point, tension) of a winch run from the steady tow
/// `x0` on 240 m with `rate`, at the sample times `at` (whole seconds).
fn tow_with(p: &Sm2Params, x0: &[f64], rate: Schedule, t_end: f64, at: &[f64]) -> Vec<(V3, V3)> {
    let wc = WinchCable::new(p.cable, &limits(300.0), rate, 0.0, t_end).unwrap();
    let (r0, v0) = tow_path().eval(0.0);
    let mut xw = vec![0.0; wc.n_states() + 12];
    embed_state(&wc, x0, &r0, &v0, &mut xw);
    let tr = Run::new(sm2_winch(p, wc), &xw, steps(DT, 0.0, t_end, 160))
        .unwrap()
        .run();
    assert!(tr.failure.is_none());
    at.iter()
        .map(|&t| {
            tow_at(
                &tr,
                tr.t.iter().position(|&s| (s - t).abs() < 1e-6).unwrap(),
            )
        })
        .collect()
}

/// Law: a slow pay-out passes through the steady tows of the intermediate lengths. From
/// the steady tow on 240 m (N0 = 4, 5 m/s), paying out at r = 0.2 and 0.1 m/s, the tow
/// when the length passes 256 m and 284 m (4 and 5 elements) is compared with the steady
/// tow on that length (paid out at 1 m/s, then held for 180 s: a fixed-length cable run to
/// steady state). The difference is the lag of a dynamic system driven at the rate r, of
/// first order in r: it halves with r (ratio 0.5 ± 0.1), and the Richardson extrapolation
/// 2 x(r/2) − x(r) of the sonar's position and of the tension to r = 0 matches the steady
/// tow at least 4 times better than the slower pay-out does (its residual is the relative
/// second-order term of the lag, b r/a for a lag a r + b r²: measured 9 to 18 %).
#[test]
fn a_slow_pay_out_matches_the_steady_tows_at_the_intermediate_lengths() {
    let p = tow_params();
    let x0 = steady_240();
    let lengths = [256.0, 284.0];
    let steady: Vec<(V3, V3)> = lengths
        .iter()
        .map(|&l| {
            let (t_end, pay) = (200.0, schedule(&[trapezoid(0.0, l - 240.0, 1.0, 2.0)]));
            tow_with(&p, x0, pay, t_end, &[t_end])[0]
        })
        .collect();
    let run = |r: f64| {
        let at: Vec<f64> = lengths.iter().map(|l| (l - 240.0) / r + 1.0).collect();
        let t_end = at[1] + 1.0;
        tow_with(
            &p,
            x0,
            schedule(&[trapezoid(0.0, 48.0, r, 2.0)]),
            t_end,
            &at,
        )
    };
    let (fast, slow) = (run(0.2), run(0.1));
    for k in 0..2 {
        let (s, f, h) = (steady[k], fast[k], slow[k]);
        let e = |a: (V3, V3)| ((a.0 - s.0).norm(), (a.1.norm() - s.1.norm()).abs());
        let ex = (h.0 * 2.0 - f.0, h.1 * 2.0 - f.1);
        let (ef, eh, ee) = (e(f), e(h), e(ex));
        eprintln!(
            "L = {} m: steady depth {:.3} m tension {:.1} N; lag at 0.2 m/s {:.3} m {:.2} N, \
             at 0.1 m/s {:.3} m {:.2} N, extrapolated to 0: {:.4} m {:.3} N",
            lengths[k],
            s.0.z,
            s.1.norm(),
            ef.0,
            ef.1,
            eh.0,
            eh.1,
            ee.0,
            ee.1
        );
        let ratio = eh.0 / ef.0;
        assert!(
            (ratio - 0.5).abs() < 0.1,
            "the lag is not first order in the rate: {ratio}"
        );
        assert!(
            ee.0 < 0.25 * eh.0 && ee.1 < 0.25 * eh.1,
            "extrapolation to r = 0 misses"
        );
    }
}
