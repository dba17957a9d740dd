//! IMEX Runge–Kutta for SM2: the cable's stiff axial spring–damper implicit, everything
//! else explicit, so that the step is set by the slow dynamics (cable shape, sonar), not
//! by the axial mode ω_n = 2(N/L0)√(EA/m′) that bounds RK4 (cost per step O(N)).
//!
//! Method: ARS(2,3,2) of Ascher, Ruuth & Spiteri (Appl. Numer. Math. 25, 1997, §2.6):
//! second order, its implicit part an L-stable, stiffly accurate SDIRK with γ = 1 − 1/√2,
//! three explicit evaluations and two implicit stages with the same diagonal γ (one
//! factorisation per step). Chosen over ARK3(2)4L[2]SA (third order, four explicit and
//! three implicit stages) because IS1 needs millimetres over 12 s, which a second-order
//! method at 20–40 ms gives, for fewer right-hand sides per step; and over a Rosenbrock-W
//! method because its explicit part keeps the nonlinear drag, sonar and slack switch exact
//! without their Jacobians.
//!
//! Splitting (exact, re-made every step from the state x_n at its start): with D_i, W_i the
//! displacement and velocity of node i from x_n (nodes 0 and N, the suspension point and
//! the sonar joint, from their prescribed or explicitly integrated motion),
//!
//!   f_I(Y):  m ẇ_i = Σ_e K_e (D_o − D_i) + C_e (W_o − W_i),   ṙ_i = W_i
//!   f_E(Y) = f(Y) − f_I(Y)   (f: the full `sm2_rhs`)
//!
//! over the two elements e of node i (o: the element's other node), with the element
//! matrices frozen at x_n: K_e = (EA/ℓ0) q qᵀ (taut elements only: the active set frozen)
//! plus (F_e/ℓ)(I − q qᵀ) (the geometric stiffness of the axial force F_e ≥ 0, so the string
//! modes of a fine cable are implicit too), C_e = (C_vd/ℓ0) q qᵀ. f_I is affine in the
//! inner nodes, so each implicit stage is one symmetric positive-definite block-tridiagonal
//! solve (3×3 blocks, block Thomas without pivoting, O(N)). f_I(x_n) = 0, and f_I of a
//! rigid translation is zero, so a steady tow is reproduced exactly (a fixed point of the
//! map). The sonar rows of f_I are zero: its stage values are explicit, and the joint's
//! motion enters the solve as known data.
use crate::cable::{cable_rhs, eta_from_half_tangent, f_q, DragModel};
use crate::math::{put3, sign0, v3, M3, V3};
use crate::sim::{Batch, Run, Stepper, Steps};
use crate::sm2::{sm2_rhs_kin, Sm2Input, Sm2System};
use crate::sonar::{sonar_kinematics, SonarKin};
use crate::OdeSystem;

/// γ = 1 − 1/√2, the SDIRK diagonal (L-stable, stiffly accurate).
const GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
/// δ = 1 − 1/(2γ), the explicit tableau's third row (δ, 1 − δ, 0).
const DELTA: f64 = 1.0 - 1.0 / (2.0 * GAMMA);

/// Motion of the two end nodes at a stage: positions and velocities [m, m/s].
#[derive(Clone, Copy)]
struct EndMotion {
    r0: V3,
    v0: V3,
    rn: V3,
    vn: V3,
}

/// What a stage's right-hand side and its implicit solve share: SM2's input at the stage
/// time (the suspension point's motion) and the sonar's kinematics at the stage state
/// (its rows are explicit, final before the solve), each computed once per stage.
#[derive(Clone, Copy)]
struct Stage {
    inp: Sm2Input,
    kin: SonarKin,
}

impl Stage {
    fn at(sys: &Sm2System, t: f64, x: &[f64]) -> Self {
        Stage {
            inp: sys.input_at(t),
            kin: sonar_kinematics(&x[sys.params.cable.n_states()..], &sys.params.sonar),
        }
    }

    fn ends(&self) -> EndMotion {
        EndMotion {
            r0: self.inp.r0,
            v0: self.inp.v0,
            rn: self.kin.joint_r,
            vn: self.kin.joint_v,
        }
    }

    /// SM2's right-hand side at this stage's state `x` (bit-identical to `sys.rhs`).
    fn rhs(&self, sys: &mut Sm2System, x: &[f64], dx: &mut [f64]) {
        let p = &sys.params;
        let inp = &self.inp;
        sys.last = sm2_rhs_kin(
            p.cable.n_states(),
            x,
            inp,
            &self.kin,
            p,
            dx,
            |xc, e, dxc| cable_rhs(xc, e, &inp.fluid, &p.cable, &p.env, dxc),
        );
    }
}

/// Wet fraction of an element with end depths `za`, `zb` (z down), as in the cable's
/// right-hand side.
fn wet_fraction(za: f64, zb: f64) -> f64 {
    if za >= 0.0 && zb >= 0.0 {
        1.0
    } else if za <= 0.0 && zb <= 0.0 {
        0.0
    } else {
        za.max(zb) / (za - zb).abs()
    }
}

/// ∂f_h/∂v_r of [`element_drag`], analytic (checked against central differences in the
/// tests). Where |v_n| = 0 the derivative of |v_n| is taken as zero (its subgradient), and
/// at v_r = 0 the Jacobian is zero, as the drag is quadratic there.
fn drag_jacobian(vr: &V3, q: &V3, k: f64, model: DragModel) -> M3 {
    let vq = vr.dot(q);
    let vn = vr - q * vq;
    let vn_norm = vn.norm();
    let qq = q * q.transpose();
    let pn = M3::identity() - qq;
    // ∇|v_n| = v_n/|v_n| (unit normal), zero at |v_n| = 0
    let n_hat = if vn_norm > 0.0 {
        vn / vn_norm
    } else {
        V3::zeros()
    };
    match model {
        DragModel::Normal => (pn * vn_norm + vn * n_hat.transpose()) * (-k),
        DragModel::AblowSchechter => {
            let v2 = vr.norm_squared();
            if v2 <= 0.0 {
                return M3::zeros();
            }
            let v = v2.sqrt();
            let aq = vq.abs();
            let sq = sign0(vq);
            let den = v + aq;
            let tau = vn_norm / den;
            let eta = eta_from_half_tangent(tau);
            // ∇v = v_r/v, ∇|v_q| = sign(v_q) q, ∇τ = (∇|v_n| − τ(∇v + ∇|v_q|))/(v + |v_q|)
            let g_v = vr / v;
            let g_aq = q * sq;
            let g_tau = (n_hat - (g_v + g_aq) * tau) / den;
            let deta = 2.0 / (1.0 + tau * tau);
            let c_n = -k * (0.1 * v * (1.0 + tau) + 0.8 * vn_norm - 0.022 * aq);
            let g_cq = (vr * (2.0 * f_q(eta)) + g_tau * (v2 * f_q_prime(eta) * deta)) * (-k * sq);
            let g_cn =
                (g_v * (0.1 * (1.0 + tau)) + g_tau * (0.1 * v) + n_hat * 0.8 - g_aq * 0.022) * (-k);
            q * g_cq.transpose() + pn * c_n + vn * g_cn.transpose()
        }
    }
}

/// dF_q/dη of [`f_q`].
fn f_q_prime(eta: f64) -> f64 {
    0.01 * (-0.3858
        + eta
            * (2.0 * 1.9159 + eta * (3.0 * -4.1615 + eta * (4.0 * 3.5064 + eta * (5.0 * -1.1873)))))
}

/// The ARS(2,3,2) stepper for [`Sm2System`], owning its buffers (allocated in `new`).
pub struct Ars232 {
    /// Full right-hand sides at the three stages, the implicit part at stage 2, the stage.
    f1: Vec<f64>,
    f2: Vec<f64>,
    f3: Vec<f64>,
    fi2: Vec<f64>,
    y: Vec<f64>,
    /// Per element (N): hγ K_e, and with S_e = C_e + hγ K_e and E_e the quarter drag
    /// Jacobian, the off-diagonal hγ (S_e + E_e) and diagonal hγ (S_e − E_e) parts.
    hk: Vec<M3>,
    ho: Vec<M3>,
    hd: Vec<M3>,
    /// Per inner node (N − 1): inverse of the eliminated diagonal block, and the forward
    /// sweep's multiplier hγ S_i D′⁻¹_{i−1}.
    dinv: Vec<M3>,
    g: Vec<M3>,
    /// Per node 0 … N: D̂ (as defined in `solve`), W; per inner node the right-hand side.
    dh: Vec<V3>,
    w: Vec<V3>,
    rhs: Vec<V3>,
}

impl Ars232 {
    /// Buffers for a cable of `n_elements` (≥ 2) and `n_states` SM2 states.
    pub fn new(n_elements: usize, n_states: usize) -> Self {
        let n = n_elements;
        Ars232 {
            f1: vec![0.0; n_states],
            f2: vec![0.0; n_states],
            f3: vec![0.0; n_states],
            fi2: vec![0.0; n_states],
            y: vec![0.0; n_states],
            hk: vec![M3::zeros(); n],
            ho: vec![M3::zeros(); n],
            hd: vec![M3::zeros(); n],
            dinv: vec![M3::zeros(); n - 1],
            g: vec![M3::zeros(); n - 1],
            dh: vec![V3::zeros(); n + 1],
            w: vec![V3::zeros(); n + 1],
            rhs: vec![V3::zeros(); n - 1],
        }
    }

    /// Element matrices at x_n and the block-Thomas factorisation of A (see `solve`).
    #[inline(always)]
    fn factor(&mut self, sys: &Sm2System, x: &[f64], ends: &EndMotion, hg: f64) {
        let p = &sys.params.cable;
        let n = p.n_elements;
        let (l0, ea, cvd, m) = (p.l0(), p.axial_stiffness, p.damping, p.node_mass());
        let k_w = 0.5 * sys.params.env.rho_water * p.drag_coefficient * p.diameter * l0;
        let node = |j: usize| -> (V3, V3) {
            if j == 0 {
                (ends.r0, ends.v0)
            } else if j == n {
                (ends.rn, ends.vn)
            } else {
                (v3(x, 6 * (j - 1) + 3), v3(x, 6 * (j - 1)))
            }
        };
        for e in 0..n {
            let ((ra, va), (rb, vb)) = (node(e), node(e + 1));
            let d = rb - ra;
            let len = d.norm();
            let q = d / len;
            let qq = q * q.transpose();
            let eps = (len - l0) / l0;
            let eps_dot = (vb - va).dot(&q) / l0;
            let taut = if eps > 0.0 { ea / l0 } else { 0.0 };
            let force = (ea * eps.max(0.0) + cvd * eps_dot).max(0.0);
            // K = (F/ℓ) I + (EA/ℓ0 − F/ℓ) q qᵀ, C = (C_vd/ℓ0) q qᵀ, S = (C + hγ K) hγ
            let fl = force / len;
            let k = M3::from_diagonal_element(fl) + qq * (taut - fl);
            // the water drag's Jacobian in the mid-point velocity, a quarter on each
            // (node, node) pair: ∂(½ f_h)/∂v_a = ¼ ∂f_h/∂v_m
            let wet = wet_fraction(ra.z, rb.z);
            let jd = if wet > 0.0 {
                let vr = (va + vb) * 0.5 - sys.fluid.current;
                drag_jacobian(&vr, &q, k_w, p.drag_model) * (0.25 * wet)
            } else {
                M3::zeros()
            };
            let s = M3::from_diagonal_element(hg * hg * fl)
                + qq * (hg * (cvd / l0) + hg * hg * (taut - fl));
            self.hk[e] = k * hg;
            self.ho[e] = s + jd * hg;
            self.hd[e] = s - jd * hg;
        }
        let mi = M3::identity() * m;
        for i in 0..n - 1 {
            // inner node i + 1, between elements i and i + 1
            let mut a = mi + self.hd[i] + self.hd[i + 1];
            if i > 0 {
                let g = self.ho[i] * self.dinv[i - 1];
                a -= g * self.ho[i];
                self.g[i] = g;
            }
            self.dinv[i] = a
                .try_inverse()
                .unwrap_or_else(|| M3::from_element(f64::NAN));
        }
    }

    /// Solve the implicit stage Y = X̂ + hγ f_I(Y) in place in `self.y` (holding X̂, its
    /// sonar rows already final) with the stage's end motion `es`, the splitting's state
    /// x_n being `x` with end motion `en`; with `keep`, f_I(Y) is written into `fi2`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn solve(
        &mut self,
        sys: &Sm2System,
        es: &EndMotion,
        x: &[f64],
        en: &EndMotion,
        hg: f64,
        keep: bool,
    ) {
        let p = &sys.params.cable;
        let n = p.n_elements;
        let m = p.node_mass();
        // End nodes: W given, D̂ = D − hγ W, so that K(D̂_o − D̂_i) + S(W_o − W_i) is the
        // element force for every node (inner nodes: D = D̂ + hγ W).
        let (w0, wn) = (es.v0 - en.v0, es.vn - en.vn);
        self.w[0] = w0;
        self.w[n] = wn;
        self.dh[0] = es.r0 - en.r0 - w0 * hg;
        self.dh[n] = es.rn - en.rn - wn * hg;
        for j in 1..n {
            let b = 6 * (j - 1) + 3;
            self.dh[j] = v3(&self.y, b) - v3(x, b);
        }
        // right-hand sides m Ŵ + hγ Σ K (D̂_o − D̂_i) + hγ S W_end, and the forward sweep
        for i in 1..n {
            let b = 6 * (i - 1);
            let wh = v3(&self.y, b) - v3(x, b);
            let mut r = wh * m
                + self.hk[i - 1] * (self.dh[i - 1] - self.dh[i])
                + self.hk[i] * (self.dh[i + 1] - self.dh[i]);
            if i == 1 {
                r += self.ho[0] * w0;
            }
            if i == n - 1 {
                r += self.ho[n - 1] * wn;
            }
            if i > 1 {
                r += self.g[i - 1] * self.rhs[i - 2];
            }
            self.rhs[i - 1] = r;
        }
        // back substitution
        for i in (1..n).rev() {
            let mut r = self.rhs[i - 1];
            if i < n - 1 {
                r += self.ho[i] * self.w[i + 1];
            }
            self.w[i] = self.dinv[i - 1] * r;
        }
        for i in 1..n {
            let b = 6 * (i - 1);
            let wi = self.w[i];
            let v = v3(x, b) + wi;
            let r = v3(&self.y, b + 3) + wi * hg;
            if keep {
                let fv = (v - v3(&self.y, b)) / hg;
                put3(&mut self.fi2, b, &fv);
                put3(&mut self.fi2, b + 3, &wi);
            }
            put3(&mut self.y, b, &v);
            put3(&mut self.y, b + 3, &r);
        }
    }

    /// One ARS(2,3,2) step of size `h` from time `t`, in place. No allocation. On AVX2 when
    /// the CPU has it: the same IEEE operations in the same order (no FMA contraction), so
    /// the results are bit for bit those of the baseline build.
    pub fn step(&mut self, sys: &mut Sm2System, t: f64, x: &mut [f64], h: f64) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.step_avx2(sys, t, x, h) };
        }
        self.step_impl(sys, t, x, h)
    }

    /// [`Ars232::step_impl`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&mut self, sys: &mut Sm2System, t: f64, x: &mut [f64], h: f64) {
        self.step_impl(sys, t, x, h)
    }

    #[inline(always)]
    fn step_impl(&mut self, sys: &mut Sm2System, t: f64, x: &mut [f64], h: f64) {
        let hg = h * GAMMA;
        let s1 = Stage::at(sys, t, x);
        let en = s1.ends();
        self.factor(sys, x, &en, hg);
        // stage 1: Y1 = x_n, f_I(Y1) = 0
        s1.rhs(sys, x, &mut self.f1);
        // stage 2: X̂2 = x + hγ f_E(Y1)
        for ((y, xi), f) in self.y.iter_mut().zip(x.iter()).zip(&self.f1) {
            *y = xi + hg * f;
        }
        let s2 = Stage::at(sys, t + hg, &self.y);
        self.solve(sys, &s2.ends(), x, &en, hg, true);
        s2.rhs(sys, &self.y, &mut self.f2);
        // stage 3: X̂3 = x + h[δ f_E1 + (1 − δ) f_E2 + (1 − γ) f_I2], f_E = f − f_I
        for (i, (y, xi)) in self.y.iter_mut().zip(x.iter()).enumerate() {
            *y = xi
                + h * (DELTA * self.f1[i]
                    + (1.0 - DELTA) * self.f2[i]
                    + (DELTA - GAMMA) * self.fi2[i]);
        }
        let s3 = Stage::at(sys, t + h, &self.y);
        self.solve(sys, &s3.ends(), x, &en, hg, false);
        s3.rhs(sys, &self.y, &mut self.f3);
        // x_{n+1} = x + h[(1 − γ) f(Y2) + γ f(Y3)] (b = (0, 1 − γ, γ) for both tableaus)
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += h * ((1.0 - GAMMA) * self.f2[i] + GAMMA * self.f3[i]);
        }
    }
}

impl Stepper<Sm2System> for Ars232 {
    fn step(&mut self, sys: &mut Sm2System, t: f64, x: &mut [f64], dt: f64) {
        Ars232::step(self, sys, t, x, dt)
    }
}

/// A run of [`Sm2System`] with [`Ars232`]: the one runner ([`Run`]: the same schedule,
/// samples, outputs and failure report as with RK4).
pub type ImexRun = Run<Sm2System, Ars232>;

/// Independent [`ImexRun`]s advanced in parallel ([`Batch`]): each trajectory bit-identical
/// to its run alone.
pub type ImexBatch = Batch<Sm2System, Ars232>;

/// The IMEX stepper's buffers for `sys`.
fn stepper(sys: &Sm2System) -> Ars232 {
    Ars232::new(sys.params.cable.n_elements, sys.dim())
}

/// An [`ImexRun`] of `sys` from `x0` over `steps` (errors as [`Run::with_stepper`]).
pub fn imex_run(sys: Sm2System, x0: &[f64], steps: Steps) -> Result<ImexRun, String> {
    let st = stepper(&sys);
    Run::with_stepper(sys, x0, steps, st)
}

/// An [`ImexBatch`]: one run per (system, initial state), on `threads` workers (0: rayon's
/// global pool).
pub fn imex_batch(
    systems: Vec<Sm2System>,
    x0s: &[&[f64]],
    steps: Steps,
    threads: usize,
) -> Result<ImexBatch, String> {
    Batch::with_steppers(systems, x0s, steps, threads, stepper)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cable::element_drag;
    use crate::cable::straight_line_state;
    use crate::{fixture, Fluid, PointPath, Sm2Out, Sm2Params};

    /// The AVX2 build of the step does the same IEEE operations in the same order as the
    /// baseline one: 200 steps of a swinging 19-element cable (two full blocks of the cable
    /// kernel and a partial one) in a current and a wind, bit for bit.
    #[test]
    fn the_step_is_the_same_bits_on_every_instruction_set() {
        let n = 19;
        let mut sys = Sm2System {
            params: Sm2Params {
                env: fixture::env(),
                cable: fixture::cable(n, 0.8, DragModel::AblowSchechter),
                sonar: fixture::sonar(),
            },
            path: PointPath::Linear {
                r0: V3::new(0.0, 0.0, -50.0),
                v: V3::new(7.0, 0.5, 0.0),
                t0: 0.0,
            },
            fluid: Fluid {
                current: V3::new(0.0, 0.3, 0.0),
                wind: V3::new(-3.0, 1.0, 0.0),
            },
            theta_w: 0.0,
            last: Sm2Out::default(),
        };
        let p = &sys.params;
        let nc = p.cable.n_states();
        let (r0, v) = sys.path.eval(0.0);
        let rn = r0 + V3::new(-0.5f64.sin(), 0.0, 0.5f64.cos()) * (p.cable.length * 1.002);
        let mut x = vec![0.0; p.n_states()];
        straight_line_state(&p.cable, &r0, &rn, &v, &mut x[..nc]);
        x[nc..nc + 3].copy_from_slice(v.as_slice());
        x[nc + 9..nc + 12].copy_from_slice((rn - p.sonar.joint).as_slice());
        let (mut a, mut b) = (x.clone(), x);
        let mut st = Ars232::new(n, a.len());
        let mut base = Ars232::new(n, b.len());
        for k in 0..200 {
            let t = k as f64 * 0.025;
            st.step(&mut sys, t, &mut a, 0.025);
            base.step_impl(&mut sys, t, &mut b, 0.025);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "step {k}");
        }
        assert!(a.iter().all(|v| v.is_finite()));
    }

    /// Law: the analytic drag Jacobian is the derivative of [`element_drag`]: against
    /// central differences (step 1e-6 m/s) within 1e-6 of the largest entry, for both
    /// drag models, flows from nearly axial to nearly normal, of either sign along q (not
    /// across v_q = 0, where the tangential drag jumps with sign v_q).
    #[test]
    fn drag_jacobian_is_the_derivative_of_the_drag() {
        let k = 37.5;
        let q = V3::new(0.3, -0.5, 0.81).normalize();
        let flows = [
            V3::new(4.0, 0.5, -1.0),
            V3::new(-0.2, 1.5, 0.3),
            q * 2.0 + V3::new(0.01, 0.02, 0.0),
            q * -1.5 + V3::new(0.3, 0.0, 0.1),
            V3::new(0.81, 0.0, -0.3).cross(&q) + q * 0.05,
        ];
        for model in [DragModel::AblowSchechter, DragModel::Normal] {
            for vr in &flows {
                let a = drag_jacobian(vr, &q, k, model);
                let h = 1e-6;
                let mut fd = M3::zeros();
                for c in 0..3 {
                    let (mut vp, mut vm) = (*vr, *vr);
                    vp[c] += h;
                    vm[c] -= h;
                    let d = (element_drag(&vp, &q, k, model) - element_drag(&vm, &q, k, model))
                        / (2.0 * h);
                    fd.set_column(c, &d);
                }
                let scale = fd.amax();
                assert!(scale > 1.0, "{model:?} {vr:?}");
                assert!(
                    (a - fd).amax() < 1e-6 * scale,
                    "{model:?} at {vr:?}: {a} against {fd}"
                );
            }
        }
        assert_eq!(
            drag_jacobian(&V3::zeros(), &q, k, DragModel::AblowSchechter),
            M3::zeros()
        );
    }
}
