//! Thin pyo3 + numpy binding of helitow-core: conversions only.
//!
//! Parameters arrive as the JSON of the core's schema (`helitow_core::config`, from
//! `Config.core_json()`); every run goes through the core's runner (`helitow_core::sim`)
//! and comes back as one [`Trajectory`] whose `failure` names the time, block and state
//! that went non-finite (Python raises `SimulationError` from it). Arrays are borrowed
//! from numpy without copying; long runs release the GIL and check for Ctrl-C between
//! chunks, in [`run`] alone.
use std::path::PathBuf;
use std::sync::Arc;

use helitow_core::cable::{straight_line_state, CableSystem, Fluid};
use helitow_core::config::{CoreConfig, MassSplit, TableDirs};
use helitow_core::coupled::{suspension_point, CoupledInput, CoupledParams};
use helitow_core::heli::model::{
    heli_rhs, HeliInput, HeliParams as CoreHeliParams, HELI_CONTROL_NAMES, HELI_STATE_NAMES,
    N_STATES as HELI_N_STATES,
};
use helitow_core::heli::tables::{Airfoil, Table1};
use helitow_core::imex::{imex_batch, imex_run};
use helitow_core::math::V3;
use helitow_core::sim::{self, heli_diagnostics, Batch, Run, Simulate, Sm1, Stepper};
use helitow_core::sm2::{sm2_rhs, Sm2Input, Sm2Params, Sm2System};
use helitow_core::states::{self, Layout};
use helitow_core::winch::{self, embed_state, CoupledWinch, Sm2Winch, WinchCable, WinchLimits};
use helitow_core::PointPath;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Steps between two checks for Ctrl-C (and progress callbacks) for the cheap systems
/// (cable, SM2); the helicopter's are about 50 times dearer.
const CHUNK_TOW: usize = 2000;
const CHUNK_HELI: usize = 500;

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Two<'py> = (Arr1<'py>, Arr1<'py>);
type Three<'py> = (Arr1<'py>, Arr1<'py>, Arr1<'py>);
/// What every `simulate` returns.
type Traj = PyResult<Trajectory>;
type In1<'py> = PyReadonlyArray1<'py, f64>;
type In2<'py> = PyReadonlyArray2<'py, f64>;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn v3(a: &In1, what: &str) -> PyResult<V3> {
    match a.as_slice()? {
        [x, y, z] => Ok(V3::new(*x, *y, *z)),
        s => Err(err(format!("{what} must have 3 entries, got {}", s.len()))),
    }
}

fn rows3(a: &In2, what: &str) -> PyResult<Vec<V3>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(err(format!("{what} must have 3 columns")));
    }
    Ok(a.rows().into_iter().map(|r| V3::new(r[0], r[1], r[2])).collect())
}

fn to_py3(py: Python<'_>, v: V3) -> Arr1<'_> {
    vec![v.x, v.y, v.z].into_pyarray(py)
}

/// The schedule of a run: `n_steps` RK4 steps of `dt` [s] from `t0` [s], the state
/// sampled every `sample_every` steps (0: none).
#[pyclass(frozen, module = "helitow._core")]
struct Steps(sim::Steps);

#[pymethods]
impl Steps {
    #[new]
    #[pyo3(signature = (dt, n_steps, sample_every=0, t0=0.0))]
    fn new(dt: f64, n_steps: usize, sample_every: usize, t0: f64) -> Self {
        Steps(sim::Steps { t0, dt, n_steps, sample_every })
    }
}

/// A suspension-point (or cable-end) path, NED.
#[pyclass(frozen, module = "helitow._core")]
struct Path(PointPath);

#[pymethods]
impl Path {
    /// r(t) = r0 + v (t − t0).
    #[staticmethod]
    #[pyo3(signature = (r0, v, t0=0.0))]
    fn linear(r0: In1, v: In1, t0: f64) -> PyResult<Self> {
        Ok(Path(PointPath::Linear { r0: v3(&r0, "r0")?, v: v3(&v, "v")?, t0 }))
    }

    /// Cubic Hermite through (t [s], r (k × 3) [m], v (k × 3) [m/s]).
    #[staticmethod]
    fn hermite(t: In1, r: In2, v: In2) -> PyResult<Self> {
        let t = t.as_slice()?.to_vec();
        let (r, v) = (rows3(&r, "path r")?, rows3(&v, "path v")?);
        if t.len() < 2 || t.windows(2).any(|w| w[1] <= w[0]) {
            return Err(err("path t must have >= 2 strictly increasing times"));
        }
        if r.len() != t.len() || v.len() != t.len() {
            return Err(err("path r and v must be (len(t), 3)"));
        }
        Ok(Path(PointPath::Hermite { t, r, v }))
    }
}

/// A piecewise-linear function of time through (t [s], values), held constant outside:
/// the sonar's wing incidence θ_w(t) [rad] or the winch's pay-out rate L̇(t) [m/s].
#[pyclass(frozen, module = "helitow._core")]
struct Schedule(winch::Schedule);

#[pymethods]
impl Schedule {
    #[new]
    #[pyo3(signature = (t, values, what="schedule"))]
    fn new(t: In1, values: In1, what: &str) -> PyResult<Self> {
        let (t, v) = (t.as_slice()?.to_vec(), values.as_slice()?.to_vec());
        Ok(Schedule(winch::Schedule::new(t, v, what).map_err(err)?))
    }

    /// A constant value.
    #[staticmethod]
    fn constant(value: f64) -> Self {
        Schedule(winch::Schedule::constant(value))
    }

    /// The value at time t.
    fn __call__(&self, t: f64) -> f64 {
        self.0.eval(t)
    }
}

/// The winch of a run: the configured cable at t0, paid out at `rate` (None: no winch)
/// until the run's end, checked against the configuration's `[winch]` limits.
/// With `resume` = (length [m], active elements) the winch starts from there instead.
fn winch_cable(
    base: helitow_core::CableParams,
    limits: &WinchLimits,
    rate: Option<&Schedule>,
    steps: &sim::Steps,
    resume: Option<(f64, usize)>,
) -> PyResult<WinchCable> {
    let t_end = steps.t0 + steps.n_steps as f64 * steps.dt;
    match (rate, resume) {
        (None, None) => Ok(WinchCable::fixed(base)),
        (Some(r), None) => WinchCable::new(base, limits, r.0.clone(), steps.t0, t_end).map_err(err),
        (r, Some((l, n))) => {
            let r = r.map_or(winch::Schedule::constant(0.0), |s| s.0.clone());
            WinchCable::resumed(base, limits, r, steps.t0, t_end, l, n).map_err(err)
        }
    }
}

/// The (length, active elements) of `length_start` and `n_active`, given together or not
/// at all.
fn resume_of(length_start: Option<f64>, n_active: Option<usize>) -> PyResult<Option<(f64, usize)>> {
    match (length_start, n_active) {
        (None, None) => Ok(None),
        (Some(l), Some(n)) => Ok(Some((l, n))),
        _ => Err(err("length_start and n_active must be given together")),
    }
}

/// `x0` in the winch's layout (`front` states before the cable: 25 for the coupled model):
/// as given when it has that size, or a state of the configured cable with the extra nodes
/// parked at (r0, v0).
fn winch_state(w: &WinchCable, x0: &In1, front: usize, r0: V3, v0: V3) -> PyResult<Vec<f64>> {
    let x = x0.as_slice()?;
    let full = front + w.n_states() + 12;
    let configured = front + 6 * (w.base.n_elements - 1) + 12;
    if x.len() == full {
        return Ok(x.to_vec());
    }
    if x.len() != configured {
        let msg = format!("x0 must have {configured} or, with the winch, {full} entries");
        return Err(err(format!("{msg}, got {}", x.len())));
    }
    let mut out = vec![0.0; full];
    out[..front].copy_from_slice(&x[..front]);
    embed_state(w, &x[front..], &r0, &v0, &mut out[front..]);
    Ok(out)
}

/// The first non-finite state of a run.
#[pyclass(frozen, get_all, module = "helitow._core")]
struct Failure {
    /// Time at the end of the failing step [s].
    t: f64,
    /// The failing step, from 1.
    step: usize,
    /// Index in the full state vector.
    index: usize,
    /// "heli", "cable" or "sonar" (the prefixes of `state_names`).
    block: String,
    /// The state's name in its block.
    state: String,
}

/// What a run produced: sample times `t` [s] (n_s), sampled states `samples` (n_s × n),
/// the system's extra `outputs` at the samples (n_s × k), the state `x_final` at
/// `t_final` (at a failure, the non-finite one), `steps_done`, and `failure`: None or
/// the first non-finite state.
#[pyclass(frozen, get_all, module = "helitow._core")]
struct Trajectory {
    t: Py<PyArray1<f64>>,
    samples: Py<PyArray2<f64>>,
    outputs: Py<PyArray2<f64>>,
    x_final: Py<PyArray1<f64>>,
    t_final: f64,
    steps_done: usize,
    failure: Option<Py<Failure>>,
}

fn trajectory(py: Python<'_>, tr: sim::Trajectory) -> PyResult<Trajectory> {
    let ns = tr.t.len();
    let samples = Array2::from_shape_vec((ns, tr.n_states), tr.samples).map_err(err)?;
    let outputs = Array2::from_shape_vec((ns, tr.n_outputs), tr.outputs).map_err(err)?;
    let failure = tr
        .failure
        .map(|f| {
            let (t, step, index, state) = (f.t, f.step, f.index, f.state);
            let block = f.block.to_string();
            Py::new(py, Failure { t, step, index, block, state })
        })
        .transpose()?;
    Ok(Trajectory {
        t: tr.t.into_pyarray(py).unbind(),
        samples: samples.into_pyarray(py).unbind(),
        outputs: outputs.into_pyarray(py).unbind(),
        x_final: tr.x.into_pyarray(py).unbind(),
        t_final: tr.t_final,
        steps_done: tr.steps_done,
        failure,
    })
}

/// The one loop of the binding: the core's runner in chunks of `chunk` steps with the GIL
/// released, Ctrl-C checked and `callback(t_done, t_total)` called between chunks.
fn drive<S: Simulate + Send, I: Stepper<S> + Send>(
    py: Python<'_>,
    mut r: Run<S, I>,
    chunk: usize,
    callback: Option<&Bound<'_, PyAny>>,
) -> PyResult<Trajectory> {
    while !r.finished() {
        py.detach(|| r.advance(chunk));
        py.check_signals()?;
        if let Some(cb) = callback {
            cb.call1(r.progress())?;
        }
    }
    trajectory(py, r.finish())
}

/// [`drive`] with the core's RK4 runner.
fn run<S: Simulate + Send>(
    py: Python<'_>,
    sys: S,
    x0: &[f64],
    steps: &Steps,
    chunk: usize,
    callback: Option<&Bound<'_, PyAny>>,
) -> PyResult<Trajectory> {
    drive(py, Run::new(sys, x0, steps.0).map_err(err)?, chunk, callback)
}

/// The initial states of a batch: `x0` (1 × n) shared by the `n_runs`, or one row each.
fn batch_rows(x0: &In2, n_runs: usize) -> PyResult<Vec<Vec<f64>>> {
    let rows: Vec<Vec<f64>> = x0.as_array().rows().into_iter().map(|r| r.to_vec()).collect();
    match rows.len() {
        1 => Ok(vec![rows[0].clone(); n_runs]),
        k if k == n_runs => Ok(rows),
        k => Err(err(format!("x0 must have 1 or {n_runs} rows, got {k}"))),
    }
}

/// [`run`] for a batch: every run advanced `chunk` steps at a time, in parallel with the GIL
/// released, Ctrl-C checked between chunks. `make` builds the batch from the initial states.
fn run_batch<S: Simulate + Send, I: Stepper<S> + Send>(
    py: Python<'_>,
    n_runs: usize,
    x0: In2,
    make: impl FnOnce(&[&[f64]]) -> Result<Batch<S, I>, String>,
) -> PyResult<Vec<Trajectory>> {
    let rows = batch_rows(&x0, n_runs)?;
    let x0s: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
    let mut b = make(&x0s).map_err(err)?;
    while !b.finished() {
        py.detach(|| b.advance(CHUNK_TOW));
        py.check_signals()?;
    }
    b.finish().into_iter().map(|tr| trajectory(py, tr)).collect()
}

/// SM2's integrator by name: false for "rk4", true for "imex".
fn imex_integrator(integrator: &str) -> PyResult<bool> {
    match integrator {
        "rk4" => Ok(false),
        "imex" => Ok(true),
        o => Err(err(format!("integrator must be 'rk4' or 'imex', got {o:?}"))),
    }
}

/// Rayon's worker count for `threads` (0: the global pool, `RAYON_NUM_THREADS` or the
/// number of cores).
#[pyfunction]
#[pyo3(signature = (threads=0))]
fn parallel_threads(threads: usize) -> usize {
    sim::pool_threads(threads)
}

fn config(json: &str) -> PyResult<CoreConfig> {
    CoreConfig::from_json(json).map_err(err)
}

/// The steady inputs of SM2: water current and wind NED [m/s], wing incidence θ_w [rad].
#[pyclass(frozen, module = "helitow._core")]
struct Sm2Inputs {
    fluid: Fluid,
    theta_w: f64,
}

#[pymethods]
impl Sm2Inputs {
    #[new]
    fn new(current: In1, wind: In1, theta_w: f64) -> PyResult<Self> {
        let fluid = Fluid { current: v3(&current, "current")?, wind: v3(&wind, "wind")? };
        Ok(Sm2Inputs { fluid, theta_w })
    }
}

/// The ends of a cable alone: paths of the top and bottom ends, the water current NED
/// [m/s] (no wind).
#[pyclass(frozen, module = "helitow._core")]
struct CableEnds {
    top: PointPath,
    bottom: PointPath,
    fluid: Fluid,
}

#[pymethods]
impl CableEnds {
    #[new]
    fn new(top: PyRef<'_, Path>, bottom: PyRef<'_, Path>, current: In1) -> PyResult<Self> {
        let fluid = Fluid { current: v3(&current, "current")?, wind: V3::zeros() };
        Ok(CableEnds { top: top.0.clone(), bottom: bottom.0.clone(), fluid })
    }
}

/// The cable + sonar sub-model (SM2).
#[pyclass(frozen, module = "helitow._core")]
struct Sm2Model {
    params: Sm2Params,
    winch: WinchLimits,
}

#[pymethods]
impl Sm2Model {
    /// From the JSON of the core schema (`Config.core_json()`).
    #[new]
    fn new(config_json: &str) -> PyResult<Self> {
        let c = config(config_json)?;
        Ok(Sm2Model { params: c.sm2_params().map_err(err)?, winch: c.winch.limits() })
    }

    /// Elements allocated with a winch, N_max (from `winch.max_length`): a winch run's
    /// state has 6(N_max − 1) + 12 entries, the inactive nodes parked at the suspension
    /// point.
    #[getter]
    fn winch_elements(&self) -> usize {
        WinchCable::n_max_for(&self.params.cable, self.winch.max_length)
    }

    /// A stable RK4 step [s] with a winch at normal fluid speed `speed` [m/s]: the fixed
    /// cable's times `helitow_core::winch::STEP_FACTOR` (a short top element).
    fn winch_stable_step(&self, speed: f64) -> f64 {
        self.stable_step(speed) * winch::STEP_FACTOR
    }

    /// Number of SM2 states, 6(N−1) + 12.
    #[getter]
    fn n_states(&self) -> usize {
        self.params.n_states()
    }

    /// A safe RK4 step [s] at normal fluid speed `speed` [m/s] (taut, slack and drag
    /// limits; see `CableParams::stable_step_at`).
    fn stable_step(&self, speed: f64) -> f64 {
        let p = &self.params;
        p.cable.stable_step_at(p.env.rho_water, speed)
    }

    /// Right-hand side at state `x` and the 13 inputs `u` (`sm2_input_names()`): returns
    /// (ẋ, force on the suspension point NED [N], force on the sonar joint NED [N]).
    fn rhs<'py>(&self, py: Python<'py>, x: In1, u: In1) -> PyResult<Three<'py>> {
        let (x, u) = (x.as_slice()?, u.as_slice()?);
        if x.len() != self.params.n_states() || u.len() != states::SM2_INPUT_NAMES.len() {
            return Err(err("SM2 rhs: x must have n_states entries and u 13"));
        }
        let mut dx = vec![0.0; x.len()];
        let out = sm2_rhs(x, &Sm2Input::from_slice(u), &self.params, &mut dx);
        let (t, b) = (out.cable.top, out.cable.bottom);
        Ok((dx.into_pyarray(py), to_py3(py, t), to_py3(py, b)))
    }

    /// Forward simulation with the suspension point on `path`. Outputs (n_s × 6): the
    /// force on the suspension point NED [N], its position NED [m].
    ///
    /// With `length_rate` (the winch's pay-out rate L̇(t) [m/s], checked against
    /// `[winch]`) or `theta_w` (the wing incidence θ_w(t) [rad], replacing the inputs'), the
    /// state has the winch's 6(N_max − 1) + 12 entries (`x0` may be a state of the
    /// configured cable: the extra nodes are parked at the suspension point; without a
    /// winch N_max = N) and 4 more outputs follow: the unstretched cable length [m], the
    /// active elements, θ_w [rad], L̇ [m/s]. `integrator`: "rk4" (classical RK4) or "imex"
    /// (ARS(2,3,2), the cable's axial spring–damper and water drag linearly implicit:
    /// `helitow_core::imex`; not with a winch).
    ///
    /// With `length_start` [m] and `n_active` (a previous winch run's last length and active
    /// elements, its outputs) the winch resumes from there instead of the configured cable.
    #[pyo3(signature = (x0, steps, path, inputs, callback=None, integrator="rk4", *,
                        length_rate=None, theta_w=None, length_start=None, n_active=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &self,
        py: Python<'_>,
        x0: In1,
        steps: PyRef<'_, Steps>,
        path: PyRef<'_, Path>,
        inputs: PyRef<'_, Sm2Inputs>,
        callback: Option<&Bound<'_, PyAny>>,
        integrator: &str,
        length_rate: Option<PyRef<'_, Schedule>>,
        theta_w: Option<PyRef<'_, Schedule>>,
        length_start: Option<f64>,
        n_active: Option<usize>,
    ) -> PyResult<Trajectory> {
        let resume = resume_of(length_start, n_active)?;
        let imex = imex_integrator(integrator)?;
        let (params, path, fluid) = (self.params.clone(), path.0.clone(), inputs.fluid);
        if length_rate.is_none() && theta_w.is_none() && resume.is_none() {
            let theta_w = inputs.theta_w;
            let sys = Sm2System { params, path, fluid, theta_w, last: Default::default() };
            if imex {
                let r = imex_run(sys, x0.as_slice()?, steps.0).map_err(err)?;
                return drive(py, r, CHUNK_TOW, callback);
            }
            return run(py, sys, x0.as_slice()?, &steps, CHUNK_TOW, callback);
        }
        if imex {
            return Err(err("integrator 'imex' is for the fixed-length cable (no winch)"));
        }
        let winch =
            winch_cable(params.cable, &self.winch, length_rate.as_deref(), &steps.0, resume)?;
        let theta_w = theta_w.map_or(winch::Schedule::constant(inputs.theta_w), |s| s.0.clone());
        let (r0, v0) = path.eval(steps.0.t0);
        let x = winch_state(&winch, &x0, 0, r0, v0)?;
        let sys = Sm2Winch { params, path, fluid, theta_w, winch, last: Default::default() };
        run(py, sys, &x, &steps, CHUNK_TOW, callback)
    }

    /// One forward simulation per path, all over the same schedule, in parallel (rayon) with
    /// the GIL released: `x0` is (1 × n), shared, or (len(paths) × n). Each trajectory is
    /// bit-identical to `simulate` with the same arguments. `threads`: 0 for rayon's global
    /// pool (`RAYON_NUM_THREADS`, else the cores), else a pool of that many workers.
    /// `integrator`: as in `simulate`.
    /// `start_steps` (one per path): run i continues from step start_steps[i], `x0`'s row
    /// being the state after it (`Run::start_at`: its samples begin with the next).
    #[pyo3(signature = (x0, steps, paths, inputs, threads=0, integrator="rk4", start_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate_batch(
        &self,
        py: Python<'_>,
        x0: In2,
        steps: PyRef<'_, Steps>,
        paths: Vec<PyRef<'_, Path>>,
        inputs: PyRef<'_, Sm2Inputs>,
        threads: usize,
        integrator: &str,
        start_steps: Option<Vec<usize>>,
    ) -> PyResult<Vec<Trajectory>> {
        let imex = imex_integrator(integrator)?;
        let systems = paths
            .iter()
            .map(|p| Sm2System {
                params: self.params.clone(),
                path: p.0.clone(),
                fluid: inputs.fluid,
                theta_w: inputs.theta_w,
                last: Default::default(),
            })
            .collect::<Vec<_>>();
        let (n, st) = (systems.len(), steps.0);
        let starts = start_steps.unwrap_or_else(|| vec![0; n]);
        if imex {
            return run_batch(py, n, x0, |x0s| {
                let mut b = imex_batch(systems, x0s, st, threads)?;
                b.start_at(&starts).map(|_| b)
            });
        }
        run_batch(py, n, x0, |x0s| {
            let mut b = Batch::new(systems, x0s, st, threads)?;
            b.start_at(&starts).map(|_| b)
        })
    }

    /// The cable alone (N − 1 inner nodes, 6(N−1) states) with its ends prescribed, like
    /// MoorDyn's coupled points: for tests and the peer cross-check. Outputs (n_s × 6):
    /// the force of the cable on its top end and on its bottom end, NED [N].
    fn simulate_cable(&self, x0: In1, steps: PyRef<Steps>, ends: PyRef<CableEnds>) -> Traj {
        let (top, bottom) = (ends.top.clone(), ends.bottom.clone());
        let (params, env, fluid) = (self.params.cable, self.params.env, ends.fluid);
        let sys = CableSystem { params, env, fluid, top, bottom, last: Default::default() };
        run(steps.py(), sys, x0.as_slice()?, &steps, CHUNK_TOW, None)
    }

    /// A straight-line cable state from r0 to rn with every node moving at v (NED), for
    /// initial guesses: the 6(N−1) cable states.
    fn straight_cable<'py>(
        &self,
        py: Python<'py>,
        r0: In1,
        rn: In1,
        v: In1,
    ) -> PyResult<Arr1<'py>> {
        let c = &self.params.cable;
        let mut out = vec![0.0; c.n_states()];
        let (r0, rn, v) = (v3(&r0, "r0")?, v3(&rn, "rn")?, v3(&v, "v")?);
        straight_line_state(c, &r0, &rn, &v, &mut out);
        Ok(out.into_pyarray(py))
    }
}

/// The UH-60A parameters of a configuration, built once (the tables read once): the
/// derived quantities of `helitow_core::config` (fuselage mass and CG, the suspension
/// point about it, the inertia tensor).
#[pyclass(frozen, module = "helitow._core")]
struct HeliParams {
    params: Arc<CoreHeliParams<Airfoil>>,
    split: MassSplit,
    twist: Table1,
}

#[pymethods]
impl HeliParams {
    /// From the JSON of the core schema; relative table names are looked up in
    /// `table_dirs`, in order.
    #[new]
    fn new(config_json: &str, table_dirs: Vec<PathBuf>) -> PyResult<Self> {
        let u = config(config_json)?.uh60(&TableDirs(table_dirs)).map_err(err)?;
        let (split, twist) = (u.split, u.twist);
        Ok(HeliParams { params: Arc::new(u.params), split, twist })
    }

    /// Mass of the non-rotating part [kg]: the aircraft less the blades.
    #[getter]
    fn fuselage_mass(&self) -> f64 {
        self.split.fuselage_mass
    }

    /// CG of the non-rotating part (FS, WL, BL) [in]: the body origin.
    #[getter]
    fn fuselage_cg_station(&self) -> (f64, f64, f64) {
        let [a, b, c] = self.split.fuselage_cg_station;
        (a, b, c)
    }

    /// Suspension point r_JB, body axes from the fuselage CG [m].
    #[getter]
    fn suspension_point<'py>(&self, py: Python<'py>) -> Arr1<'py> {
        to_py3(py, self.params.suspension_point)
    }

    /// Main-rotor built-in twist [rad] relative to the root at r/R = `rbar`.
    fn twist(&self, rbar: f64) -> f64 {
        self.twist.eval(0, rbar).to_radians()
    }
}

/// The inputs of SM1: controls θ0 (root), A1s, B1s, θ0TR [rad], wind NED [m/s], external
/// force at the suspension point NED [N]; `frozen_body` holds the fuselage still.
#[pyclass(frozen, module = "helitow._core")]
struct HeliInputs(HeliInput);

fn controls(u: &In1) -> PyResult<[f64; 4]> {
    u.as_slice()?.try_into().map_err(|_| err("controls must have 4 entries"))
}

#[pymethods]
impl HeliInputs {
    #[new]
    #[pyo3(signature = (controls, wind, ext_force, frozen_body=false))]
    fn new(controls: In1, wind: In1, ext_force: In1, frozen_body: bool) -> PyResult<Self> {
        Ok(HeliInputs(HeliInput {
            controls: self::controls(&controls)?,
            wind: v3(&wind, "wind")?,
            ext_force: v3(&ext_force, "ext_force")?,
            frozen_body,
        }))
    }
}

/// The UH-60A model (SM1), 25 states and 4 controls.
#[pyclass(frozen, module = "helitow._core")]
struct HeliModel {
    params: Arc<CoreHeliParams<Airfoil>>,
}

#[pymethods]
impl HeliModel {
    #[new]
    fn new(params: PyRef<'_, HeliParams>) -> Self {
        HeliModel { params: params.params.clone() }
    }

    /// Right-hand side: returns (ẋ (25), diagnostics (9): main- and tail-rotor shaft power
    /// [W], C_T, fuselage accelerations u̇ v̇ ẇ ṗ q̇ ṙ).
    fn rhs<'py>(&self, py: Python<'py>, x: In1, inputs: PyRef<HeliInputs>) -> PyResult<Two<'py>> {
        let x = x.as_slice()?;
        if x.len() != HELI_N_STATES {
            return Err(err("helicopter state must have 25 entries"));
        }
        let mut dx = vec![0.0; HELI_N_STATES];
        let out = heli_rhs(x, &inputs.0, &self.params, &mut dx);
        let diag = heli_diagnostics(&out).to_vec();
        Ok((dx.into_pyarray(py), diag.into_pyarray(py)))
    }

    /// Integrate with constant inputs. Outputs (n_s × 9): the diagnostics of `rhs` at the
    /// sampled states.
    fn simulate(&self, x0: In1, steps: PyRef<Steps>, inputs: PyRef<HeliInputs>) -> Traj {
        let sys = Sm1 { params: &self.params, input: inputs.0 };
        run(steps.py(), sys, x0.as_slice()?, &steps, CHUNK_HELI, None)
    }
}

/// The inputs of the coupled model: controls [rad], gusts (k × 3) NED [m/s] at the
/// helicopter (one per step, or one row for all), current and wind NED [m/s], θ_w [rad].
#[pyclass(frozen, module = "helitow._core")]
struct CoupledInputs {
    input: CoupledInput,
    gusts: Vec<V3>,
}

#[pymethods]
impl CoupledInputs {
    #[new]
    fn new(controls: In1, gusts: In2, current: In1, wind: In1, theta_w: f64) -> PyResult<Self> {
        let gusts = rows3(&gusts, "gusts")?;
        let input = CoupledInput {
            controls: self::controls(&controls)?,
            gust: gusts.first().copied().ok_or_else(|| err("gusts is empty"))?,
            fluid: Fluid { current: v3(&current, "current")?, wind: v3(&wind, "wind")? },
            theta_w,
        };
        Ok(CoupledInputs { input, gusts })
    }
}

/// The fully coupled helicopter + cable + sonar model, 25 + 6(N−1) + 12 states.
#[pyclass(frozen, module = "helitow._core")]
struct CoupledModel {
    params: CoupledParams<Airfoil>,
    winch: WinchLimits,
}

#[pymethods]
impl CoupledModel {
    /// From the helicopter's parameters and the JSON of the core schema (cable, sonar,
    /// winch).
    #[new]
    fn new(heli: PyRef<'_, HeliParams>, config_json: &str) -> PyResult<Self> {
        let c = config(config_json)?;
        let params = CoupledParams { heli: heli.params.clone(), sm2: c.sm2_params().map_err(err)? };
        Ok(CoupledModel { params, winch: c.winch.limits() })
    }

    /// Elements allocated with a winch, N_max (see `Sm2Model.winch_elements`).
    #[getter]
    fn winch_elements(&self) -> usize {
        WinchCable::n_max_for(&self.params.sm2.cable, self.winch.max_length)
    }

    /// Stable RK4 step bound of the cable with a winch [s] at normal speed `speed` [m/s]
    /// (the fixed cable's times `helitow_core::winch::STEP_FACTOR`).
    fn winch_stable_step(&self, speed: f64) -> f64 {
        self.params.cable_stable_step(speed) * winch::STEP_FACTOR
    }

    /// Number of states, 25 + 6(N−1) + 12.
    #[getter]
    fn n_states(&self) -> usize {
        self.params.n_states()
    }

    /// Stable RK4 step bound of the cable [s] at normal speed `speed` [m/s].
    fn cable_stable_step(&self, speed: f64) -> f64 {
        self.params.cable_stable_step(speed)
    }

    /// Suspension point position and velocity (NED) of a helicopter state.
    fn suspension_point<'py>(&self, py: Python<'py>, xh: In1) -> PyResult<Two<'py>> {
        let xh = xh.as_slice()?;
        if xh.len() < HELI_N_STATES {
            return Err(err("need the 25 helicopter states"));
        }
        let (r, v) = suspension_point(xh, &self.params.heli);
        Ok((to_py3(py, r), to_py3(py, v)))
    }

    /// Integrate with constant controls and the gusts of `inputs`, one per step. Outputs
    /// (n_s × 8): the cable force on the helicopter NED [N], the suspension point NED [m],
    /// main- and tail-rotor power [W]. With `length_rate` or `theta_w` (schedules, as in
    /// `Sm2Model.simulate`), the state has 25 + 6(N_max − 1) + 12 entries and the 4 winch
    /// outputs follow.
    /// `length_start` and `n_active`: resume a winch run (as in `Sm2Model.simulate`).
    #[pyo3(signature = (x0, steps, inputs, *, length_rate=None, theta_w=None, length_start=None,
                        n_active=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &self,
        x0: In1,
        steps: PyRef<Steps>,
        inputs: PyRef<CoupledInputs>,
        length_rate: Option<PyRef<'_, Schedule>>,
        theta_w: Option<PyRef<'_, Schedule>>,
        length_start: Option<f64>,
        n_active: Option<usize>,
    ) -> Traj {
        let resume = resume_of(length_start, n_active)?;
        let g = inputs.gusts.len();
        if g != 1 && g != steps.0.n_steps {
            return Err(err("gusts must be (1, 3) or (n_steps, 3)"));
        }
        let (params, input, gusts) = (&self.params, inputs.input, inputs.gusts.clone());
        if length_rate.is_none() && theta_w.is_none() && resume.is_none() {
            let sys = sim::Coupled { params, input, gusts };
            return run(steps.py(), sys, x0.as_slice()?, &steps, CHUNK_HELI, None);
        }
        let cable = params.sm2.cable;
        let winch = winch_cable(cable, &self.winch, length_rate.as_deref(), &steps.0, resume)?;
        let theta_w = theta_w.map_or(winch::Schedule::constant(input.theta_w), |s| s.0.clone());
        let xh = x0.as_slice()?;
        if xh.len() < HELI_N_STATES {
            return Err(err("x0 must hold the 25 helicopter states first"));
        }
        let (r0, v0) = suspension_point(&xh[..HELI_N_STATES], &params.heli);
        let x = winch_state(&winch, &x0, HELI_N_STATES, r0, v0)?;
        let sys = CoupledWinch { params, input, gusts, theta_w, winch };
        run(steps.py(), sys, &x, &steps, CHUNK_HELI, None)
    }
}

fn layout(system: &str, n_elements: usize) -> PyResult<Layout> {
    match system {
        "sm2" => Ok(Layout::sm2(n_elements)),
        "cable" => Ok(Layout::cable(n_elements)),
        "heli" => Ok(Layout::heli()),
        "coupled" => Ok(Layout::coupled(n_elements)),
        other => Err(err(format!("system '{other}' is not sm2, cable, heli or coupled"))),
    }
}

/// The ordered blocks (name, start, length) of a system's state vector ("sm2", "cable",
/// "heli" or "coupled"; N cable elements).
#[pyfunction]
#[pyo3(signature = (system, n_elements=0))]
fn state_layout(system: &str, n_elements: usize) -> PyResult<Vec<(&'static str, usize, usize)>> {
    let l = layout(system, n_elements)?;
    Ok(l.blocks.iter().map(|b| (b.name, b.start, b.len)).collect())
}

/// Every state of a system as "block.name", in order.
#[pyfunction]
#[pyo3(signature = (system, n_elements=0))]
fn state_names(system: &str, n_elements: usize) -> PyResult<Vec<String>> {
    Ok(layout(system, n_elements)?.state_names())
}

/// The core's schema re-serialised from the structs `config_json` deserialises into
/// (every field that reaches Rust, and only those).
#[pyfunction]
fn schema_roundtrip(config_json: &str) -> PyResult<String> {
    Ok(config(config_json)?.to_json())
}

/// Names of the 25 helicopter states, in order.
#[pyfunction]
fn heli_state_names() -> Vec<&'static str> {
    HELI_STATE_NAMES.to_vec()
}

/// Names of the 4 helicopter controls, in order.
#[pyfunction]
fn heli_control_names() -> Vec<&'static str> {
    HELI_CONTROL_NAMES.to_vec()
}

/// Names of the 12 sonar states, in order.
#[pyfunction]
fn sonar_state_names() -> Vec<&'static str> {
    states::SONAR_STATE_NAMES.to_vec()
}

/// Names of the 6(N−1) cable states for N elements, in order.
#[pyfunction]
fn cable_state_names(n_elements: usize) -> Vec<String> {
    states::cable_state_names(n_elements)
}

/// Names of the 13 SM2 inputs, in order.
#[pyfunction]
fn sm2_input_names() -> Vec<&'static str> {
    states::SM2_INPUT_NAMES.to_vec()
}

/// The extension module: every class and function above, and the build facts.
#[pymodule]
mod _core {
    #[pymodule_export]
    use super::{
        cable_state_names, heli_control_names, heli_state_names, parallel_threads,
        schema_roundtrip, sm2_input_names, sonar_state_names, state_layout, state_names, CableEnds,
        CoupledInputs, CoupledModel, Failure, HeliInputs, HeliModel, HeliParams, Path, Schedule,
        Sm2Inputs, Sm2Model, Steps, Trajectory,
    };
    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        let profile = if cfg!(debug_assertions) { "debug" } else { "release" };
        m.add("build_profile", profile)?;
        m.add("N_BLADES", helitow_core::heli::model::N_BLADES)
    }
}
