//! Lumped-mass elastic cable (seed eq. 1): N elements, N − 1 massive inner nodes.
//!
//! State of the cable block, 6(N−1): for inner node i = 1 … N−1, (ṙ_i, r_i) in NED
//! [m/s, m]. Nodes 0 and N are end points whose motion is given (the suspension point and
//! the sonar joint, or prescribed ends when the cable runs alone).
use crate::math::{atan, put3, sign0, v3, V3};
use crate::path::PointPath;
use crate::rk4::OdeSystem;

/// Environment constants.
#[derive(Debug, Clone, Copy)]
pub struct Env {
    /// Gravity [m/s²].
    pub gravity: f64,
    /// Air density [kg/m³].
    pub rho_air: f64,
    /// Water density [kg/m³].
    pub rho_water: f64,
}

/// Velocities of the two fluids, NED [m/s].
#[derive(Debug, Clone, Copy, Default)]
pub struct Fluid {
    /// Uniform water current.
    pub current: V3,
    /// Uniform wind.
    pub wind: V3,
}

/// Loading functions for the drag of an inclined cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DragModel {
    /// Ablow–Schechter f_q, f_p with the corrected signs (`docs/physics-sm2.md`, Cable).
    AblowSchechter,
    /// Cross-flow only: f_q = 0, f_p = sin²η.
    Normal,
}

/// Cable parameters.
#[derive(Debug, Clone, Copy)]
pub struct CableParams {
    /// Unstretched length L0 [m].
    pub length: f64,
    /// Number of elements N (≥ 2).
    pub n_elements: usize,
    /// Diameter d [m].
    pub diameter: f64,
    /// Mass per unit length m′ [kg/m].
    pub mass_per_length: f64,
    /// Axial stiffness EA [N].
    pub axial_stiffness: f64,
    /// Internal damping C_vd [N s] (force per unit strain rate).
    pub damping: f64,
    /// Normal drag coefficient C_D.
    pub drag_coefficient: f64,
    pub drag_model: DragModel,
    /// Aerodynamic drag on the part above the sea surface.
    pub air_drag: bool,
}

impl CableParams {
    /// Element rest length ℓ0 = L0/N [m].
    pub fn l0(&self) -> f64 {
        self.length / self.n_elements as f64
    }
    /// Mass of an inner node m′L0/(N−1) [kg].
    pub fn node_mass(&self) -> f64 {
        self.mass_per_length * self.length / (self.n_elements - 1) as f64
    }
    /// Displaced volume of an inner node A L0/(N−1) [m³].
    pub fn node_volume(&self) -> f64 {
        self.area() * self.length / (self.n_elements - 1) as f64
    }
    /// Cross-section area πd²/4 [m²].
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.diameter * self.diameter / 4.0
    }
    /// C_vd = ζ ℓ0 √(EA m′) [N s] from a damping ratio ζ.
    pub fn damping_from_ratio(
        zeta: f64,
        length: f64,
        n_elements: usize,
        ea: f64,
        mass_per_length: f64,
    ) -> f64 {
        zeta * (length / n_elements as f64) * (ea * mass_per_length).sqrt()
    }
    /// Highest axial natural frequency ω_n = 2(N/L0)√(EA/m′) [rad/s].
    pub fn omega_axial(&self) -> f64 {
        2.0 * (self.n_elements as f64 / self.length)
            * (self.axial_stiffness / self.mass_per_length).sqrt()
    }
    /// Damping ratio ζ = C_vd/(ℓ0 √(EA m′)) of the highest axial mode.
    pub fn damping_ratio(&self) -> f64 {
        self.damping / (self.l0() * (self.axial_stiffness * self.mass_per_length).sqrt())
    }

    /// A safe RK4 step [s] without fluid drag: 2.0/ω_n for the taut cable (RK4's limit is
    /// ≈ 3.06/ω_n for the fastest mode at ζ = 0.8), and 1.3/(ζ ω_n) so that a slack element,
    /// where the damper alone acts (eigenvalue ≈ −2ζω_n on the real axis, RK4 limit 2.78),
    /// stays stable too.
    pub fn stable_step(&self) -> f64 {
        let zeta = self.damping_ratio();
        let slack = if zeta > 0.0 {
            1.3 / zeta
        } else {
            f64::INFINITY
        };
        2.0f64.min(slack) / self.omega_axial()
    }

    /// [`Self::stable_step`], also limited by the drag of a node in water moving at normal
    /// speed `v_n` [m/s]. Quadratic drag −K|v_n|v_n per element (K = ½ρC_D d ℓ0), half of
    /// each of two elements on a node, each at the mean velocity of its ends: eigenvalue
    /// −K v_n/m_n, so Δt < 2.78 m_n/(K v_n) (RK4's real-axis limit); 2.0 is used.
    pub fn stable_step_at(&self, rho_water: f64, v_n: f64) -> f64 {
        let k = 0.5 * rho_water * self.drag_coefficient * self.diameter * self.l0();
        let lam = k * v_n.abs() / self.node_mass();
        let drag = if lam > 0.0 { 2.0 / lam } else { f64::INFINITY };
        self.stable_step().min(drag)
    }
    /// Number of states of the cable block.
    pub fn n_states(&self) -> usize {
        6 * (self.n_elements - 1)
    }
}

/// Motion of the two end points, NED.
#[derive(Debug, Clone, Copy)]
pub struct CableEnds {
    pub r0: V3,
    pub v0: V3,
    pub rn: V3,
    pub vn: V3,
}

/// What the cable does to its ends, plus energy diagnostics.
#[derive(Debug, Clone, Copy, Default)]
pub struct CableLoads {
    /// Force the cable exerts on node 0 (suspension point), NED [N].
    pub top: V3,
    /// Force the cable exerts on node N (sonar joint), NED [N].
    pub bottom: V3,
    /// Power of the fluid drag on the whole cable [W] (≤ 0 in still fluid).
    pub drag_power: f64,
    /// Power of the internal damping [W] (≤ 0).
    pub damping_power: f64,
}

/// Ablow–Schechter tangential loading function f_q(η) (corrected signs).
#[inline(always)]
pub fn f_q(eta: f64) -> f64 {
    0.01 * (2.008
        + eta * (-0.3858 + eta * (1.9159 + eta * (-4.1615 + eta * (3.5064 + eta * (-1.1873))))))
}

/// Ablow–Schechter normal loading function f_p(η) (corrected signs).
#[inline(always)]
pub fn f_p(eta: f64) -> f64 {
    let (s, c) = eta.sin_cos();
    f_p_sc(s, c)
}

/// f_p from sin η and cos η (cos 2η = c² − s², sin 2η = 2sc).
#[inline(always)]
fn f_p_sc(s: f64, c: f64) -> f64 {
    0.5 - 0.1 * c + 0.1 * s - 0.4 * (c * c - s * s) - 0.011 * (2.0 * s * c)
}

/// η = atan2(|v_n|, |v_q|) ∈ [0, π/2] from its half-angle tangent τ = tan(η/2) =
/// |v_n|/(|v| + |v_q|) ∈ [0, 1]: η = 2 atan τ, with the libm-free [`atan`] (one division
/// for τ, which the normal loading below reuses, instead of an atan2 call).
#[inline(always)]
pub fn eta_from_half_tangent(tau: f64) -> f64 {
    2.0 * atan(tau)
}

/// Drag on one element for relative velocity `vr` (element mid-point minus fluid), axis
/// `q` (unit), K = ½ρC_D d ℓ0.
///
/// Ablow–Schechter: f = −K|v|² [f_q(η) sign(v_q) q + f_p(η) v_n/|v_n|]. With s = sin η,
/// c = cos η and c² + s² = 1, f_p = 0.1(1 − c) + 0.1s + 0.8s² − 0.022sc
/// = s [0.1τ + 0.1 + 0.8s − 0.022c] (1 − c = sτ), so the normal part is
/// −K (0.1|v|(1 + τ) + 0.8|v_n| − 0.022|v_q|) v_n: no division by |v_n|, no cancellation
/// as η → 0. Branch-free apart from the model (selects only), so the block loop of
/// [`cable_rhs`] vectorises.
#[inline(always)]
pub fn element_drag(vr: &V3, q: &V3, k: f64, model: DragModel) -> V3 {
    let vq = vr.dot(q);
    let vn = vr - q * vq;
    let vn_norm = vn.norm();
    match model {
        DragModel::Normal => vn * (-k * vn_norm),
        DragModel::AblowSchechter => {
            let v2 = vr.norm_squared();
            let v = v2.sqrt();
            let aq = vq.abs();
            let tau = vn_norm / (v + aq);
            let eta = eta_from_half_tangent(tau);
            let c_q = -k * v2 * f_q(eta) * sign0(vq);
            let c_n = -k * (0.1 * v * (1.0 + tau) + 0.8 * vn_norm - 0.022 * aq);
            // v = 0: τ = 0/0; the select drops it
            let moving = v2 > 0.0;
            q * if moving { c_q } else { 0.0 } + vn * if moving { c_n } else { 0.0 }
        }
    }
}

/// Position and velocity of node j (0 … N).
#[inline(always)]
fn node(x: &[f64], ends: &CableEnds, j: usize, n: usize) -> (V3, V3) {
    if j == 0 {
        (ends.r0, ends.v0)
    } else if j == n {
        (ends.rn, ends.vn)
    } else {
        let b = 6 * (j - 1);
        (v3(x, b + 3), v3(x, b))
    }
}

/// Elements per block: their end nodes are copied from the interleaved state into arrays
/// (structure of arrays), the elements' forces computed in one branch-free loop the
/// compiler vectorises, then scattered onto the nodes in element order.
const LANES: usize = 8;

/// Inputs of a block: nodes first − 1 … first − 1 + LANES (those past node N are padding),
/// and per element its constants (all alike but the top element's under a winch).
#[derive(Clone, Copy)]
struct BlockIn {
    /// Node positions [m] and velocities [m/s], by component.
    r: [[f64; LANES + 1]; 3],
    v: [[f64; LANES + 1]; 3],
    /// Rest length ℓ [m], 1/ℓ, and its rate ℓ̇ [m/s] (a winch's top element).
    l0: [f64; LANES],
    inv_l0: [f64; LANES],
    rate: [f64; LANES],
    /// Drag constants K/8 of water and air, K = ½ρC_D d ℓ [kg/m] (see [`element_forces`]).
    k_w: [f64; LANES],
    k_a: [f64; LANES],
    /// The weight of the water and of the air the element's share of its nodes displaces
    /// (half of each node's volume for a regular element) [N].
    hb_w: [f64; LANES],
    hb_a: [f64; LANES],
}

/// One element's constants in a [`BlockIn`].
#[derive(Clone, Copy)]
struct ElementConst {
    l0: f64,
    rate: f64,
    k_w: f64,
    k_a: f64,
    hb_w: f64,
    hb_a: f64,
}

impl ElementConst {
    /// An element of rest length `l` and rate `rate` whose nodes get `vol` of displaced
    /// volume from it.
    fn new(p: &CableParams, env: &Env, l: f64, rate: f64, vol: f64) -> Self {
        let k = 0.5 * p.drag_coefficient * p.diameter * l;
        ElementConst {
            l0: l,
            rate,
            k_w: env.rho_water * k * 0.125,
            k_a: env.rho_air * k * 0.125,
            hb_w: env.rho_water * vol * env.gravity,
            hb_a: env.rho_air * vol * env.gravity,
        }
    }
}

impl BlockIn {
    fn new(e: &ElementConst) -> Self {
        BlockIn {
            r: [[0.0; LANES + 1]; 3],
            v: [[0.0; LANES + 1]; 3],
            l0: [e.l0; LANES],
            inv_l0: [1.0 / e.l0; LANES],
            rate: [e.rate; LANES],
            k_w: [e.k_w; LANES],
            k_a: [e.k_a; LANES],
            hb_w: [e.hb_w; LANES],
            hb_a: [e.hb_a; LANES],
        }
    }

    fn set(&mut self, k: usize, e: &ElementConst) {
        self.l0[k] = e.l0;
        self.inv_l0[k] = 1.0 / e.l0;
        self.rate[k] = e.rate;
        self.k_w[k] = e.k_w;
        self.k_a[k] = e.k_a;
        self.hb_w[k] = e.hb_w;
        self.hb_a[k] = e.hb_a;
    }
}

/// What the block loop needs besides the nodes and the elements.
#[derive(Clone, Copy)]
struct BlockConst {
    ea: f64,
    cvd: f64,
    /// 1 with air drag, else 0.
    air: f64,
    /// Twice the current and the wind [m/s] (see [`element_forces`]).
    current2: V3,
    wind2: V3,
}

/// Outputs of a block. Slot k of every array holds what node first − 1 + k receives, so
/// `fb` and `half_buoyancy` of element first + k are in slot k + 1 (slot 0: those of the
/// previous block's last element, carried over).
struct BlockOut {
    /// Force of element first + k on its upper node (`fa`, slot k) and on its lower node
    /// (`fb`, slot k + 1): ±q (EA ε⁺ + C_vd ε̇) plus half the drag of the element's main
    /// fluid (water if any part is wet) [N].
    fa: [[f64; LANES]; 3],
    fb: [[f64; LANES + 1]; 3],
    /// Half the buoyancy of the element (upward) [N], slot k + 1.
    half_buoyancy: [f64; LANES + 1],
    /// Drag power of the main fluid [W] and damping power C_vd ε̇² ℓ0 (dissipated) [W].
    drag_power: [f64; LANES],
    damping_power: [f64; LANES],
    /// Acceleration of node first − 1 + k [m/s²] (meaningful for the inner nodes).
    acc: [[f64; LANES]; 3],
}

impl BlockOut {
    fn new() -> Self {
        BlockOut {
            fa: [[0.0; LANES]; 3],
            fb: [[0.0; LANES + 1]; 3],
            half_buoyancy: [0.0; LANES + 1],
            drag_power: [0.0; LANES],
            damping_power: [0.0; LANES],
            acc: [[0.0; LANES]; 3],
        }
    }

    /// Slot `k` of `fb` as a vector.
    fn fb_at(&self, k: usize) -> V3 {
        V3::new(self.fb[0][k], self.fb[1][k], self.fb[2][k])
    }
}

/// Weight [N] and inverse mass [1/kg] of the block's nodes (node 1's differ under a winch).
#[derive(Clone, Copy)]
struct NodeMass {
    weight: [f64; LANES],
    inv: [f64; LANES],
}

impl NodeMass {
    fn new(mass: f64, g: f64) -> Self {
        NodeMass {
            weight: [mass * g; LANES],
            inv: [1.0 / mass; LANES],
        }
    }

    fn set(&mut self, k: usize, mass: f64, g: f64) {
        self.weight[k] = mass * g;
        self.inv[k] = 1.0 / mass;
    }
}

/// Wet fraction of an element with end depths `za`, `zb` (z down, surface z = 0); a
/// select of values (the quotient is only used across the surface).
#[inline(always)]
fn wet_fraction(za: f64, zb: f64) -> f64 {
    let across = za.max(zb) / (za - zb).abs();
    if za >= 0.0 && zb >= 0.0 {
        1.0
    } else if za <= 0.0 && zb <= 0.0 {
        0.0
    } else {
        across
    }
}

/// Unit axis q and length of the element from node `ra` to node `rb`.
#[inline(always)]
fn axis(ra: &V3, rb: &V3) -> (V3, f64) {
    let d = rb - ra;
    let len = d.norm();
    (d * (1.0 / len), len)
}

/// What one element gives its two nodes.
struct ElementOut {
    /// Forces on its upper and lower node [N].
    fa: V3,
    fb: V3,
    /// Half its buoyancy (upward) [N].
    half_buoyancy: f64,
    /// Drag power of the main fluid [W] and damping power C_vd ε̇² ℓ0 (dissipated) [W].
    drag_power: f64,
    damping_power: f64,
}

/// Element k of a block, nodes `a` and `b` (position, velocity), wet fraction `wet`:
/// ±q (EA ε⁺ + C_vd ε̇) plus half the drag of the element's main fluid (water if any part
/// is wet) on each node (seed §2.2). The drag at the mid-point velocity v_m is taken as
/// [`element_drag`] of 2(v_m − u) = v_a + v_b − 2u with K/8: exactly half of the drag of
/// v_m − u with K (scalings by powers of two are exact), without forming v_m.
#[inline(always)]
fn element_forces(
    (ra, va): (V3, V3),
    (rb, vb): (V3, V3),
    b: &BlockIn,
    k: usize,
    c: &BlockConst,
    model: DragModel,
    wet: f64,
) -> ElementOut {
    let (q, len) = axis(&ra, &rb);
    let eps = (len - b.l0[k]) * b.inv_l0[k];
    // the material strain rate, (ḋ − (1 + ε) ℓ̇)/ℓ (ℓ̇ = 0 but for a winch's top element)
    let eps_dot = ((vb - va).dot(&q) - len * b.rate[k] * b.inv_l0[k]) * b.inv_l0[k];
    let g = q * (c.ea * eps.max(0.0) + c.cvd * eps_dot); // pulls node i−1 towards i
                                                         // Fluid drag at the mid-point, weighted by the wet fraction of the element: the water's
                                                         // here (the air's part of an element across the surface in `air_part_and_powers`).
    let vs = va + vb;
    let in_water = wet > 0.0;
    let u2 = if in_water { c.current2 } else { c.wind2 };
    let kf = if in_water { b.k_w[k] } else { b.k_a[k] };
    let w = if in_water { wet } else { c.air };
    let half = element_drag(&(vs - u2), &q, kf, model) * w;
    ElementOut {
        fa: g + half,
        fb: half - g,
        half_buoyancy: wet * b.hb_w[k] + (1.0 - wet) * b.hb_a[k],
        drag_power: half.dot(&vs),
        damping_power: c.cvd * eps_dot * eps_dot * b.l0[k],
    }
}

/// True if an element with end depths `za`, `zb` crosses the surface: its wet fraction is
/// the quotient of [`wet_fraction`].
#[inline(always)]
fn across(za: f64, zb: f64) -> bool {
    !((za >= 0.0 && zb >= 0.0) || (za <= 0.0 && zb <= 0.0))
}

impl BlockIn {
    /// Position and velocity of node k of the block.
    #[inline(always)]
    fn node(&self, k: usize) -> (V3, V3) {
        (
            V3::new(self.r[0][k], self.r[1][k], self.r[2][k]),
            V3::new(self.v[0][k], self.v[1][k], self.v[2][k]),
        )
    }
}

impl BlockOut {
    #[inline(always)]
    fn put(&mut self, k: usize, e: &ElementOut) {
        for j in 0..3 {
            self.fa[j][k] = e.fa[j];
            self.fb[j][k + 1] = e.fb[j];
        }
        self.half_buoyancy[k + 1] = e.half_buoyancy;
        self.drag_power[k] = e.drag_power;
        self.damping_power[k] = e.damping_power;
    }
}

/// Axial and drag forces of a block of elements (no branches on the data).
#[inline(always)]
fn block_forces(b: &BlockIn, c: &BlockConst, model: DragModel, o: &mut BlockOut) {
    for k in 0..LANES {
        let wet = wet_fraction(b.r[2][k], b.r[2][k + 1]);
        let e = element_forces(b.node(k), b.node(k + 1), b, k, c, model, wet);
        o.put(k, &e);
    }
}

/// The air's part of the block's elements across the sea surface (with air drag), added
/// to their forces, and the block's drag and damping powers, in element order.
#[inline(always)]
fn air_part_and_powers(
    b: &BlockIn,
    o: &mut BlockOut,
    count: usize,
    c: &BlockConst,
    p: &CableParams,
    loads: &mut CableLoads,
) {
    for k in 0..count {
        let (za, zb) = (b.r[2][k], b.r[2][k + 1]);
        // only an element across the surface can have a wet fraction strictly in (0, 1)
        if p.air_drag && across(za, zb) {
            let s = wet_fraction(za, zb);
            if s > 0.0 && s < 1.0 {
                // half the air's drag (as in `element_forces`), on each node
                let (a, bn) = (b.node(k), b.node(k + 1));
                let vs = a.1 + bn.1;
                let (q, _) = axis(&a.0, &bn.0);
                let air = element_drag(&(vs - c.wind2), &q, b.k_a[k], p.drag_model);
                let air = air * (1.0 - s);
                for j in 0..3 {
                    o.fa[j][k] += air[j];
                    o.fb[j][k + 1] += air[j];
                }
                loads.drag_power += air.dot(&vs);
            }
        }
        loads.drag_power += o.drag_power[k];
        loads.damping_power -= o.damping_power[k];
    }
}

/// Accelerations of the block's nodes: weight, the forces of the node's two elements (the
/// upper one's first: the order in which they were once added) less their half
/// buoyancies, over the node's mass.
#[inline(always)]
fn node_accelerations(o: &mut BlockOut, m: &NodeMass) {
    for k in 0..LANES {
        let inv = m.inv[k];
        o.acc[0][k] = ((0.0 + o.fb[0][k]) + o.fa[0][k]) * inv;
        o.acc[1][k] = ((0.0 + o.fb[1][k]) + o.fa[1][k]) * inv;
        o.acc[2][k] = ((m.weight[k] + (o.fb[2][k] - o.half_buoyancy[k]))
            + (o.fa[2][k] - o.half_buoyancy[k + 1]))
            * inv;
    }
}

/// Copy nodes first − 1 … first − 1 + count into the block (the end points from `ends`).
#[inline(always)]
fn gather(x: &[f64], ends: &CableEnds, first: usize, count: usize, n: usize, b: &mut BlockIn) {
    fn put(b: &mut BlockIn, k: usize, r: &V3, v: &V3) {
        for j in 0..3 {
            b.r[j][k] = r[j];
            b.v[j][k] = v[j];
        }
    }
    let k0 = if first == 1 {
        put(b, 0, &ends.r0, &ends.v0);
        1
    } else {
        0
    };
    let k1 = if first - 1 + count == n {
        put(b, count, &ends.rn, &ends.vn);
        count
    } else {
        count + 1
    };
    let nodes = &x[6 * (first + k0 - 2)..6 * (first + k1 - 2)];
    for (k, s) in (k0..k1).zip(nodes.chunks_exact(6)) {
        for j in 0..3 {
            b.v[j][k] = s[j];
            b.r[j][k] = s[3 + j];
        }
    }
}

/// [`block_forces`] with the drag model a constant.
#[inline(always)]
fn block_forces_model(b: &BlockIn, c: &BlockConst, model: DragModel, o: &mut BlockOut) {
    match model {
        DragModel::Normal => block_forces(b, c, DragModel::Normal, o),
        DragModel::AblowSchechter => block_forces(b, c, DragModel::AblowSchechter, o),
    }
}

/// The top element (node 0 to node 1) when its rest length differs from the others' (a
/// winch, [`crate::winch`]): its rest length ℓ_t [m] and its rate [m/s], and the lumped mass
/// [kg] and displaced volume [m³] of node 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopElement {
    pub rest_length: f64,
    pub rest_rate: f64,
    pub node_mass: f64,
    pub node_volume: f64,
}

/// Rest length ℓ0 of the elements, lumped mass and volume of an inner node, and the top
/// element. [`CableParams::lumping`] is the seed's uniform cable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lumping {
    pub l0: f64,
    pub node_mass: f64,
    pub node_volume: f64,
    pub top: TopElement,
}

impl CableParams {
    /// The seed's lumping: N equal elements of ℓ0 = L0/N, the cable's mass m′L0 shared
    /// equally by the N − 1 inner nodes.
    pub fn lumping(&self) -> Lumping {
        let (l0, node_mass, node_volume) = (self.l0(), self.node_mass(), self.node_volume());
        Lumping {
            l0,
            node_mass,
            node_volume,
            top: TopElement {
                rest_length: l0,
                rest_rate: 0.0,
                node_mass,
                node_volume,
            },
        }
    }
}

/// Cable right-hand side (seed eq. 1). `x`, `dx`: the 6(N−1) cable states. Returns the end
/// loads. No allocation.
pub fn cable_rhs(
    x: &[f64],
    ends: &CableEnds,
    fluid: &Fluid,
    p: &CableParams,
    env: &Env,
    dx: &mut [f64],
) -> CableLoads {
    cable_rhs_lumped(x, ends, fluid, p, env, &p.lumping(), dx)
}

/// [`cable_rhs`] with the lumping given (`p.n_elements` elements; `p.length` unused). The
/// top element's strain rate is the material one, ε̇ = (ḋ − (1 + ε) ℓ̇_t)/ℓ_t. On AVX2 when
/// the CPU has it: the same IEEE operations in the same order (no FMA contraction), so the
/// results are bit for bit those of the baseline build (test below).
pub fn cable_rhs_lumped(
    x: &[f64],
    ends: &CableEnds,
    fluid: &Fluid,
    p: &CableParams,
    env: &Env,
    lp: &Lumping,
    dx: &mut [f64],
) -> CableLoads {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { cable_rhs_avx2(x, ends, fluid, p, env, lp, dx) };
    }
    cable_rhs_blocks(x, ends, fluid, p, env, lp, dx)
}

/// [`cable_rhs_blocks`] compiled for AVX2 (4 lanes instead of SSE2's 2).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cable_rhs_avx2(
    x: &[f64],
    ends: &CableEnds,
    fluid: &Fluid,
    p: &CableParams,
    env: &Env,
    lp: &Lumping,
    dx: &mut [f64],
) -> CableLoads {
    cable_rhs_blocks(x, ends, fluid, p, env, lp, dx)
}

/// The cable in blocks of [`LANES`] elements: their nodes copied from the interleaved
/// state (structure of arrays), the elements' forces in one branch-free loop the compiler
/// vectorises, the air's part of an element across the surface and the powers in element
/// order, then the nodes' accelerations (weight, the two elements' forces and half
/// buoyancies) in a second vector loop; the end points (suspension point, sonar joint)
/// receive the force only, no buoyancy.
#[inline(always)]
fn cable_rhs_blocks(
    x: &[f64],
    ends: &CableEnds,
    fluid: &Fluid,
    p: &CableParams,
    env: &Env,
    lp: &Lumping,
    dx: &mut [f64],
) -> CableLoads {
    let n = p.n_elements;
    let c = BlockConst {
        ea: p.axial_stiffness,
        cvd: p.damping,
        air: if p.air_drag { 1.0 } else { 0.0 },
        current2: fluid.current * 2.0,
        wind2: fluid.wind * 2.0,
    };
    // A regular element gives each of its nodes half a node's volume; the top element gives
    // node 1 the rest of its volume (the suspension point takes no buoyancy).
    let half = 0.5 * lp.node_volume;
    let regular = ElementConst::new(p, env, lp.l0, 0.0, half);
    let top = ElementConst::new(
        p,
        env,
        lp.top.rest_length,
        lp.top.rest_rate,
        lp.top.node_volume - half,
    );
    let x = &x[..6 * (n - 1)];
    let dx = &mut dx[..6 * (n - 1)];
    let regular_mass = NodeMass::new(lp.node_mass, env.gravity);
    let mut top_mass = regular_mass;
    top_mass.set(1, lp.top.node_mass, env.gravity);

    let mut loads = CableLoads::default();
    let mut blk = BlockIn::new(&regular);
    blk.set(0, &top);
    let mut out = BlockOut::new();
    for b in 0..n.div_ceil(LANES) {
        // Block b: elements first … first + count − 1; element i joins nodes i − 1 and i.
        let (first, count) = (1 + b * LANES, LANES.min(n - b * LANES));
        if b == 1 {
            blk.set(0, &regular);
        }
        gather(x, ends, first, count, n, &mut blk);
        block_forces_model(&blk, &c, p.drag_model, &mut out);
        air_part_and_powers(&blk, &mut out, count, &c, p, &mut loads);
        let mass = if b == 0 { &top_mass } else { &regular_mass };
        write_nodes(x, &mut out, mass, b, count, dx, &mut loads);
        if first - 1 + count == n {
            loads.bottom = out.fb_at(count);
        }
        // the next block's first node receives this block's last element's lower-node force
        for j in 0..3 {
            out.fb[j][0] = out.fb[j][LANES];
        }
        out.half_buoyancy[0] = out.half_buoyancy[LANES];
    }
    loads
}

/// The accelerations and the positions' rates (velocities) of the nodes of block `b` that
/// are inner nodes (first − 1 + k for k < `count`); node 0's force is the top load.
#[inline(always)]
fn write_nodes(
    x: &[f64],
    out: &mut BlockOut,
    mass: &NodeMass,
    b: usize,
    count: usize,
    dx: &mut [f64],
    loads: &mut CableLoads,
) {
    node_accelerations(out, mass);
    let k0 = if b == 0 {
        loads.top = V3::new(out.fa[0][0], out.fa[1][0], out.fa[2][0]);
        1
    } else {
        0
    };
    for k in k0..count {
        let i = 6 * (b * LANES + k - 1);
        let d = &mut dx[i..][..6];
        for (dj, acc) in d.iter_mut().zip(&out.acc) {
            *dj = acc[k];
        }
        d[3..].copy_from_slice(&x[i..][..3]);
    }
}

/// Mechanical energy of the cable's inner nodes [J]: kinetic + elastic + gravity − buoyancy.
/// Valid when the whole cable is in one fluid (the buoyancy is then a potential force). Potential measured
/// from z = 0 (z down).
pub fn cable_energy(x: &[f64], ends: &CableEnds, p: &CableParams, env: &Env) -> f64 {
    let n = p.n_elements;
    let m = p.node_mass();
    let vol = p.node_volume();
    let l0 = p.l0();
    let mut e = 0.0;
    for j in 1..n {
        let b = 6 * (j - 1);
        let v = v3(x, b);
        let z = x[b + 5];
        let rho = if z > 0.0 { env.rho_water } else { env.rho_air };
        e += 0.5 * m * v.norm_squared() - (m - rho * vol) * env.gravity * z;
    }
    for i in 1..=n {
        let (ra, _) = node(x, ends, i - 1, n);
        let (rb, _) = node(x, ends, i, n);
        let eps = ((rb - ra).norm() - l0) / l0;
        e += 0.5 * p.axial_stiffness * l0 * eps.max(0.0).powi(2);
    }
    e
}

/// The cable alone with both ends prescribed (position and velocity in, end forces out,
/// like MoorDyn's coupled points). States: the 6(N−1) cable states.
pub struct CableSystem {
    pub params: CableParams,
    pub env: Env,
    pub fluid: Fluid,
    pub top: PointPath,
    pub bottom: PointPath,
    /// Loads of the last right-hand-side evaluation.
    pub last: CableLoads,
}

impl CableSystem {
    pub fn ends_at(&self, t: f64) -> CableEnds {
        let (r0, v0) = self.top.eval(t);
        let (rn, vn) = self.bottom.eval(t);
        CableEnds { r0, v0, rn, vn }
    }
}

impl OdeSystem for CableSystem {
    fn dim(&self) -> usize {
        self.params.n_states()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let ends = self.ends_at(t);
        self.last = cable_rhs(x, &ends, &self.fluid, &self.params, &self.env, dx);
    }
}

/// Straight-line initial state between two points, all nodes moving at `v`.
pub fn straight_line_state(p: &CableParams, r0: &V3, rn: &V3, v: &V3, out: &mut [f64]) {
    let n = p.n_elements;
    for j in 1..n {
        let r = r0 + (rn - r0) * (j as f64 / n as f64);
        let b = 6 * (j - 1);
        put3(out, b, v);
        put3(out, b + 3, &r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drag as it was written before the libm-free form: η by atan2, f_p from sin η
    /// and cos η, the normal part along v_n/|v_n| (and the numpy oracle's form).
    fn element_drag_atan2(vr: &V3, q: &V3, k: f64) -> V3 {
        let vq = vr.dot(q);
        let vn = vr - q * vq;
        let vn_norm = vn.norm();
        let v2 = vr.norm_squared();
        if v2 == 0.0 {
            return V3::zeros();
        }
        let eta = vn_norm.atan2(vq.abs());
        let mut f = q * (-k * v2 * f_q(eta) * sign0(vq));
        if vn_norm > 0.0 {
            f -= vn * (k * v2 * f_p(eta) / vn_norm);
        }
        f
    }

    /// (speed, angle η between the velocity and the axis) over a dense grid: η from 0 to π
    /// (both senses along the axis) with the exact 0, π/2, π, at tiny to huge speeds.
    fn grid() -> impl Iterator<Item = (f64, f64)> {
        let speeds = [0.0, 1e-150, 1e-12, 1e-3, 0.3, 1.0, 5.0, 40.0, 1e6, 1e100];
        speeds.into_iter().flat_map(|v| {
            (0..=4000)
                .map(|k| k as f64 * std::f64::consts::PI / 4000.0)
                .chain([std::f64::consts::FRAC_PI_2, 1e-9, 1e-300])
                .map(move |e| (v, e))
        })
    }

    #[test]
    fn eta_from_the_half_angle_tangent_matches_atan2() {
        let mut worst: f64 = 0.0;
        for (v, e) in grid() {
            let (vn, vq) = (v * e.sin(), (v * e.cos()).abs());
            if v == 0.0 {
                continue;
            }
            let v = (vn * vn + vq * vq).sqrt();
            let eta = eta_from_half_tangent(vn / (v + vq));
            let reference = vn.atan2(vq);
            let err = (eta - reference).abs() / reference.max(f64::MIN_POSITIVE);
            worst = worst.max(err);
            assert!(
                err <= 1e-15 || (eta - reference).abs() < 1e-300,
                "η = {e}, |v| = {v}: {eta} vs {reference}"
            );
        }
        assert_eq!(eta_from_half_tangent(0.0), 0.0);
        assert_eq!(eta_from_half_tangent(1.0), std::f64::consts::FRAC_PI_2);
        assert!(worst < 1e-15, "worst relative error {worst:e}");
    }

    #[test]
    fn libm_free_ablow_schechter_drag_matches_the_atan2_form() {
        let q = V3::new(0.6, -0.48, 0.64); // unit
        let n1 = V3::new(0.8, 0.36, -0.48); // unit, normal to q
        let mut worst: f64 = 0.0;
        for (v, e) in grid() {
            let vr = (q * e.cos() + n1 * e.sin()) * v;
            let k = 3.7;
            let f = element_drag(&vr, &q, k, DragModel::AblowSchechter);
            let r = element_drag_atan2(&vr, &q, k);
            let scale = k * vr.norm_squared();
            if scale == 0.0 {
                assert_eq!(f, V3::zeros());
                continue;
            }
            let err = ((f - r) / scale).norm();
            worst = worst.max(err);
            assert!(err < 1e-13, "η = {e}, |v| = {v}: {f:?} vs {r:?}");
        }
        assert!(worst < 1e-13, "worst {worst:e}");
    }

    #[test]
    fn the_right_hand_side_is_the_same_bits_on_every_instruction_set() {
        // 19 elements (two full blocks and a partial one) across the surface, in a current
        // and a wind, with air drag; a winch's top element (longer, paying out)
        let n = 19;
        let mut p = crate::fixture::cable(n, 0.8, DragModel::Normal);
        p.air_drag = true;
        let env = crate::fixture::env();
        let mut lp = p.lumping();
        lp.top = TopElement {
            rest_length: 1.4 * lp.l0,
            rest_rate: 0.7,
            node_mass: 1.2 * lp.node_mass,
            node_volume: 1.2 * lp.node_volume,
        };
        let fluid = Fluid {
            current: V3::new(0.3, -0.2, 0.0),
            wind: V3::new(-4.0, 2.0, 0.0),
        };
        let mut x = vec![0.0; p.n_states()];
        for (j, s) in x.chunks_exact_mut(6).enumerate() {
            let t = (j + 1) as f64;
            s.copy_from_slice(&[
                5.0 + 0.2 * (2.1 * t).sin(),
                0.1 * t,
                -0.05 * t,
                -12.1 * t + (0.7 * t).sin(),
                0.3 * (1.3 * t).cos(),
                -40.0 + 4.0 * t,
            ]);
        }
        let ends = CableEnds {
            r0: V3::new(0.0, 0.0, -45.0),
            v0: V3::new(5.0, 0.0, 0.0),
            rn: V3::new(-240.0, 0.5, 41.0),
            vn: V3::new(5.1, 0.0, 0.2),
        };
        for model in [DragModel::Normal, DragModel::AblowSchechter] {
            p.drag_model = model;
            let (mut d1, mut d2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            let l1 = cable_rhs_lumped(&x, &ends, &fluid, &p, &env, &lp, &mut d1);
            let l2 = cable_rhs_blocks(&x, &ends, &fluid, &p, &env, &lp, &mut d2);
            let bits = |d: &[f64], l: &CableLoads| {
                let mut v: Vec<u64> = d.iter().map(|x| x.to_bits()).collect();
                v.extend(l.top.iter().chain(l.bottom.iter()).map(|x| x.to_bits()));
                v.extend([l.drag_power.to_bits(), l.damping_power.to_bits()]);
                v
            };
            assert_eq!(bits(&d1, &l1), bits(&d2, &l2));
        }
    }

    #[test]
    fn loading_functions_have_the_right_limits() {
        let h = std::f64::consts::FRAC_PI_2;
        assert!(f_q(h).abs() < 0.01, "f_q(90°) = {}", f_q(h));
        assert!((f_p(h) - 1.0).abs() < 1e-12);
        assert!(f_p(0.0).abs() < 1e-12);
        // f_p ≈ sin²η to within a few hundredths over the range
        for k in 0..=18 {
            let e = k as f64 * 5f64.to_radians();
            assert!((f_p(e) - e.sin().powi(2)).abs() < 0.07);
        }
    }
}
