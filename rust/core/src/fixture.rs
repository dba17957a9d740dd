//! The baseline tow parameters of `python/helitow/data/default.toml` (each number's source
//! is given there): environment, cable and sonar, as one fixture for the core's unit and
//! integration tests and benchmarks. The Python package builds its own parameters from the
//! configuration; nothing here is used at run time.

use crate::math::{M3, V3};
use crate::{CableParams, DragModel, Env, SonarParams, Surface, SurfaceKind};

/// Standard gravity [m/s²] (default.toml `[environment] gravity`).
pub const G: f64 = 9.80665;
/// Sea water [kg/m³].
pub const RHO_W: f64 = 1025.0;
/// ISA sea-level air [kg/m³].
pub const RHO_A: f64 = 1.225;

/// Baseline cable (default.toml `[cable]`).
pub const L0: f64 = 240.0;
pub const D: f64 = 0.008;
pub const M_PRIME: f64 = 0.25;
pub const EA: f64 = 3.4e6;
pub const CD: f64 = 1.5;

pub fn env() -> Env {
    Env {
        gravity: G,
        rho_air: RHO_A,
        rho_water: RHO_W,
    }
}

/// The baseline cable with `n` elements, damping ratio `zeta` and the given drag model.
pub fn cable(n: usize, zeta: f64, model: DragModel) -> CableParams {
    CableParams {
        length: L0,
        n_elements: n,
        diameter: D,
        mass_per_length: M_PRIME,
        axial_stiffness: EA,
        damping: CableParams::damping_from_ratio(zeta, L0, n, EA, M_PRIME),
        drag_coefficient: CD,
        drag_model: model,
        air_drag: true,
    }
}

/// The baseline sonar (default.toml `[sonar]`), with its five surfaces.
pub fn sonar() -> SonarParams {
    let s = |x: f64, y: f64, z: f64, area: f64, ar: f64, kind: SurfaceKind| Surface {
        position: V3::new(x, y, z),
        area,
        aspect_ratio: ar,
        kind,
    };
    let surfaces = vec![
        s(0.05, 0.2, 0.0, 0.06, 3.0, SurfaceKind::Wing),
        s(0.05, -0.2, 0.0, 0.06, 3.0, SurfaceKind::Wing),
        s(-1.096, 0.1, 0.065, 0.03, 2.67, SurfaceKind::Horizontal),
        s(-1.096, -0.1, 0.065, 0.03, 2.67, SurfaceKind::Horizontal),
        s(-1.096, 0.0, -0.225, 0.04, 2.0, SurfaceKind::Vertical),
    ];
    SonarParams::new(
        450.0,
        M3::from_diagonal(&V3::new(3.5, 150.0, 150.0)),
        0.0982,
        0.25,
        V3::new(0.0, 0.0, -0.25),
        1.0,
        0.025,
        2.0 * std::f64::consts::PI,
        0.8,
        0.35,
        0.35,
        surfaces,
    )
    .expect("baseline inertia is invertible")
}
