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
use helitow_core::winch::{
    embed_state, CoupledWinch, Schedule, Sm2Winch, WinchCable, WinchLimits,
};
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
    let tr = Run::new(sys, &rough_tow(p, -settle), steps(dt, -settle, 0.0, 0)).unwrap().run();
    assert!(tr.failure.is_none(), "{:?}", tr.failure);
    tr.x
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
/// From the steady tow on 240 m (N0 = 12, ℓ0 = 20 m, 5 m/s), 42 m are paid out at up to
/// 1 m/s (three nodes added) and hauled back (three removed); once the transients have
/// decayed, the node count and the tow (sonar position, tension) are those of the same
/// cable never moved, and the difference keeps shrinking as the transient decays.
#[test]
fn paying_out_and_hauling_back_returns_to_the_same_steady_tow() {
    let p = sm2_params(12);
    let dt = 0.002;
    let x0 = settled(&p, dt, 300.0);
    let rate = schedule(&[trapezoid(0.0, 42.0, 1.0, 2.0), trapezoid(60.0, -42.0, 1.0, 2.0)]);
    let wc = WinchCable::new(p.cable, &limits(300.0), rate, 0.0, 400.0).unwrap();
    let (r0, v0) = tow_path().eval(0.0);
    let mut xw = vec![0.0; wc.n_states() + 12];
    embed_state(&wc, &x0, &r0, &v0, &mut xw);
    let st = steps(dt, 0.0, 400.0, 5000); // samples every 10 s
    let tw = Run::new(sm2_winch(&p, wc), &xw, st).unwrap().run();
    let tf = Run::new(sm2_winch(&p, WinchCable::fixed(p.cable)), &x0, st).unwrap().run();
    assert!(tw.failure.is_none() && tf.failure.is_none());
    let out = |k: usize, j: usize| tw.outputs[10 * k + j];
    let n_peak = (0..tw.t.len()).map(|k| out(k, 7)).fold(0.0, f64::max);
    assert_eq!(n_peak, 14.0, "42 m on 20 m elements: 240 + 42 = 282 m on 14 elements");
    let mut errs = Vec::new();
    for (k, &t) in tw.t.iter().enumerate() {
        let ((sw, fw), (sf, ff)) = (tow_at(&tw, k), tow_at(&tf, k));
        let (e_pos, e_f) = ((sw - sf).norm(), (fw - ff).norm());
        if t >= 110.0 {
            assert_eq!((out(k, 6), out(k, 7)), (240.0, 12.0), "length and nodes at {t} s");
            errs.push((t, e_pos, e_f));
        }
    }
    for (t, e_pos, e_f) in &errs {
        eprintln!("t = {t:5.0} s: sonar position differs by {e_pos:.3e} m, tension by {e_f:.3e} N");
    }
    let (_, pos_mid, f_mid) = errs[errs.len() / 3];
    let &(_, pos_end, f_end) = errs.last().unwrap();
    let (_, pos_0, _) = errs[0];
    assert!(pos_0 > 1e-3, "the pay-out must disturb the tow: {pos_0} m");
    assert!(pos_end < 1e-3 && f_end < 0.1, "not back: {pos_end} m, {f_end} N");
    assert!(pos_end < 0.1 * pos_mid && f_end < 0.1 * f_mid, "the transient must decay");
    // ... geometrically to zero, not to an offset: the last 100 s shrink it as much as
    // the 100 s before (an offset would make the ratio tend to 1)
    let at = |t: f64| errs.iter().find(|e| e.0 == t).unwrap().1;
    let (r1, r2) = (at(300.0) / at(200.0), at(400.0) / at(300.0));
    assert!(r2 < 0.05 && r2 < 1.5 * r1, "decay ratios per 100 s: {r1:.3e}, {r2:.3e}");
}

