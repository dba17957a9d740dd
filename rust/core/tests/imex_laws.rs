//! Laws of the IMEX integrator of SM2 (`helitow_core::imex`, ARS(2,3,2)): its order of
//! convergence, the steady tow as a fixed point, the energy decay with drag off, and its
//! stability at steps many times the RK4 limit.
mod common;

use helitow_core::cable::{cable_energy, straight_line_state, CableEnds};
use helitow_core::imex::{ImexRun, ImexBatch};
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
    ImexRun::new(sys, x0, steps(dt, t_end, sample)).unwrap().run()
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

/// Largest distance between the node positions of two states' cables [m].
fn cable_error(a: &[f64], b: &[f64], nc: usize) -> f64 {
    (0..nc / 6)
        .map(|j| (v3(a, 6 * j + 3) - v3(b, 6 * j + 3)).norm())
        .fold(0.0, f64::max)
}

/// RK4 stable step at 10 m/s of normal speed (`CableParams::stable_step_at`).
fn rk4_step(sys: &Sm2System) -> f64 {
    sys.params.cable.stable_step_at(sys.params.env.rho_water, 10.0)
}

#[test]
fn explore() {
    for n in [6usize, 24] {
        let sys = tow(n, 8.0);
        let x0 = trailing_state(&sys, 0.9);
        let h_ref = 0.2 / (0.2 / (rk4_step(&sys) / 8.0)).ceil();
        let r = rk4(tow(n, 8.0), &x0, h_ref, 12.0, 0.2);
        for h in [0.1, 0.05, 0.04, 0.02, 0.01, 0.005, 0.0025, 0.00125] {
            let a = imex(tow(n, 8.0), &x0, h, 12.0, 0.2);
            let nc = sys.params.cable.n_states();
            if a.failure.is_some() { eprintln!("N={n} h={h}: {:?}", a.failure); continue; }
            eprintln!("N={n} h={h}: sonar {:.3e} cable(end) {:.3e} fail {:?}", sonar_error(&a, &r), cable_error(&a.x, &r.x, nc), a.failure);
        }
    }
}

#[test]
fn debug_blowup() {
    let n = 6;
    let sys = tow(n, 8.0);
    let x0 = trailing_state(&sys, 0.9);
    let nc = sys.params.cable.n_states();
    let a = imex(tow(n, 8.0), &x0, 0.04, 0.2, 0.04);
    let ns = a.n_states;
    for k in 0..a.t.len() {
        let row = &a.samples[k * ns..(k + 1) * ns];
        let vmax: Vec<String> = (0..n - 1).map(|j| format!("{:.2}", v3(row, 6 * j).norm())).collect();
        eprintln!("t={:.2} node |v| {:?} sonar v {:?} w {:?} att {:?}", a.t[k], vmax, &row[nc..nc + 3], &row[nc + 3..nc + 6], &row[nc + 6..nc + 9]);
    }
}
