//! Timing and regression dump of the cable kernel inside SM2 (cable + sonar, RK4), the
//! baseline tow parameters (`fixture`), a steady tow at 5 m/s from a given state.
//!
//! `cargo run --release -p helitow-core --example cable_kernel -- STATE MODEL AIR DT [time|dump]`
//!
//! STATE: a text file with the SM2 state on one line (6(N−1) + 12 numbers, e.g. from
//! `helitow.trim_tow(cfg, 5.0).state`); N follows from its length. MODEL: `normal` or
//! `as` (Ablow–Schechter); AIR: 0 or 1 (air drag); DT: the RK4 step [s].
//! `time` prints the CPU time per SM2 right-hand side inside RK4 and per cable
//! right-hand side alone, both also per element; `dump` prints the state every 100 steps
//! over 20 000 steps at full precision (to compare two builds).
use helitow_core::cable::cable_rhs;
use helitow_core::fixture;
use helitow_core::math::V3;
use helitow_core::sonar::{joint_motion, sonar_rhs};
use helitow_core::{CableEnds, DragModel, Fluid, PointPath, Rk4, Sm2Out, Sm2Params, Sm2System};

fn cpu_now() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("schedstat");
    s.split_whitespace().next().unwrap().parse::<f64>().unwrap() * 1e-9
}

/// Best of 7 of `f` [s of CPU time]; `f` returns a number to keep its work alive.
fn best_of_7(mut f: impl FnMut() -> f64, sink: &mut f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t0 = cpu_now();
        *sink += f();
        best = best.min(cpu_now() - t0);
    }
    best
}

/// SM2 of the baseline tow with `n` elements, drag model and air drag as given.
fn system(n: usize, model: DragModel, air: bool) -> Sm2System {
    let mut cable = fixture::cable(n, 0.8, model);
    cable.air_drag = air;
    Sm2System {
        params: Sm2Params {
            env: fixture::env(),
            cable,
            sonar: fixture::sonar(),
        },
        path: PointPath::Linear {
            r0: V3::new(0.0, 0.0, -50.0),
            v: V3::new(5.0, 0.0, 0.0),
            t0: 0.0,
        },
        fluid: Fluid::default(),
        theta_w: 0.0,
        last: Sm2Out::default(),
    }
}

/// CPU time [s] of `calls` cable right-hand sides on the cable of state `x0`.
fn time_cable(sys: &Sm2System, x0: &[f64], calls: usize, sink: &mut f64) -> f64 {
    let p = &sys.params;
    let nc = p.cable.n_states();
    let ends = CableEnds {
        r0: V3::new(0.0, 0.0, -50.0),
        v0: V3::new(5.0, 0.0, 0.0),
        rn: V3::new(x0[nc - 3] - 5.0, x0[nc - 2], x0[nc - 1] + 5.0),
        vn: V3::new(x0[nc - 6], x0[nc - 5], x0[nc - 4]),
    };
    let mut dx = vec![0.0; nc];
    let fluid = Fluid::default();
    let run = || {
        let mut s = 0.0;
        for k in 0..calls {
            let mut e = ends;
            e.rn.x += k as f64 * 1e-12;
            s += cable_rhs(&x0[..nc], &e, &fluid, &p.cable, &p.env, &mut dx)
                .top
                .x
                + dx[0];
        }
        s
    };
    best_of_7(run, sink)
}

/// CPU time [s] of `calls` sonar joint motions and right-hand sides on the sonar of `x0`.
fn time_sonar(sys: &Sm2System, x0: &[f64], calls: usize, sink: &mut f64) -> f64 {
    let p = &sys.params;
    let xs = &x0[p.cable.n_states()..];
    let mut dxs = [0.0; 12];
    let run = || {
        let mut s = 0.0;
        for k in 0..calls {
            let (rn, _, _) = joint_motion(xs, &p.sonar);
            let t = V3::new(k as f64 * 1e-9, 0.0, 9000.0);
            sonar_rhs(xs, &t, &V3::zeros(), 0.0, &p.sonar, &p.env, &mut dxs);
            s += dxs[0] + rn.x;
        }
        s
    };
    best_of_7(run, sink)
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&a[1]).expect("the state file");
    let x0: Vec<f64> = text
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let n = (x0.len() - 12) / 6 + 1;
    let model = match a[2].as_str() {
        "normal" => DragModel::Normal,
        _ => DragModel::AblowSchechter,
    };
    let dt: f64 = a[4].parse().unwrap();
    let mut sys = system(n, model, a[3] == "1");
    let mut rk = Rk4::new(x0.len());
    let mut s = Vec::new();
    if a.get(5).map(String::as_str) == Some("dump") {
        let mut x = x0.clone();
        rk.integrate(&mut sys, 0.0, &mut x, dt, 20_000, 100, &mut s)
            .unwrap();
        for row in s.chunks(x.len()) {
            let r: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
            println!("{}", r.join(" "));
        }
        return;
    }
    let mut sink = 0.0;
    let steps = 600_000 / n;
    let rk4 = || {
        let mut x = x0.clone();
        rk.integrate(&mut sys, 0.0, &mut x, dt, steps, 0, &mut s)
            .unwrap();
        x[0]
    };
    let per = best_of_7(rk4, &mut sink) / (4 * steps) as f64 * 1e9;
    let calls = 4_000_000 / n;
    let per_c = time_cable(&sys, &x0, calls, &mut sink) / calls as f64 * 1e9;
    let per_s = time_sonar(&sys, &x0, 200_000, &mut sink) / 200_000.0 * 1e9;
    println!(
        "N = {n:>2}: SM2 rhs in RK4 {per:8.1} ns ({:5.1} ns/element); cable rhs {per_c:8.1} ns \
         ({:5.1} ns/element); sonar {per_s:.1} ns (sink {sink:.3e})",
        per / n as f64,
        per_c / n as f64
    );
}
