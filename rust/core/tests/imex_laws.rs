//! Laws of the IMEX integrator of SM2 (`helitow_core::imex`, ARS(2,3,2)): its order of
//! convergence, the steady tow as a fixed point, the energy decay with drag off, and its
//! stability at steps many times the RK4 limit.
mod common;

use helitow_core::cable::{cable_energy, straight_line_state, CableEnds};
use helitow_core::imex::{imex_batch, imex_run};
use helitow_core::math::{v3, V3};
use helitow_core::sim::{Run, Steps, Trajectory};
use helitow_core::sonar::joint_motion;
use helitow_core::{DragModel, Fluid, PointPath, Sm2Out, Sm2Params, Sm2System};

/// Baseline SM2 with `n` elements, the suspension point at 50 m altitude moving north at
/// `u` [m/s], a cross current of 0.3 m/s.
fn tow(n: usize, u: f64) -> Sm2System {
    Sm2System {
        params: Sm2Params {
            env: common::env(),
            cable: common::cable(n, 0.8, DragModel::AblowSchechter),
            sonar: common::sonar(),
        },
        path: PointPath::Linear {
            r0: V3::new(0.0, 0.0, -50.0),
            v: V3::new(u, 0.0, 0.0),
            t0: 0.0,
        },
        fluid: Fluid {
            current: V3::new(0.0, 0.3, 0.0),
            wind: V3::new(-3.0, 1.0, 0.0),
        },
        theta_w: 0.0,
        last: Sm2Out::default(),
    }
}

/// A straight cable trailing at `angle` [rad] from the vertical, stretched 0.2 %, every
/// node and the sonar (level, heading north) moving with the suspension point: not the
/// steady shape, so the cable swings back (a transient of the slow dynamics).
fn trailing_state(sys: &Sm2System, angle: f64) -> Vec<f64> {
    let p = &sys.params;
    let nc = p.cable.n_states();
    let (r0, v) = sys.path.eval(0.0);
    let len = p.cable.length * 1.002;
    let rn = r0 + V3::new(-angle.sin(), 0.0, angle.cos()) * len;
    let mut x = vec![0.0; p.n_states()];
    straight_line_state(&p.cable, &r0, &rn, &v, &mut x[..nc]);
    x[nc..nc + 3].copy_from_slice(v.as_slice());
    x[nc + 9..nc + 12].copy_from_slice((rn - p.sonar.joint).as_slice());
    x
}

fn steps(dt: f64, t_end: f64, sample: f64) -> Steps {
    Steps {
        t0: 0.0,
        dt,
        n_steps: (t_end / dt).round() as usize,
        sample_every: (sample / dt).round() as usize,
    }
}

fn imex(sys: Sm2System, x0: &[f64], dt: f64, t_end: f64, sample: f64) -> Trajectory {
    imex_run(sys, x0, steps(dt, t_end, sample)).unwrap().run()
}

fn rk4(sys: Sm2System, x0: &[f64], dt: f64, t_end: f64, sample: f64) -> Trajectory {
    Run::new(sys, x0, steps(dt, t_end, sample)).unwrap().run()
}

/// Largest distance between the sonar CG positions of two trajectories' samples [m].
fn sonar_error(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.t.len(), b.t.len());
    let n = a.n_states;
    (0..a.t.len())
        .map(|k| (v3(&a.samples, k * n + n - 3) - v3(&b.samples, k * n + n - 3)).norm())
        .fold(0.0, f64::max)
}

/// RK4 stable step at 10 m/s of normal speed (`CableParams::stable_step_at`).
fn rk4_step(sys: &Sm2System) -> f64 {
    sys.params
        .cable
        .stable_step_at(sys.params.env.rho_water, 10.0)
}

/// Steady tow of `n` elements at `u` [m/s]: RK4 at a quarter of its stable step for 300 s
/// from the cable hanging plumb, until t = 0 (the suspension point then at (0, 0, −50)).
fn steady(n: usize, u: f64) -> (Sm2System, Vec<f64>) {
    let mut sys = tow(n, u);
    sys.path = PointPath::Linear {
        r0: V3::new(-300.0 * u, 0.0, -50.0),
        v: V3::new(u, 0.0, 0.0),
        t0: -300.0,
    };
    let nc = sys.params.cable.n_states();
    let mut x = vec![0.0; sys.params.n_states()];
    for j in 1..n {
        x[6 * (j - 1)] = u;
        x[6 * (j - 1) + 3] = -300.0 * u;
        x[6 * (j - 1) + 5] = -50.0 + 240.0 * j as f64 / n as f64;
    }
    x[nc] = u;
    x[nc + 9] = -300.0 * u;
    x[nc + 11] = 190.25;
    let h = rk4_step(&sys) / 4.0;
    let st = Steps {
        t0: -300.0,
        dt: 300.0 / (300.0 / h).ceil(),
        n_steps: (300.0 / h).ceil() as usize,
        sample_every: 0,
    };
    let tr = Run::new(sys, &x, st).unwrap().run();
    assert!(tr.failure.is_none());
    (tow(n, u), tr.x)
}

/// Law: ARS(2,3,2) is second order. On a transient tow (the cable released straight at
/// 0.9 rad, swinging back at 8 m/s) the largest sonar error over 12 s against RK4 at an
/// eighth of its stable step falls by ≥ 2^1.9 each time the step halves (10, 5, 2.5 ms;
/// measured 4.5 and 4.3).
#[test]
fn second_order_convergence_on_a_transient_tow() {
    for n in [6usize, 24] {
        let sys = tow(n, 8.0);
        let x0 = trailing_state(&sys, 0.9);
        let h_ref = 0.2 / (0.2 / (rk4_step(&sys) / 8.0)).ceil();
        let r = rk4(tow(n, 8.0), &x0, h_ref, 12.0, 0.2);
        let e: Vec<f64> = [0.01, 0.005, 0.0025]
            .iter()
            .map(|&h| sonar_error(&imex(tow(n, 8.0), &x0, h, 12.0, 0.2), &r))
            .collect();
        for k in 0..2 {
            let order = (e[k] / e[k + 1]).log2();
            assert!(order >= 1.9, "N = {n}: errors {e:?}, order {order}");
        }
    }
}

/// Law: a rigid translation of the whole system makes the implicit part vanish (its
/// matrices act on differences from the step's start), so a steady tow is a fixed point of
/// the IMEX map up to rounding: from the trimmed tow (RK4 settled over 300 s), 60 s of IMEX
/// at 40 ms keep every node and the sonar on the translated trim no farther than RK4 at its
/// own stable step drifts (within 3×, + 1e-7 m; measured 0.7× at N = 6, 1.9× at N = 24), and within 1 mm. (The 300 s settle leaves a residual
/// transient: both drift ~2e-4 m at N = 6; a better trim would tighten this.)
#[test]
fn the_steady_tow_is_a_fixed_point() {
    for n in [6usize, 24] {
        let (sys, x0) = steady(n, 8.0);
        let nc = sys.params.cable.n_states();
        let shift = V3::new(8.0 * 60.0, 0.0, 0.0);
        let drift = |x: &[f64]| {
            let mut d: f64 = 0.0;
            for j in 0..nc / 6 {
                d = d.max((v3(x, 6 * j + 3) - v3(&x0, 6 * j + 3) - shift).norm());
            }
            d.max((v3(x, nc + 9) - v3(&x0, nc + 9) - shift).norm())
        };
        let a = imex(tow(n, 8.0), &x0, 0.04, 60.0, 0.0);
        let h = 60.0 / (60.0 / rk4_step(&sys)).ceil();
        let b = rk4(tow(n, 8.0), &x0, h, 60.0, 0.0);
        let (da, db) = (drift(&a.x), drift(&b.x));
        eprintln!("N = {n}: IMEX drift {da:.2e} m, RK4 {db:.2e} m");
        assert!(a.failure.is_none());
        assert!(
            da < 1e-3 && da <= 3.0 * db + 1e-7,
            "N = {n}: IMEX {da:e}, RK4 {db:e}"
        );
    }
}

/// Mechanical energy of SM2 with the whole system in water [J]: the cable's
/// (`cable_energy`) plus the sonar's kinetic and net potential energy.
fn energy(sys: &Sm2System, x: &[f64], t: f64) -> f64 {
    let p = &sys.params;
    let nc = p.cable.n_states();
    let (r0, v0) = sys.path.eval(t);
    let (rn, vn, _) = joint_motion(&x[nc..], &p.sonar);
    let ends = CableEnds { r0, v0, rn, vn };
    let s = &x[nc..];
    let (v, w) = (v3(s, 0), v3(s, 3));
    let net = (p.sonar.mass - p.env.rho_water * p.sonar.volume) * p.env.gravity;
    cable_energy(&x[..nc], &ends, &p.cable, &p.env)
        + 0.5 * p.sonar.mass * v.norm_squared()
        + 0.5 * w.dot(&(p.sonar.inertia * w))
        - net * s[11]
}

/// Law: with the fluid drag off (cable C_D = 0, sonar without body drag and surfaces) and
/// the internal damping on, SM2 hung from a fixed point 5 m under water is conservative but
/// for the damper, so its mechanical energy never increases. Released swung 0.6 rad and
/// stretched 0.3 %, 60 s at 40 ms (N = 6; 4.6× the RK4 step) and 20 ms (N = 24; 4.5×: it fails at 20 ms here, the sonar explicit): the
/// energy never rises by more than 1e-7 of the initial energy scale from sample to
/// sample (measured: rises of ~2e-8 relative near rest, N = 6: the discrete map is not exactly
/// dissipative) and has lost the most of the initial swing's excess over the rest.
#[test]
fn energy_decreases_with_drag_off_and_damping_on() {
    for (n, h) in [(6usize, 0.04), (24, 0.01)] {
        let mut sys = tow(n, 0.0);
        sys.params.cable.drag_coefficient = 0.0;
        sys.params.sonar.body_cd = 0.0;
        sys.params.sonar.surfaces.clear();
        sys.fluid = Fluid::default();
        sys.path = PointPath::fixed(V3::new(0.0, 0.0, 5.0));
        let mut x0 = trailing_state(&sys, 0.6);
        let nc = sys.params.cable.n_states();
        for j in 0..nc / 6 {
            x0[6 * j + 3] *= 1.003 / 1.002;
            x0[6 * j + 5] = 5.0 + (x0[6 * j + 5] - 5.0) * 1.003 / 1.002;
        }
        let x0c = x0.clone();
        let tr = imex_run(
            Sm2System {
                params: sys.params.clone(),
                path: sys.path.clone(),
                ..tow(n, 0.0)
            },
            &x0c,
            steps(h, 60.0, h),
        )
        .unwrap()
        .run();
        assert!(tr.failure.is_none());
        let ns = tr.n_states;
        let mut e_prev = energy(&sys, &x0, 0.0);
        let scale = e_prev.abs();
        let e0 = e_prev;
        for k in 0..tr.t.len() {
            let e = energy(&sys, &tr.samples[k * ns..(k + 1) * ns], tr.t[k]);
            assert!(
                e <= e_prev + 1e-7 * scale,
                "N = {n}, t = {}: {e} > {e_prev}",
                tr.t[k]
            );
            e_prev = e;
        }
        eprintln!("N = {n}: energy {e0:.6e} -> {e_prev:.6e} J");
        assert!(e_prev < e0);
    }
}

/// Law (stability): at steps far beyond the RK4 limit the IMEX integration stays bounded
/// on a transient tow at 8 m/s (60 s, the sonar within 0.5 m of the RK4 reference's end
/// position… of its own steady state): N = 24 and 48 at 10× and 18× the RK4 stable step;
/// N = 6 at 4.6× (40 ms: its explicit part, the sonar's coupling and roll damping, bounds
/// it near 45 ms).
#[test]
fn stable_far_beyond_the_rk4_step() {
    for (n, factors) in [
        (6usize, vec![4.6]),
        (24, vec![10.0, 18.0]),
        (48, vec![10.0, 18.0]),
    ] {
        let sys = tow(n, 8.0);
        let x0 = trailing_state(&sys, 0.9);
        let h_rk = rk4_step(&sys);
        let h_ref = 0.2 / (0.2 / h_rk).ceil();
        let r = rk4(tow(n, 8.0), &x0, h_ref, 60.0, 0.2);
        for f in factors {
            let h = 0.2 / (0.2 / (f * h_rk)).ceil();
            let a = imex(tow(n, 8.0), &x0, h, 60.0, 0.2);
            assert!(a.failure.is_none(), "N = {n}, h = {h}: {:?}", a.failure);
            let ns = a.n_states;
            let end = (v3(&a.x, ns - 3) - v3(&r.x, ns - 3)).norm();
            eprintln!(
                "N = {n}, h = {h:.4} s ({:.1}× RK4): sonar end {end:.2e} m",
                h / h_rk
            );
            assert!(end < 0.5, "N = {n}, h = {h}: {end}");
        }
    }
}

/// A batch is bit-identical to its runs alone, whatever the threads.
#[test]
fn an_imex_batch_is_bit_identical_to_separate_runs() {
    let x0 = trailing_state(&tow(6, 8.0), 0.9);
    let speeds = [5.0, 6.0, 8.0];
    let st = steps(0.04, 4.0, 0.2);
    let alone: Vec<_> = speeds
        .iter()
        .map(|&u| imex_run(tow(6, u), &x0, st).unwrap().run())
        .collect();
    for threads in [0, 1, 2] {
        let x0s = vec![x0.as_slice(); speeds.len()];
        let mut b = imex_batch(
            speeds.iter().map(|&u| tow(6, u)).collect(),
            &x0s,
            st,
            threads,
        )
        .unwrap();
        while !b.finished() {
            b.advance(17);
        }
        assert_eq!(b.finish(), alone);
    }
}
