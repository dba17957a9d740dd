//! A cable of varying length (a winch at the suspension point) and time-varying inputs
//! (the pay-out rate, the sonar's wing incidence) for SM2 and the coupled model.
//!
//! **Discretisation.** The configured cable (L0, N0) fixes the element rest length
//! ℓ0 = L0/N0 and the seed's lumped inner-node mass μ = m′L0/(N0 − 1) (volume likewise).
//! Paying out or hauling in changes the unstretched length L(t) = L0 + ∫ L̇ dt at the top:
//! the top element (suspension point to node 1) has the rest length
//! ℓ_t = L − (n − 1) ℓ0, the n − 1 others keep ℓ0. Node 1 carries the mass μ ℓ_t/ℓ0, the
//! others μ: the discretised cable has the linear density μ/ℓ0 = m′N0/(N0 − 1) of the
//! seed's lumping (the two end half-elements' mass shared by the inner nodes), so that at
//! L = L0 it is the seed's cable bit for bit.
//!
//! **Nodes added and removed at the top.** When ℓ_t > 1.5 ℓ0 (paying out) a node is
//! inserted on the top element at the rest distance ℓ0 from node 1 (both parts keep the old
//! strain: tension and elastic energy unchanged); it moves with node 1's velocity and takes
//! the mass μ(ℓ_t − ℓ0)/ℓ0 from node 1 (which keeps μ): mass, momentum and kinetic energy
//! are conserved; the potential energy changes by the weight of the mass moved up the
//! element. When ℓ_t < 0.45 ℓ0 (hauling in) node 1 is merged into node 2 with its mass and
//! momentum: an inelastic merge that loses ½ m₁m₂/(m₁+m₂) |v₁ − v₂|² of kinetic energy.
//! The band between 0.45 and 1.5 gives a hysteresis, so a reversal right after a split does
//! not merge at once. Node changes happen between RK4 steps (`Simulate::after_step`).
//!
//! **Momentum flux.** Paid-out cable enters node 1 with the suspension point's velocity v0:
//! m₁ a₁ = F₁ + ṁ₁ (v0 − v₁) for ṁ₁ = μ L̇/ℓ0 > 0, i.e. a₁ += (L̇/ℓ_t)(v0 − v₁). Hauled-in
//! cable leaves node 1 with its own velocity (no force). The total momentum then obeys
//! dP/dt = ΣF_ext + ṁ v_in, v_in = v0 when paying out, v₁ when hauling in.
//!
//! **Fixed state size.** The state holds N_max − 1 inner nodes (N_max from the winch's
//! maximum length); the n − 1 active ones are the last, next to the sonar, and the others
//! are parked at the suspension point (reset to its position and velocity after every step).
use crate::cable::{cable_rhs_lumped, CableEnds, CableLoads, CableParams, Env, Fluid, Lumping};
use crate::coupled::{suspension_point, CoupledInput, CoupledOut, CoupledParams};
use crate::heli::main_rotor::SectionAero;
use crate::heli::model::{heli_rhs, HeliInput, N_STATES as NH};
use crate::math::{put3, v3, V3};
use crate::path::PointPath;
use crate::rk4::OdeSystem;
use crate::sim::Simulate;
use crate::sm2::{sm2_rhs_with, Sm2Input, Sm2Out, Sm2Params};
use crate::states::Layout;

mod resume;

/// A node is inserted when the top element's rest length exceeds this many ℓ0.
pub const SPLIT_ABOVE: f64 = 1.5;
/// Node 1 is merged into node 2 when the top element's rest length falls below this.
pub const MERGE_BELOW: f64 = 0.45;
/// Factor on the fixed cable's stable RK4 step while the winch can move: node 1 with a top
/// element of 0.45 ℓ0 has 0.45 μ and stiffness and damping EA/ℓ_t, C/ℓ_t on one side; its
/// damping eigenvalue is (1/0.45 + 1)/0.45/4 = 1.79 times the uniform cable's highest, its
/// drag one (0.45/2 + 1/2)/0.45 = 1.61 times, its stiffness one √1.79 = 1.34 times.
pub const STEP_FACTOR: f64 = 0.55;

/// A piecewise-linear function of time through (t_k, v_k), held constant outside.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    t: Vec<f64>,
    v: Vec<f64>,
    /// ∫ from t_0 to t_k.
    cum: Vec<f64>,
}

impl Schedule {
    /// A constant value.
    pub fn constant(v: f64) -> Self {
        Schedule {
            t: vec![0.0],
            v: vec![v],
            cum: vec![0.0],
        }
    }

    /// Through (t_k, v_k): at least one knot, times strictly increasing, all finite.
    pub fn new(t: Vec<f64>, v: Vec<f64>, what: &str) -> Result<Self, String> {
        if t.is_empty() || t.len() != v.len() {
            return Err(format!(
                "{what}: needs as many values as times, at least one (got {} times, {} values)",
                t.len(),
                v.len()
            ));
        }
        if t.iter().chain(&v).any(|x| !x.is_finite()) {
            return Err(format!("{what}: times and values must be finite"));
        }
        if t.windows(2).any(|w| w[1] <= w[0]) {
            return Err(format!("{what}: times must be strictly increasing"));
        }
        let mut cum = vec![0.0; t.len()];
        for k in 1..t.len() {
            cum[k] = cum[k - 1] + 0.5 * (v[k - 1] + v[k]) * (t[k] - t[k - 1]);
        }
        Ok(Schedule { t, v, cum })
    }

    /// The knots (t_k, v_k).
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.t, &self.v)
    }

    /// Index k of the piece [t_k, t_k+1) holding t, for t_0 ≤ t < t_last.
    fn piece(&self, t: f64) -> usize {
        self.t.partition_point(|&tk| tk <= t) - 1
    }

    /// Slope of piece k.
    fn slope_of(&self, k: usize) -> f64 {
        (self.v[k + 1] - self.v[k]) / (self.t[k + 1] - self.t[k])
    }

    /// v(t).
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        let n = self.t.len();
        if t <= self.t[0] {
            return self.v[0];
        }
        if t >= self.t[n - 1] {
            return self.v[n - 1];
        }
        let k = self.piece(t);
        self.v[k] + self.slope_of(k) * (t - self.t[k])
    }

    /// ∫ from t_0 to t of v (negative before t_0).
    #[inline]
    pub fn antiderivative(&self, t: f64) -> f64 {
        let n = self.t.len();
        if t <= self.t[0] {
            return self.v[0] * (t - self.t[0]);
        }
        if t >= self.t[n - 1] {
            return self.cum[n - 1] + self.v[n - 1] * (t - self.t[n - 1]);
        }
        let k = self.piece(t);
        let h = t - self.t[k];
        self.cum[k] + h * (self.v[k] + 0.5 * self.slope_of(k) * h)
    }

    /// Largest |slope| of a piece.
    pub fn max_abs_slope(&self) -> f64 {
        (0..self.t.len() - 1)
            .map(|k| self.slope_of(k).abs())
            .fold(0.0, f64::max)
    }

    /// The times in (a, b) where v changes sign inside a piece, plus the knots in (a, b):
    /// with a and b, where ∫v can be extreme.
    fn critical_times(&self, a: f64, b: f64) -> Vec<f64> {
        let mut out: Vec<f64> = self.t.iter().copied().filter(|&t| t > a && t < b).collect();
        for k in 0..self.t.len() - 1 {
            let (v0, v1) = (self.v[k], self.v[k + 1]);
            if v0 * v1 < 0.0 {
                let tz = self.t[k] + v0 / (v0 - v1) * (self.t[k + 1] - self.t[k]);
                if tz > a && tz < b {
                    out.push(tz);
                }
            }
        }
        out
    }
}

/// The winch's limits (`[winch]` of the configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinchLimits {
    /// Largest pay-out or haul-in rate [m/s].
    pub max_rate: f64,
    /// Largest rate of change of the rate [m/s²].
    pub max_acceleration: f64,
    /// Shortest and longest unstretched cable [m].
    pub min_length: f64,
    pub max_length: f64,
}

/// A cable whose unstretched length changes at the top (see the module's text).
#[derive(Debug, Clone)]
pub struct WinchCable {
    /// The configured cable (L0, N0): the start, ℓ0 and the lumping.
    pub base: CableParams,
    lumping: Lumping,
    /// Inner nodes allocated: N_max − 1.
    pub n_max: usize,
    /// Active elements n (2 ≤ n ≤ N_max).
    pub n_active: usize,
    /// Pay-out rate L̇(t) [m/s] (> 0 pays out).
    pub rate: Schedule,
    /// ∫ L̇ up to the start.
    f_start: f64,
    /// Nodes inserted and removed so far.
    pub splits: usize,
    pub merges: usize,
}

impl WinchCable {
    /// No winch: the configured cable, N_max = N0, L̇ = 0 (the seed's cable bit for bit).
    pub fn fixed(base: CableParams) -> Self {
        WinchCable {
            lumping: base.lumping(),
            n_max: base.n_elements,
            n_active: base.n_elements,
            rate: Schedule::constant(0.0),
            f_start: 0.0,
            splits: 0,
            merges: 0,
            base,
        }
    }

    /// Elements allocated for a cable up to `max_length`: with ℓ_t ≥ 0.45 ℓ0,
    /// n ≤ ⌊(L_max − 0.45 ℓ0)/ℓ0⌋ + 1.
    pub fn n_max_for(base: &CableParams, max_length: f64) -> usize {
        let l0 = base.l0();
        let n = ((max_length - MERGE_BELOW * l0) / l0).floor() + 1.0;
        (n.max(0.0) as usize).max(base.n_elements)
    }

    /// The configured cable at L0 at `t_start`, paid out at `rate` until `t_end`: an error
    /// naming the limit when the rate, its rate of change or the length leaves `limits`.
    pub fn new(
        base: CableParams,
        limits: &WinchLimits,
        rate: Schedule,
        t_start: f64,
        t_end: f64,
    ) -> Result<Self, String> {
        let (t, v) = rate.knots();
        if let Some(k) = (0..t.len()).find(|&k| v[k].abs() > limits.max_rate) {
            return Err(format!(
                "pay-out rate {} m/s at t = {} s exceeds winch.max_rate = {} m/s",
                v[k], t[k], limits.max_rate
            ));
        }
        let acc = rate.max_abs_slope();
        if acc > limits.max_acceleration {
            return Err(format!(
                "pay-out acceleration {acc} m/s^2 exceeds winch.max_acceleration = {} m/s^2",
                limits.max_acceleration
            ));
        }
        let mut w = WinchCable::fixed(base);
        w.n_max = Self::n_max_for(&base, limits.max_length);
        w.f_start = rate.antiderivative(t_start);
        w.rate = rate;
        let floor = (1.0 + MERGE_BELOW) * base.l0();
        let mut times = w.rate.critical_times(t_start, t_end);
        times.extend([t_start, t_end.max(t_start)]);
        for tc in times {
            let l = w.length(tc);
            let bad = if l < limits.min_length {
                Some(format!("winch.min_length = {} m", limits.min_length))
            } else if l > limits.max_length {
                Some(format!("winch.max_length = {} m", limits.max_length))
            } else if l < floor {
                Some(format!("1.45 l0 = {floor} m (two elements at least)"))
            } else {
                None
            };
            if let Some(b) = bad {
                return Err(format!(
                    "the cable length {l:.3} m at t = {tc} s is outside the winch's range: {b}"
                ));
            }
        }
        Ok(w)
    }

    /// Number of cable states, 6(N_max − 1).
    pub fn n_states(&self) -> usize {
        6 * (self.n_max - 1)
    }

    /// Unstretched length paid out since the start [m].
    #[inline]
    pub fn paid_out(&self, t: f64) -> f64 {
        self.rate.antiderivative(t) - self.f_start
    }

    /// Unstretched length L(t) [m].
    pub fn length(&self, t: f64) -> f64 {
        self.base.length + self.paid_out(t)
    }

    /// Rest length of the top element ℓ_t = ℓ0 + (L − L0) − (n − N0) ℓ0 [m] (ℓ0 exactly at
    /// the start).
    #[inline]
    pub fn top_rest_length(&self, t: f64) -> f64 {
        let l0 = self.lumping.l0;
        let k = self.n_active as f64 - self.base.n_elements as f64;
        l0 + (self.paid_out(t) - k * l0)
    }

    /// The lumping at time t: node 1 has μ ℓ_t/ℓ0.
    pub fn lumping(&self, t: f64) -> Lumping {
        let lp = self.lumping;
        let lt = self.top_rest_length(t);
        let f = lt / lp.l0;
        let mut out = lp;
        out.top.rest_length = lt;
        out.top.rest_rate = self.rate.eval(t);
        out.top.node_mass = lp.node_mass * f;
        out.top.node_volume = lp.node_volume * f;
        out
    }

    /// Offset of node 1 (the first active node) in the cable block.
    #[inline]
    pub fn offset(&self) -> usize {
        6 * (self.n_max - self.n_active)
    }

    /// The active cable's parameters (n elements).
    pub fn active_params(&self) -> CableParams {
        CableParams {
            n_elements: self.n_active,
            ..self.base
        }
    }

    /// A stable RK4 step [s] at normal fluid speed `v` [m/s] (see [`STEP_FACTOR`]).
    pub fn stable_step_at(&self, rho_water: f64, v: f64) -> f64 {
        let s = self.base.stable_step_at(rho_water, v);
        if self.n_max > self.base.n_elements || self.rate != Schedule::constant(0.0) {
            s * STEP_FACTOR
        } else {
            s
        }
    }

    /// Cable right-hand side: `xc`, `dxc` the 6(N_max − 1) states. Parked nodes keep their
    /// velocity; node 1 receives the momentum flux of the paid-out cable. No allocation.
    pub fn rhs(
        &self,
        t: f64,
        xc: &[f64],
        ends: &CableEnds,
        fluid: &Fluid,
        env: &Env,
        dxc: &mut [f64],
    ) -> CableLoads {
        let off = self.offset();
        let (xp, xa) = xc.split_at(off);
        let (dxp, dxa) = dxc.split_at_mut(off);
        for b in (0..off).step_by(6) {
            dxp[b..b + 3].fill(0.0);
            dxp[b + 3..b + 6].copy_from_slice(&xp[b..b + 3]);
        }
        let lp = self.lumping(t);
        let loads = cable_rhs_lumped(xa, ends, fluid, &self.active_params(), env, &lp, dxa);
        let rate = lp.top.rest_rate;
        if rate > 0.0 {
            let a = (ends.v0 - v3(xa, 0)) * (rate / lp.top.rest_length);
            dxa[0] += a.x;
            dxa[1] += a.y;
            dxa[2] += a.z;
        }
        loads
    }

    /// After a step at time t: insert or remove nodes at the top as ℓ_t has passed its
    /// bounds, and park the inactive nodes at the suspension point (r0, v0). Returns the
    /// number of node changes.
    pub fn after_step(&mut self, t: f64, xc: &mut [f64], r0: &V3, v0: &V3) -> usize {
        let l0 = self.lumping.l0;
        let mut events = 0;
        loop {
            let lt = self.top_rest_length(t);
            if lt > SPLIT_ABOVE * l0 && self.n_active < self.n_max {
                self.split(xc, lt, r0);
            } else if lt < MERGE_BELOW * l0 && self.n_active > 2 {
                self.merge(xc, lt);
            } else {
                break;
            }
            events += 1;
        }
        for b in (0..self.offset()).step_by(6) {
            put3(xc, b, v0);
            put3(xc, b + 3, r0);
        }
        events
    }

    fn split(&mut self, xc: &mut [f64], lt: f64, r0: &V3) {
        let b1 = self.offset();
        let (v1, r1) = (v3(xc, b1), v3(xc, b1 + 3));
        let r_new = r1 + (r0 - r1) * (self.lumping.l0 / lt);
        put3(xc, b1 - 6, &v1);
        put3(xc, b1 - 3, &r_new);
        self.n_active += 1;
        self.splits += 1;
    }

    fn merge(&mut self, xc: &mut [f64], lt: f64) {
        let b1 = self.offset();
        let m2 = self.lumping.node_mass;
        let m1 = m2 * (lt / self.lumping.l0);
        let v = (v3(xc, b1) * m1 + v3(xc, b1 + 6) * m2) / (m1 + m2);
        put3(xc, b1 + 6, &v);
        self.n_active -= 1;
        self.merges += 1;
    }

    /// Lumped mass [kg] of active inner node j = 1 … n − 1 at time t.
    pub fn node_mass(&self, t: f64, j: usize) -> f64 {
        if j == 1 {
            self.lumping(t).top.node_mass
        } else {
            self.lumping.node_mass
        }
    }

    /// Total mass of the active inner nodes [kg] and their momentum NED [kg m/s].
    pub fn momentum(&self, t: f64, xc: &[f64]) -> (f64, V3) {
        let off = self.offset();
        let (mut m, mut p) = (0.0, V3::zeros());
        for j in 1..self.n_active {
            let mj = self.node_mass(t, j);
            m += mj;
            p += v3(xc, off + 6 * (j - 1)) * mj;
        }
        (m, p)
    }

    /// Mechanical energy [J] of the active cable, all in one fluid of density `rho`:
    /// (kinetic, gravity − buoyancy potential from z = 0, elastic).
    pub fn energy(&self, t: f64, xc: &[f64], ends: &CableEnds, env: &Env, rho: f64) -> [f64; 3] {
        let off = self.offset();
        let lp = self.lumping(t);
        let mut e = [0.0; 3];
        let n = self.n_active;
        let node = |j: usize| {
            if j == 0 {
                ends.r0
            } else if j == n {
                ends.rn
            } else {
                v3(xc, off + 6 * (j - 1) + 3)
            }
        };
        for j in 1..n {
            let b = off + 6 * (j - 1);
            let (m, vol) = if j == 1 {
                (lp.top.node_mass, lp.top.node_volume)
            } else {
                (lp.node_mass, lp.node_volume)
            };
            e[0] += 0.5 * m * v3(xc, b).norm_squared();
            e[1] -= (m - rho * vol) * env.gravity * xc[b + 5];
        }
        for i in 1..=n {
            let l = if i == 1 { lp.top.rest_length } else { lp.l0 };
            let eps = ((node(i) - node(i - 1)).norm() - l) / l;
            e[2] += 0.5 * self.base.axial_stiffness * l * eps.max(0.0).powi(2);
        }
        e
    }
}

/// SM2 with a winch: the 6(N_max − 1) cable states, then the 12 sonar states. No allocation.
pub fn sm2_winch_rhs(
    t: f64,
    x: &[f64],
    inp: &Sm2Input,
    p: &Sm2Params,
    w: &WinchCable,
    dx: &mut [f64],
) -> Sm2Out {
    sm2_rhs_with(w.n_states(), x, inp, p, dx, |xc, ends, dxc| {
        w.rhs(t, xc, ends, &inp.fluid, &p.env, dxc)
    })
}

/// SM2 with a prescribed suspension-point path, a winch and a wing-incidence schedule.
pub struct Sm2Winch {
    pub params: Sm2Params,
    pub path: PointPath,
    pub fluid: Fluid,
    /// Wing incidence θ_w(t) [rad].
    pub theta_w: Schedule,
    pub winch: WinchCable,
    pub last: Sm2Out,
}

impl Sm2Winch {
    pub fn input_at(&self, t: f64) -> Sm2Input {
        let (r0, v0) = self.path.eval(t);
        Sm2Input {
            r0,
            v0,
            fluid: self.fluid,
            theta_w: self.theta_w.eval(t),
        }
    }
}

impl OdeSystem for Sm2Winch {
    fn dim(&self) -> usize {
        self.winch.n_states() + 12
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let inp = self.input_at(t);
        self.last = sm2_winch_rhs(t, x, &inp, &self.params, &self.winch, dx);
    }
}

/// The 4 winch outputs: unstretched length [m], active elements, wing incidence [rad],
/// pay-out rate [m/s].
fn winch_outputs(w: &WinchCable, theta_w: f64, t: f64) -> [f64; 4] {
    [w.length(t), w.n_active as f64, theta_w, w.rate.eval(t)]
}

/// Outputs: those of [`crate::sm2::Sm2System`] (force on the suspension point, its
/// position) and [`winch_outputs`]: 10.
impl Simulate for Sm2Winch {
    fn n_outputs(&self) -> usize {
        10
    }
    fn outputs(&mut self, t: f64, x: &[f64], dx: &mut [f64], out: &mut [f64]) {
        let inp = self.input_at(t);
        let f = sm2_winch_rhs(t, x, &inp, &self.params, &self.winch, dx)
            .cable
            .top;
        out[..6].copy_from_slice(&[f.x, f.y, f.z, inp.r0.x, inp.r0.y, inp.r0.z]);
        out[6..].copy_from_slice(&winch_outputs(&self.winch, inp.theta_w, t));
    }
    fn after_step(&mut self, t: f64, x: &mut [f64]) {
        let (r0, v0) = self.path.eval(t);
        let nc = self.winch.n_states();
        self.winch.after_step(t, &mut x[..nc], &r0, &v0);
    }
    fn layout(&self) -> Layout {
        Layout::sm2(self.winch.n_max)
    }
}

/// The coupled model with a winch and a wing-incidence schedule (controls constant, a gust
/// per step as in [`crate::sim::Coupled`]): 25 + 6(N_max − 1) + 12 states.
pub struct CoupledWinch<'a, A: SectionAero> {
    pub params: &'a CoupledParams<A>,
    pub input: CoupledInput,
    pub gusts: Vec<V3>,
    pub theta_w: Schedule,
    pub winch: WinchCable,
}

impl<A: SectionAero> CoupledWinch<'_, A> {
    /// Right-hand side at time t. No allocation.
    pub fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]) -> CoupledOut {
        let (xh, xs) = x.split_at(NH);
        let (dxh, dxs) = dx.split_at_mut(NH);
        let (r0, v0) = suspension_point(xh, &self.params.heli);
        let fluid = self.input.fluid;
        let theta_w = self.theta_w.eval(t);
        let inp = Sm2Input {
            r0,
            v0,
            fluid,
            theta_w,
        };
        let sm2 = sm2_winch_rhs(t, xs, &inp, &self.params.sm2, &self.winch, dxs);
        let hin = HeliInput {
            controls: self.input.controls,
            wind: fluid.wind + self.input.gust,
            ext_force: sm2.cable.top,
            frozen_body: false,
        };
        let heli = heli_rhs(xh, &hin, &self.params.heli, dxh);
        CoupledOut { heli, sm2 }
    }
}

impl<A: SectionAero> OdeSystem for CoupledWinch<'_, A> {
    fn dim(&self) -> usize {
        NH + self.winch.n_states() + 12
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.eval(t, x, dx);
    }
}

/// Outputs: those of [`crate::sim::Coupled`] (8) and [`winch_outputs`]: 12.
impl<A: SectionAero> Simulate for CoupledWinch<'_, A> {
    fn n_outputs(&self) -> usize {
        12
    }
    fn outputs(&mut self, t: f64, x: &[f64], dx: &mut [f64], out: &mut [f64]) {
        let o = self.eval(t, x, dx);
        let (r0, _) = suspension_point(&x[..NH], &self.params.heli);
        let f = o.sm2.cable.top;
        let (pm, pt) = (o.heli.power_mr, o.heli.power_tr);
        out[..8].copy_from_slice(&[f.x, f.y, f.z, r0.x, r0.y, r0.z, pm, pt]);
        let th = self.theta_w.eval(t);
        out[8..].copy_from_slice(&winch_outputs(&self.winch, th, t));
    }
    fn before_step(&mut self, k: usize) {
        if let Some(g) = self.gusts.get(k).or(self.gusts.first()) {
            self.input.gust = *g;
        }
    }
    fn after_step(&mut self, t: f64, x: &mut [f64]) {
        let (xh, xs) = x.split_at_mut(NH);
        let (r0, v0) = suspension_point(xh, &self.params.heli);
        let nc = self.winch.n_states();
        self.winch.after_step(t, &mut xs[..nc], &r0, &v0);
    }
    fn layout(&self) -> Layout {
        Layout::coupled(self.winch.n_max)
    }
}

/// Embed a state of the configured cable (6(N0 − 1) cable states, then `rest`) into the
/// winch's layout, the extra nodes parked at (r0, v0): `out` has `w.n_states()` + rest.
pub fn embed_state(w: &WinchCable, x: &[f64], r0: &V3, v0: &V3, out: &mut [f64]) {
    let n0 = 6 * (w.base.n_elements - 1);
    let off = w.n_states() - n0;
    for b in (0..off).step_by(6) {
        put3(out, b, v0);
        put3(out, b + 3, r0);
    }
    out[off..].copy_from_slice(x);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schedule_interpolates_and_integrates_exactly() {
        let s = Schedule::new(vec![1.0, 3.0, 4.0], vec![2.0, -2.0, 1.0], "s").unwrap();
        assert_eq!(s.eval(0.0), 2.0);
        assert_eq!(s.eval(2.0), 0.0);
        assert_eq!(s.eval(9.0), 1.0);
        // trapezoids: ∫1..3 = 0, ∫3..4 = -0.5; before t0 the first value is held
        assert!((s.antiderivative(3.0)).abs() < 1e-15);
        assert!((s.antiderivative(4.0) + 0.5).abs() < 1e-15);
        assert!((s.antiderivative(0.0) + 2.0).abs() < 1e-15);
        assert!((s.antiderivative(5.0) - 0.5).abs() < 1e-15);
        // the midpoint of a linear piece: ∫1..2 of (2 - 2(t-1)) = 1
        assert!((s.antiderivative(2.0) - 1.0).abs() < 1e-15);
        assert_eq!(
            s.critical_times(0.0, 10.0),
            vec![1.0, 3.0, 4.0, 2.0, 3.0 + 2.0 / 3.0]
        );
        assert!(Schedule::new(vec![1.0, 1.0], vec![0.0, 0.0], "x").is_err());
        assert!(Schedule::new(vec![], vec![], "x").is_err());
    }
}
