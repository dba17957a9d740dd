//! Measurements of the IMEX integrator of SM2 (issue 11): cost per step at N = 6, 24, 48
//! against RK4 at its stable step, and the sonar's position over a 12 s prediction (a
//! steady tow at 8 m/s turning at 3 deg/s) against RK4 at a quarter of its stable step.
//! `cargo run --release -p helitow-core --example imex_measure`
use helitow_core::imex::imex_run;
use helitow_core::math::{v3, V3};
use helitow_core::sim::{Run, Steps, Trajectory};
use helitow_core::{fixture, DragModel, Fluid, PointPath, Sm2Params, Sm2System};

fn system(n: usize, path: PointPath) -> Sm2System {
    Sm2System {
        params: Sm2Params {
            env: fixture::env(),
            cable: fixture::cable(n, 0.8, DragModel::AblowSchechter),
            sonar: fixture::sonar(),
        },
        path,
        fluid: Fluid::default(),
        theta_w: 0.0,
        last: Default::default(),
    }
}

/// A turn at rate `w` [rad/s] starting at t = 0 from straight flight north at `u` [m/s],
/// 50 m up (Hermite samples every 0.2 s; straight before t = 0).
fn turn(u: f64, w: f64, t_end: f64) -> PointPath {
    let k = (t_end / 0.2).round() as usize + 1;
    let (mut t, mut r, mut v) = (vec![], vec![], vec![]);
    for i in 0..=k {
        let s = i as f64 * 0.2;
        let (sn, cs) = (w * s).sin_cos();
        t.push(s);
        r.push(V3::new(u * sn / w, u * (1.0 - cs) / w, -50.0));
        v.push(V3::new(u * cs, u * sn, 0.0));
    }
    PointPath::Hermite { t, r, v }
}

fn steps(t0: f64, dt: f64, t_end: f64, sample: f64) -> Steps {
    Steps {
        t0,
        dt,
        n_steps: (t_end / dt).round() as usize,
        sample_every: (sample / dt).round() as usize,
    }
}

fn sonar_err(a: &Trajectory, b: &Trajectory) -> f64 {
    let n = a.n_states;
    (0..a.t.len().min(b.t.len()))
        .map(|k| (v3(&a.samples, k * n + n - 3) - v3(&b.samples, k * n + n - 3)).norm())
        .fold(0.0, f64::max)
}

fn main() {
    let u = 8.0;
    for n in [6usize, 24, 48] {
        // steady tow: RK4 for 300 s along a straight line ending at t = 0
        let s0 = system(
            n,
            PointPath::Linear {
                r0: V3::new(-2400.0, 0.0, -50.0),
                v: V3::new(u, 0.0, 0.0),
                t0: -300.0,
            },
        );
        let h_rk = s0
            .params
            .cable
            .stable_step_at(s0.params.env.rho_water, 10.0);
        let nc = s0.params.cable.n_states();
        let mut x0 = vec![0.0; s0.params.n_states()];
        for j in 1..n {
            x0[6 * (j - 1)] = u;
            x0[6 * (j - 1) + 3] = -2400.0;
            x0[6 * (j - 1) + 5] = -50.0 + 240.0 * j as f64 / n as f64;
        }
        x0[nc] = u;
        x0[nc + 9] = -2400.0;
        x0[nc + 11] = -50.0 + 240.0 + 0.25;
        let hs = 0.2 / (0.2 / h_rk).ceil();
        let settle = Run::new(s0, &x0, steps(-300.0, hs / 4.0, 300.0, 0.0))
            .unwrap()
            .run();
        assert!(settle.failure.is_none(), "{:?}", settle.failure);
        let x0 = settle.x;
        // reference and test predictions over 12 s of the turn
        let h_ref = 0.2 / (0.2 / (h_rk / 4.0)).ceil();
        let path = turn(u, 3f64.to_radians(), 13.0);
        let r = Run::new(system(n, path.clone()), &x0, steps(0.0, h_ref, 12.0, 0.2))
            .unwrap()
            .run();
        // cost per step
        let time = |f: &mut dyn FnMut()| {
            let t = std::time::Instant::now();
            f();
            t.elapsed().as_secs_f64()
        };
        let reps = 5;
        let n_rk = (12.0 / hs).round();
        let t_rk = time(&mut || {
            for _ in 0..reps {
                Run::new(system(n, path.clone()), &x0, steps(0.0, hs, 12.0, 0.2))
                    .unwrap()
                    .run();
            }
        }) / reps as f64;
        let rk = Run::new(system(n, path.clone()), &x0, steps(0.0, hs, 12.0, 0.2))
            .unwrap()
            .run();
        println!(
            "N={n:2} RK4 h={:.2} ms: {:.0} ns/step, 12 s in {:.2} ms, sonar err {:.2e} m",
            hs * 1e3,
            t_rk / n_rk * 1e9,
            t_rk * 1e3,
            sonar_err(&rk, &r)
        );
        for h in [0.01, 0.02, 0.04, 0.05] {
            let t_im = time(&mut || {
                for _ in 0..reps {
                    imex_run(system(n, path.clone()), &x0, steps(0.0, h, 12.0, 0.2))
                        .unwrap()
                        .run();
                }
            }) / reps as f64;
            let a = imex_run(system(n, path.clone()), &x0, steps(0.0, h, 12.0, 0.2))
                .unwrap()
                .run();
            println!(
                "N={n:2} IMEX h={:.0} ms: {:.0} ns/step, 12 s in {:.2} ms ({:.1}x faster), sonar err {:.2e} m{}",
                h * 1e3, t_im / (12.0 / h) * 1e9, t_im * 1e3, t_rk / t_im, sonar_err(&a, &r),
                a.failure.map_or(String::new(), |f| format!(" FAILED {f}"))
            );
        }
    }
}
