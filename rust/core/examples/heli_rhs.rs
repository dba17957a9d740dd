//! Timing and regression dump of the SM1 right-hand side (the UH-60A fixture).
//!
//! `cargo run --release -p helitow-core --example heli_rhs -- [STATES] [time|dump]`
//!
//! STATES: a whitespace-separated text file, one case per line: 25 states, 4 controls,
//! wind (3, NED), external force (3, NED). Without it, one forward-flight state.
//! `time` (the default) prints the CPU time per right-hand side, cycling over the cases,
//! and per RK4 step along a trajectory from the first case; `dump` prints, per case, the
//! 25 derivatives and the diagnostics at full precision (to compare two builds).
use helitow_core::heli::fixture::uh60;
use helitow_core::heli::model::{heli_rhs, HeliInput, HeliOut, HeliSystem, N_STATES};
use helitow_core::math::V3;
use helitow_core::rk4::Rk4;

/// Seconds since `wall`: this thread's CPU time (Linux schedstat) when it can be read, so
/// that the figure does not depend on how many other processes share the cores; else wall.
fn seconds(wall: std::time::Instant, cpu0: Option<f64>) -> f64 {
    match (cpu0, cpu_now()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    }
}

fn cpu_now() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

fn cases(path: Option<&String>) -> Vec<([f64; N_STATES], HeliInput)> {
    let Some(path) = path else {
        let mut x = [0.0; N_STATES];
        x[0] = 20.0;
        x[16..20].copy_from_slice(&[0.06; 4]);
        x[21] = 0.04;
        let inp = HeliInput {
            controls: [0.25, 0.0, 0.03, 0.15],
            ..Default::default()
        };
        return vec![(x, inp)];
    };
    let text = std::fs::read_to_string(path).expect("the states file");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|s| s.parse().unwrap()).collect();
            assert_eq!(v.len(), N_STATES + 10, "a line needs 35 numbers");
            let mut x = [0.0; N_STATES];
            x.copy_from_slice(&v[..N_STATES]);
            let c = &v[N_STATES..];
            let inp = HeliInput {
                controls: [c[0], c[1], c[2], c[3]],
                wind: V3::new(c[4], c[5], c[6]),
                ext_force: V3::new(c[7], c[8], c[9]),
                frozen_body: false,
            };
            (x, inp)
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cs = cases(args.get(1).filter(|a| *a != "time" && *a != "dump"));
    let mode = args
        .iter()
        .skip(1)
        .find(|a| *a == "dump")
        .map_or("time", |s| s);
    let p = uh60();
    let mut dx = [0.0; N_STATES];
    if mode == "dump" {
        for (x, inp) in &cs {
            let o: HeliOut = heli_rhs(x, inp, &p, &mut dx);
            let diag = [
                o.power_mr,
                o.power_tr,
                o.ct,
                o.rotor_force.x,
                o.rotor_force.z,
            ];
            let all: Vec<String> = dx
                .iter()
                .chain(&diag)
                .map(|v| format!("{v:.17e}"))
                .collect();
            println!("{}", all.join(" "));
        }
        return;
    }
    let n_calls = 200_000usize;
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..5 {
        let (w0, t0) = (std::time::Instant::now(), cpu_now());
        for k in 0..n_calls {
            let (x, inp) = &cs[k % cs.len()];
            sink += heli_rhs(x, inp, &p, &mut dx).ct + dx[0];
        }
        best = best.min(seconds(w0, t0) / n_calls as f64);
    }
    println!(
        "rhs: {:.1} ns per call over {} cases (sink {sink:.3})",
        best * 1e9,
        cs.len()
    );
    let (x0, inp) = cs[0];
    let mut sys = HeliSystem {
        params: p,
        input: inp,
        last: HeliOut::default(),
    };
    let dt = 2.0 * std::f64::consts::PI / (4.0 * 27.0) / 18.0;
    let n = 20_000;
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let mut y = x0;
        let mut s = Vec::new();
        let (w0, t0) = (std::time::Instant::now(), cpu_now());
        Rk4::new(N_STATES)
            .integrate(&mut sys, 0.0, &mut y, dt, n, 0, &mut s)
            .unwrap();
        best = best.min(seconds(w0, t0) / n as f64);
        sink += y[0];
    }
    println!(
        "rk4 step: {:.1} ns ({:.1} ns per rhs) (sink {sink:.3})",
        best * 1e9,
        best * 1e9 / 4.0
    );
}
