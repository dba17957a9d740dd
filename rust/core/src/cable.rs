//! Lumped-mass elastic cable (seed eq. 1): N elements, N − 1 massive inner nodes.
//!
//! State of the cable block, 6(N−1): for inner node i = 1 … N−1, (ṙ_i, r_i) in NED
//! [m/s, m]. Nodes 0 and N are end points whose motion is given (the suspension point and
//! the sonar joint, or prescribed ends when the cable runs alone).
use crate::math::{put3, sign0, v3, V3};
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

/// Drag on one element for relative velocity `vr` (element mid-point minus fluid), axis
/// `q` (unit), K = ½ρC_D d ℓ0.
#[inline(always)]
pub fn element_drag(vr: &V3, q: &V3, k: f64, model: DragModel) -> V3 {
    let vq = vr.dot(q);
    let vn = vr - q * vq;
    let vn_norm = vn.norm();
    match model {
        DragModel::Normal => vn * (-k * vn_norm),
        DragModel::AblowSchechter => {
            let v2 = vr.norm_squared();
            if v2 == 0.0 {
                return V3::zeros();
            }
            let eta = vn_norm.atan2(vq.abs());
            let mut f = q * (-k * v2 * f_q(eta) * sign0(vq));
            if vn_norm > 0.0 {
                // sin η, cos η from the velocity components (no second trigonometric call)
                let v = v2.sqrt();
                f -= vn * (k * v2 * f_p_sc(vn_norm / v, vq.abs() / v) / vn_norm);
            }
            f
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

/// Per-element constants of [`cable_rhs_lumped`]: (rest length, its rate, drag factor
/// K = ½ρC_D d ℓ in water and in air, buoyancy volume the element gives its lower node).
struct Elements {
    regular: (f64, f64, f64, f64, f64),
    top: (f64, f64, f64, f64, f64),
}

impl Elements {
    fn new(p: &CableParams, env: &Env, lp: &Lumping) -> Self {
        let k = |rho: f64, l: f64| 0.5 * rho * p.drag_coefficient * p.diameter * l;
        let (l0, lt, vol) = (lp.l0, lp.top.rest_length, lp.node_volume);
        Elements {
            regular: (l0, 0.0, k(env.rho_water, l0), k(env.rho_air, l0), 0.5 * vol),
            // node 1 gets V_1 with element 2's half
            top: (
                lt,
                lp.top.rest_rate,
                k(env.rho_water, lt),
                k(env.rho_air, lt),
                lp.top.node_volume - 0.5 * vol,
            ),
        }
    }

    /// The constants of element i (1 … N).
    #[inline(always)]
    fn get(&self, i: usize) -> (f64, f64, f64, f64, f64) {
        if i == 1 {
            self.top
        } else {
            self.regular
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
/// top element's strain rate is the material one, ε̇ = (ḋ − (1 + ε) ℓ̇_t)/ℓ_t.
pub fn cable_rhs_lumped(
    x: &[f64],
    ends: &CableEnds,
    fluid: &Fluid,
    p: &CableParams,
    env: &Env,
    lp: &Lumping,
    dx: &mut [f64],
) -> CableLoads {
    let n = p.n_elements;
    let (m, top) = (lp.node_mass, &lp.top);
    let ea = p.axial_stiffness;
    let cvd = p.damping;
    let el = Elements::new(p, env, lp);

    // Accelerations are accumulated as forces in the ṙ slots, positions' rates are velocities.
    // Weight here; buoyancy is added per element below (half of each adjacent element's
    // share, with its wet fraction), so that it is continuous across the sea surface.
    for j in 1..n {
        let b = 6 * (j - 1);
        dx[b] = 0.0;
        dx[b + 1] = 0.0;
        dx[b + 2] = if j == 1 { top.node_mass } else { m } * env.gravity;
        dx[b + 3] = x[b];
        dx[b + 4] = x[b + 1];
        dx[b + 5] = x[b + 2];
    }

    let mut loads = CableLoads::default();
    let (mut ra, mut va) = node(x, ends, 0, n);
    for i in 1..=n {
        let (rb, vb) = node(x, ends, i, n);
        let d = rb - ra;
        let len = d.norm();
        let q = d / len;
        let dv = vb - va;
        let (le, rate, kw, ka, hv) = el.get(i);
        let eps = (len - le) / le;
        let eps_dot = (dv.dot(&q) - len * rate / le) / le;
        let f_int = ea * eps.max(0.0) + cvd * eps_dot;
        let g = q * f_int; // pulls node i−1 towards i, node i towards i−1

        // Fluid drag at the mid-point, weighted by the wet fraction of the element.
        let vm = (va + vb) * 0.5;
        let (za, zb) = (ra.z, rb.z);
        let s = if za >= 0.0 && zb >= 0.0 {
            1.0
        } else if za <= 0.0 && zb <= 0.0 {
            0.0
        } else {
            za.max(zb) / (za - zb).abs()
        };
        let mut fh = V3::zeros();
        if s > 0.0 {
            fh += element_drag(&(vm - fluid.current), &q, kw, p.drag_model) * s;
        }
        if s < 1.0 && p.air_drag {
            fh += element_drag(&(vm - fluid.wind), &q, ka, p.drag_model) * (1.0 - s);
        }
        loads.drag_power += fh.dot(&vm);
        loads.damping_power -= cvd * eps_dot * eps_dot * le;

        // Drag and buoyancy of the element in equal halves on its two nodes (seed §2.2);
        // the end points (suspension point, sonar joint) receive the drag half only.
        let rho_e = s * env.rho_water + (1.0 - s) * env.rho_air;
        let half_buoyancy = rho_e * hv * env.gravity; // upward
        let half = fh * 0.5;
        let fa = g + half; // on node i−1
        let fb = half - g; // on node i
        if i == 1 {
            loads.top = fa;
        } else {
            let b = 6 * (i - 2);
            dx[b] += fa.x;
            dx[b + 1] += fa.y;
            dx[b + 2] += fa.z - half_buoyancy;
        }
        if i == n {
            loads.bottom = fb;
        } else {
            let b = 6 * (i - 1);
            dx[b] += fb.x;
            dx[b + 1] += fb.y;
            dx[b + 2] += fb.z - half_buoyancy;
        }
        ra = rb;
        va = vb;
    }
    let (inv_m, inv_m1) = (1.0 / m, 1.0 / top.node_mass);
    for j in 1..n {
        let b = 6 * (j - 1);
        let inv_m = if j == 1 { inv_m1 } else { inv_m };
        dx[b] *= inv_m;
        dx[b + 1] *= inv_m;
        dx[b + 2] *= inv_m;
    }
    loads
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
