//! helitow-core: the physics of a helicopter towing a submerged sonar on an elastic cable.
//!
//! Right-hand sides work on slices and parameter structs and never allocate; a fixed-step
//! RK4 ([`rk4::Rk4`]) advances any [`rk4::OdeSystem`] many steps per call. No Python here:
//! the `helitow-python` crate only converts.
//!
//! Frames: inertial NED (x north, y east, z down; sea surface z = 0), body axes x forward,
//! y right, z down. SI units.

pub mod cable;
pub mod config;
pub mod coupled;
pub mod fixture;
pub mod heli;
pub mod imex;
pub mod math;
pub mod path;
pub mod rk4;
pub mod sim;
pub mod sm2;
pub mod sonar;
pub mod states;
pub mod winch;

pub use cable::{CableEnds, CableLoads, CableParams, CableSystem, DragModel, Env, Fluid};
pub use path::PointPath;
pub use rk4::{NonFinite, OdeSystem, Rk4};
pub use sm2::{Sm2Input, Sm2Out, Sm2Params, Sm2System};
pub use sonar::{SonarParams, SonarSystem, Surface, SurfaceKind};
