//! One runner for every system of the crate: integrate with RK4 over a schedule of steps,
//! in chunks (so that a caller can release a lock or check for interrupts in between),
//! sampling the state and the system's extra outputs, and stopping at the first
//! non-finite state with its time, block and index named.
//!
//! The systems: SM2 ([`Sm2System`], linear or Hermite suspension-point path), the cable
//! with both ends prescribed ([`CableSystem`]), SM1 ([`Sm1`]) and the coupled model
//! ([`Coupled`], with per-step gusts).
use crate::cable::CableSystem;
use crate::coupled::{coupled_rhs, suspension_point, CoupledInput, CoupledParams};
use crate::heli::main_rotor::SectionAero;
use crate::heli::model::{heli_rhs, HeliInput, HeliOut, HeliParams};
use crate::math::V3;
use crate::rk4::{first_non_finite, OdeSystem, Rk4};
use crate::sm2::{sm2_rhs, Sm2System};
use crate::states::Layout;

/// A system the runner can integrate: its right-hand side plus the hooks of a run.
pub trait Simulate: OdeSystem {
    /// Number of extra outputs per sample.
    fn n_outputs(&self) -> usize {
        0
    }
    /// The extra outputs at a sampled state `x` at time `t` (`dx` is scratch space).
    fn outputs(&mut self, _t: f64, _x: &[f64], _dx: &mut [f64], _out: &mut [f64]) {}
    /// Set the inputs of step `k` (0-based, from t0 + k dt) before it is taken.
    fn before_step(&mut self, _k: usize) {}
    /// After a step, at its end time `t`: discrete changes of the state (a winch adds or
    /// removes cable nodes, [`crate::winch`]).
    fn after_step(&mut self, _t: f64, _x: &mut [f64]) {}
    /// The blocks of the state vector (to name a failing state).
    fn layout(&self) -> Layout;
}

/// The schedule of a run: `n_steps` RK4 steps of `dt` from `t0`, the state sampled every
/// `sample_every` steps (0: no samples).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steps {
    pub t0: f64,
    pub dt: f64,
    pub n_steps: usize,
    pub sample_every: usize,
}

/// A state went non-finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Time at the end of the failing step [s].
    pub t: f64,
    /// The failing step, counted from 1.
    pub step: usize,
    /// Index of the first non-finite state in the full vector.
    pub index: usize,
    /// Its block ("heli", "cable", "sonar") and its name in the block.
    pub block: &'static str,
    pub state: String,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} state '{}' (index {}) became non-finite at t = {} s (step {})",
            self.block, self.state, self.index, self.t, self.step
        )
    }
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times [s].
    pub t: Vec<f64>,
    /// Sampled states, row-major (one row of `n_states` per sample).
    pub samples: Vec<f64>,
    /// Extra outputs at the samples, row-major (`n_outputs` per sample).
    pub outputs: Vec<f64>,
    pub n_states: usize,
    pub n_outputs: usize,
    /// The state at the end (at a failure: the non-finite state of the failing step).
    pub x: Vec<f64>,
    /// Time of `x` [s].
    pub t_final: f64,
    /// Steps taken.
    pub steps_done: usize,
    pub failure: Option<Failure>,
}

/// A one-step integrator of a system `S` (RK4 for every system; SM2 also has the IMEX
/// [`crate::imex::Ars232`]).
pub trait Stepper<S> {
    /// One step of size `dt` from time `t`, in place.
    fn step(&mut self, sys: &mut S, t: f64, x: &mut [f64], dt: f64);
}

impl<S: OdeSystem> Stepper<S> for Rk4 {
    fn step(&mut self, sys: &mut S, t: f64, x: &mut [f64], dt: f64) {
        Rk4::step(self, sys, t, x, dt)
    }
}

/// A run in progress: the system `S` integrated by the stepper `I` (RK4 by default).
pub struct Run<S: Simulate, I: Stepper<S> = Rk4> {
    pub sys: S,
    steps: Steps,
    rk: I,
    dx: Vec<f64>,
    out: Vec<f64>,
    traj: Trajectory,
}

impl<S: Simulate> Run<S> {
    /// Check the state length and the step, and set up, with RK4.
    pub fn new(sys: S, x0: &[f64], steps: Steps) -> Result<Self, String> {
        let rk = Rk4::new(sys.dim());
        Run::with_stepper(sys, x0, steps, rk)
    }
}

impl<S: Simulate, I: Stepper<S>> Run<S, I> {
    /// Check the state length and the step, and set up, with the stepper `rk`.
    pub fn with_stepper(sys: S, x0: &[f64], steps: Steps, rk: I) -> Result<Self, String> {
        let n = sys.dim();
        if x0.len() != n {
            return Err(format!("the state must have {n} entries, got {}", x0.len()));
        }
        if !(steps.dt > 0.0 && steps.dt.is_finite() && steps.t0.is_finite()) {
            return Err("dt must be positive and finite, t0 finite".into());
        }
        let n_out = sys.n_outputs();
        let n_samples = steps.n_steps.checked_div(steps.sample_every).unwrap_or(0);
        Ok(Run {
            rk,
            dx: vec![0.0; n],
            out: vec![0.0; n_out],
            traj: Trajectory {
                t: Vec::with_capacity(n_samples),
                samples: Vec::with_capacity(n_samples * n),
                outputs: Vec::with_capacity(n_samples * n_out),
                n_states: n,
                n_outputs: n_out,
                x: x0.to_vec(),
                t_final: steps.t0,
                steps_done: 0,
                failure: None,
            },
            sys,
            steps,
        })
    }

    /// Continue a trajectory from its step `k0`: the run's initial state is taken as the
    /// state after step `k0` of the schedule, the steps before are neither taken nor
    /// sampled (the samples start with step k0 + 1's). With the state a full run has after
    /// step k0, the rest is bit-identical to that run's (the step times are t0 + k dt
    /// alike). Errors if k0 exceeds the steps or the run has begun.
    pub fn start_at(&mut self, k0: usize) -> Result<(), String> {
        if k0 > self.steps.n_steps || self.traj.steps_done != 0 {
            return Err(format!(
                "start step {k0} beyond the {} steps, or the run has begun",
                self.steps.n_steps
            ));
        }
        self.traj.steps_done = k0;
        self.traj.t_final = self.steps.t0 + k0 as f64 * self.steps.dt;
        Ok(())
    }

    /// True when every step is taken or a state went non-finite.
    pub fn finished(&self) -> bool {
        self.traj.failure.is_some() || self.traj.steps_done >= self.steps.n_steps
    }

    /// (time integrated, time scheduled) [s].
    pub fn progress(&self) -> (f64, f64) {
        let dt = self.steps.dt;
        (
            self.traj.steps_done as f64 * dt,
            self.steps.n_steps as f64 * dt,
        )
    }

    /// Take up to `max_steps` steps.
    pub fn advance(&mut self, max_steps: usize) {
        let Steps {
            t0,
            dt,
            n_steps,
            sample_every,
        } = self.steps;
        let tr = &mut self.traj;
        let end = n_steps.min(tr.steps_done.saturating_add(max_steps));
        while tr.failure.is_none() && tr.steps_done < end {
            let k = tr.steps_done;
            self.sys.before_step(k);
            self.rk
                .step(&mut self.sys, t0 + k as f64 * dt, &mut tr.x, dt);
            let t = t0 + (k + 1) as f64 * dt;
            self.sys.after_step(t, &mut tr.x);
            tr.steps_done = k + 1;
            tr.t_final = t;
            if let Some(index) = first_non_finite(&tr.x) {
                let (block, state) = self.sys.layout().name(index);
                tr.failure = Some(Failure {
                    t,
                    step: k + 1,
                    index,
                    block,
                    state,
                });
            } else if sample_every > 0 && (k + 1).is_multiple_of(sample_every) {
                tr.t.push(t);
                tr.samples.extend_from_slice(&tr.x);
                if tr.n_outputs > 0 {
                    self.sys.outputs(t, &tr.x, &mut self.dx, &mut self.out);
                    tr.outputs.extend_from_slice(&self.out);
                }
            }
        }
    }

    /// The trajectory (of the steps taken so far).
    pub fn finish(self) -> Trajectory {
        self.traj
    }

    /// Take every step at once.
    pub fn run(mut self) -> Trajectory {
        self.advance(usize::MAX);
        self.finish()
    }
}

/// Independent runs of one kind of system over the same schedule, advanced in parallel
/// (rayon), e.g. the finite-difference copies of a prediction. Each run is exactly the
/// [`Run`] it would be alone (same steps, same arithmetic), so the trajectories are
/// bit-identical to separate runs, whatever the number of threads.
pub struct Batch<S: Simulate + Send, I: Stepper<S> + Send = Rk4> {
    pub runs: Vec<Run<S, I>>,
    pool: Option<rayon::ThreadPool>,
}

/// Rayon's worker count for `threads` (0: the global pool, which honours
/// `RAYON_NUM_THREADS`, else the number of cores).
pub fn pool_threads(threads: usize) -> usize {
    if threads == 0 {
        rayon::current_num_threads()
    } else {
        threads
    }
}

impl<S: Simulate + Send> Batch<S> {
    /// One RK4 run per (system, initial state), on `threads` workers (0: rayon's global
    /// pool).
    pub fn new(
        systems: Vec<S>,
        x0s: &[&[f64]],
        steps: Steps,
        threads: usize,
    ) -> Result<Self, String> {
        Batch::with_steppers(systems, x0s, steps, threads, |s| Rk4::new(s.dim()))
    }
}

impl<S: Simulate + Send, I: Stepper<S> + Send> Batch<S, I> {
    /// One run per (system, initial state), each with the stepper `stepper(&system)`, on
    /// `threads` workers (0: rayon's global pool).
    pub fn with_steppers(
        systems: Vec<S>,
        x0s: &[&[f64]],
        steps: Steps,
        threads: usize,
        stepper: impl Fn(&S) -> I,
    ) -> Result<Self, String> {
        if systems.len() != x0s.len() {
            return Err(format!(
                "{} systems but {} initial states",
                systems.len(),
                x0s.len()
            ));
        }
        let runs = systems
            .into_iter()
            .zip(x0s)
            .map(|(s, x0)| {
                let rk = stepper(&s);
                Run::with_stepper(s, x0, steps, rk)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let pool = if threads == 0 {
            None
        } else {
            let p = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
            Some(p.map_err(|e| e.to_string())?)
        };
        Ok(Batch { runs, pool })
    }

    /// [`Run::start_at`] for each run: `starts[i]` for run i.
    pub fn start_at(&mut self, starts: &[usize]) -> Result<(), String> {
        if starts.len() != self.runs.len() {
            return Err(format!(
                "{} start steps for {} runs",
                starts.len(),
                self.runs.len()
            ));
        }
        self.runs
            .iter_mut()
            .zip(starts)
            .try_for_each(|(r, &k)| r.start_at(k))
    }

    /// The workers this batch runs on.
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }

    /// True when every run is finished.
    pub fn finished(&self) -> bool {
        self.runs.iter().all(Run::finished)
    }

    /// Take up to `max_steps` steps in every run, in parallel.
    pub fn advance(&mut self, max_steps: usize) {
        use rayon::prelude::*;
        let runs = &mut self.runs;
        match &self.pool {
            Some(p) => p.install(|| runs.par_iter_mut().for_each(|r| r.advance(max_steps))),
            None => runs.par_iter_mut().for_each(|r| r.advance(max_steps)),
        }
    }

    /// The trajectories, in the order of the systems.
    pub fn finish(self) -> Vec<Trajectory> {
        self.runs.into_iter().map(Run::finish).collect()
    }

    /// Take every step at once.
    pub fn run(mut self) -> Vec<Trajectory> {
        self.advance(usize::MAX);
        self.finish()
    }
}

/// SM2 outputs: the force of the cable on the suspension point (3) NED [N] and the
/// suspension point (3) NED [m].
impl Simulate for Sm2System {
    fn n_outputs(&self) -> usize {
        6
    }
    fn outputs(&mut self, t: f64, x: &[f64], dx: &mut [f64], out: &mut [f64]) {
        let inp = self.input_at(t);
        let f = sm2_rhs(x, &inp, &self.params, dx).cable.top;
        out.copy_from_slice(&[f.x, f.y, f.z, inp.r0.x, inp.r0.y, inp.r0.z]);
    }
    fn layout(&self) -> Layout {
        Layout::sm2(self.params.cable.n_elements)
    }
}

/// Cable outputs: the force of the cable on its top end (3) and on its bottom end (3),
/// NED [N].
impl Simulate for CableSystem {
    fn n_outputs(&self) -> usize {
        6
    }
    fn outputs(&mut self, t: f64, x: &[f64], dx: &mut [f64], out: &mut [f64]) {
        self.rhs(t, x, dx);
        let (a, b) = (self.last.top, self.last.bottom);
        out.copy_from_slice(&[a.x, a.y, a.z, b.x, b.y, b.z]);
    }
    fn layout(&self) -> Layout {
        Layout::cable(self.params.n_elements)
    }
}

/// SM1 with constant inputs, borrowing its parameters.
pub struct Sm1<'a, A: SectionAero> {
    pub params: &'a HeliParams<A>,
    pub input: HeliInput,
}

/// The 9 SM1 diagnostics: main- and tail-rotor shaft power [W], C_T, and the fuselage
/// accelerations u̇ v̇ ẇ [m/s²] ṗ q̇ ṙ [rad/s²].
pub fn heli_diagnostics(o: &HeliOut) -> [f64; 9] {
    let a = o.body_acc;
    [
        o.power_mr, o.power_tr, o.ct, a[0], a[1], a[2], a[3], a[4], a[5],
    ]
}

impl<A: SectionAero> OdeSystem for Sm1<'_, A> {
    fn dim(&self) -> usize {
        crate::heli::model::N_STATES
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        heli_rhs(x, &self.input, self.params, dx);
    }
}

/// SM1 outputs: [`heli_diagnostics`].
impl<A: SectionAero> Simulate for Sm1<'_, A> {
    fn n_outputs(&self) -> usize {
        9
    }
    fn outputs(&mut self, _t: f64, x: &[f64], dx: &mut [f64], out: &mut [f64]) {
        out.copy_from_slice(&heli_diagnostics(&heli_rhs(
            x,
            &self.input,
            self.params,
            dx,
        )));
    }
    fn layout(&self) -> Layout {
        Layout::heli()
    }
}

/// The coupled model with constant controls and a gust per step (one gust: constant).
pub struct Coupled<'a, A: SectionAero> {
    pub params: &'a CoupledParams<A>,
    pub input: CoupledInput,
    /// Gust at the helicopter NED [m/s] for each step, or one for all.
    pub gusts: Vec<V3>,
}

impl<A: SectionAero> OdeSystem for Coupled<'_, A> {
    fn dim(&self) -> usize {
        self.params.n_states()
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        coupled_rhs(x, &self.input, self.params, dx);
    }
}

/// Coupled outputs: the cable force on the helicopter (3) NED [N], the suspension point (3)
/// NED [m], main- and tail-rotor shaft power [W].
impl<A: SectionAero> Simulate for Coupled<'_, A> {
    fn n_outputs(&self) -> usize {
        8
    }
    fn outputs(&mut self, _t: f64, x: &[f64], dx: &mut [f64], out: &mut [f64]) {
        let o = coupled_rhs(x, &self.input, self.params, dx);
        let nh = crate::heli::model::N_STATES;
        let (r0, _) = suspension_point(&x[..nh], &self.params.heli);
        let f = o.sm2.cable.top;
        out.copy_from_slice(&[
            f.x,
            f.y,
            f.z,
            r0.x,
            r0.y,
            r0.z,
            o.heli.power_mr,
            o.heli.power_tr,
        ]);
    }
    fn before_step(&mut self, k: usize) {
        if let Some(g) = self.gusts.get(k).or(self.gusts.first()) {
            self.input.gust = *g;
        }
    }
    fn layout(&self) -> Layout {
        Layout::coupled(self.params.sm2.cable.n_elements)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cable::{DragModel, Fluid};
    use crate::fixture;
    use crate::path::PointPath;
    use crate::sm2::Sm2Params;

    fn sm2(n: usize) -> Sm2System {
        Sm2System {
            params: Sm2Params {
                env: fixture::env(),
                cable: fixture::cable(n, 0.8, DragModel::AblowSchechter),
                sonar: fixture::sonar(),
            },
            path: PointPath::Linear {
                r0: V3::new(0.0, 0.0, -50.0),
                v: V3::new(5.0, 0.0, 0.0),
                t0: 0.0,
            },
            fluid: Fluid::default(),
            theta_w: 0.0,
            last: Default::default(),
        }
    }

    fn hanging(sys: &Sm2System) -> Vec<f64> {
        let n = sys.params.cable.n_elements;
        let mut x = vec![0.0; sys.dim()];
        let nc = 6 * (n - 1);
        let l = sys.params.cable.length;
        for i in 1..n {
            x[6 * (i - 1) + 5] = -50.0 + l * i as f64 / n as f64;
        }
        x[nc + 11] = -50.0 + l + 0.25;
        x
    }

    #[test]
    fn chunks_do_not_change_the_trajectory() {
        let steps = Steps {
            t0: 1.0,
            dt: 0.005,
            n_steps: 1000,
            sample_every: 7,
        };
        let s = sm2(6);
        let x0 = hanging(&s);
        let whole = Run::new(s, &x0, steps).unwrap().run();
        let mut run = Run::new(sm2(6), &x0, steps).unwrap();
        while !run.finished() {
            run.advance(333);
        }
        let chunked = run.finish();
        assert_eq!(whole, chunked);
        assert_eq!(whole.t.len(), 1000 / 7);
        assert_eq!(whole.outputs.len(), 6 * (1000 / 7));
        assert_eq!(whole.t[0], 1.0 + 7.0 * 0.005);
        assert!(whole.failure.is_none() && whole.steps_done == 1000);
    }

    #[test]
    fn a_batch_is_bit_identical_to_separate_runs() {
        let steps = Steps {
            t0: 0.5,
            dt: 0.005,
            n_steps: 600,
            sample_every: 40,
        };
        let speeds = [4.0, 5.0, 6.0, 7.5, 9.0];
        let mk = |v: f64| {
            let mut s = sm2(6);
            s.path = PointPath::Linear {
                r0: V3::new(0.0, 0.0, -50.0),
                v: V3::new(v, 0.3 * v, 0.0),
                t0: 0.0,
            };
            s
        };
        let x0 = hanging(&sm2(6));
        let alone: Vec<_> = speeds
            .iter()
            .map(|&v| Run::new(mk(v), &x0, steps).unwrap().run())
            .collect();
        for threads in [0, 1, 2, 3] {
            let x0s = vec![x0.as_slice(); speeds.len()];
            let systems = speeds.iter().map(|&v| mk(v)).collect();
            let mut b = Batch::new(systems, &x0s, steps, threads).unwrap();
            assert!(b.threads() >= 1);
            while !b.finished() {
                b.advance(170);
            }
            assert_eq!(b.finish(), alone, "threads = {threads}");
        }
        let two = vec![x0.as_slice(); 2];
        assert!(Batch::new(vec![mk(1.0)], &two, steps, 0).is_err());
    }

    /// Law: a run started at step k0 from a full run's state after step k0 continues it bit
    /// for bit (samples, outputs, final state), alone and in a batch.
    #[test]
    fn a_run_started_midway_continues_the_full_run() {
        let steps = Steps {
            t0: 0.3,
            dt: 0.005,
            n_steps: 600,
            sample_every: 20,
        };
        let s = sm2(6);
        let x0 = hanging(&s);
        let full = Run::new(sm2(6), &x0, steps).unwrap().run();
        let n = full.n_states;
        for k0 in [0usize, 20, 340, 600] {
            let xk = if k0 == 0 {
                x0.clone()
            } else {
                full.samples[(k0 / 20 - 1) * n..(k0 / 20) * n].to_vec()
            };
            let mut run = Run::new(sm2(6), &xk, steps).unwrap();
            run.start_at(k0).unwrap();
            let tail = run.run();
            assert_eq!(tail.samples[..], full.samples[k0 / 20 * n..]);
            assert_eq!(tail.outputs[..], full.outputs[k0 / 20 * 6..]);
            assert_eq!(tail.t[..], full.t[k0 / 20..]);
            assert_eq!(
                (tail.x.clone(), tail.t_final),
                (full.x.clone(), full.t_final)
            );
            let mut b = Batch::new(vec![sm2(6), sm2(6)], &[&x0, &xk], steps, 2).unwrap();
            b.start_at(&[0, k0]).unwrap();
            let both = b.run();
            assert_eq!(both[0], full);
            assert_eq!(both[1], tail);
        }
        let mut run = Run::new(sm2(6), &x0, steps).unwrap();
        assert!(run.start_at(601).is_err());
        let mut b = Batch::new(vec![sm2(6)], &[&x0], steps, 1).unwrap();
        assert!(b.start_at(&[0, 0]).is_err());
    }

    #[test]
    fn a_failure_names_time_block_and_state() {
        let mut s = sm2(6);
        s.params.cable.damping = f64::NAN;
        let x0 = hanging(&s);
        let steps = Steps {
            t0: 0.0,
            dt: 0.01,
            n_steps: 10,
            sample_every: 1,
        };
        let tr = Run::new(s, &x0, steps).unwrap().run();
        let f = tr.failure.expect("NaN damping fails");
        assert_eq!((f.step, f.t, f.block), (1, 0.01, "cable"));
        assert_eq!((f.index, f.state.as_str()), (0, "vx_e_1"));
        assert!(tr.t.is_empty() && tr.steps_done == 1);
    }
}
