//! Sub-model SM2: cable + sonar, driven by the suspension point's position and velocity.
//!
//! State: the 6(N−1) cable states followed by the 12 sonar states.
use crate::cable::{cable_rhs, CableEnds, CableLoads, CableParams, Env, Fluid};
use crate::math::V3;
use crate::path::PointPath;
use crate::rk4::OdeSystem;
use crate::sonar::{sonar_kinematics, sonar_rhs_kin, SonarKin, SonarParams};

#[derive(Debug, Clone)]
pub struct Sm2Params {
    pub env: Env,
    pub cable: CableParams,
    pub sonar: SonarParams,
}

impl Sm2Params {
    pub fn n_states(&self) -> usize {
        self.cable.n_states() + 12
    }
}

/// SM2 inputs (13 numbers in the flat form: r0, v0, current, wind, θ_w).
#[derive(Debug, Clone, Copy)]
pub struct Sm2Input {
    /// Suspension-point position, NED [m].
    pub r0: V3,
    /// Suspension-point velocity, NED [m/s].
    pub v0: V3,
    pub fluid: Fluid,
    /// Wing incidence [rad].
    pub theta_w: f64,
}

impl Sm2Input {
    pub fn from_slice(u: &[f64]) -> Self {
        Sm2Input {
            r0: V3::new(u[0], u[1], u[2]),
            v0: V3::new(u[3], u[4], u[5]),
            fluid: Fluid {
                current: V3::new(u[6], u[7], u[8]),
                wind: V3::new(u[9], u[10], u[11]),
            },
            theta_w: u[12],
        }
    }
}

/// Outputs of one SM2 evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sm2Out {
    /// Loads of the cable: `top` is the force on the suspension point (NED, N), `bottom`
    /// the tension applied to the sonar joint.
    pub cable: CableLoads,
}

/// SM2 right-hand side. No allocation.
pub fn sm2_rhs(x: &[f64], inp: &Sm2Input, p: &Sm2Params, dx: &mut [f64]) -> Sm2Out {
    sm2_rhs_with(p.cable.n_states(), x, inp, p, dx, |xc, ends, dxc| {
        cable_rhs(xc, ends, &inp.fluid, &p.cable, &p.env, dxc)
    })
}

/// SM2's right-hand side around a cable block of `nc` states whose right-hand side is
/// `cable(x_cable, ends, dx_cable)` (the fixed cable, or a winch's): the sonar's joint
/// motion gives the cable's bottom end, the cable's bottom load drives the sonar.
pub fn sm2_rhs_with(
    nc: usize,
    x: &[f64],
    inp: &Sm2Input,
    p: &Sm2Params,
    dx: &mut [f64],
    cable: impl FnOnce(&[f64], &CableEnds, &mut [f64]) -> CableLoads,
) -> Sm2Out {
    let kin = sonar_kinematics(&x[nc..], &p.sonar);
    sm2_rhs_kin(nc, x, inp, &kin, p, dx, cable)
}

/// [`sm2_rhs_with`] with the sonar's [`SonarKin`] at `x` given (bit-identical; for a
/// stepper that needs the joint's motion itself, [`crate::imex`]).
pub fn sm2_rhs_kin(
    nc: usize,
    x: &[f64],
    inp: &Sm2Input,
    kin: &SonarKin,
    p: &Sm2Params,
    dx: &mut [f64],
    cable: impl FnOnce(&[f64], &CableEnds, &mut [f64]) -> CableLoads,
) -> Sm2Out {
    let (xc, xs) = x.split_at(nc);
    let (dxc, dxs) = dx.split_at_mut(nc);
    let ends = CableEnds {
        r0: inp.r0,
        v0: inp.v0,
        rn: kin.joint_r,
        vn: kin.joint_v,
    };
    let loads = cable(xc, &ends, dxc);
    sonar_rhs_kin(
        xs,
        kin,
        &loads.bottom,
        &inp.fluid.current,
        inp.theta_w,
        &p.sonar,
        &p.env,
        dxs,
    );
    Sm2Out { cable: loads }
}

/// SM2 with a prescribed suspension-point path, for forward simulation.
pub struct Sm2System {
    pub params: Sm2Params,
    pub path: PointPath,
    pub fluid: Fluid,
    pub theta_w: f64,
    pub last: Sm2Out,
}

impl Sm2System {
    pub fn input_at(&self, t: f64) -> Sm2Input {
        let (r0, v0) = self.path.eval(t);
        Sm2Input {
            r0,
            v0,
            fluid: self.fluid,
            theta_w: self.theta_w,
        }
    }
}

impl OdeSystem for Sm2System {
    fn dim(&self) -> usize {
        self.params.n_states()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let inp = self.input_at(t);
        self.last = sm2_rhs(x, &inp, &self.params, dx);
    }
}
