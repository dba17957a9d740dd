//! Shared set-up for the integration tests: the crate's baseline fixture
//! (`helitow_core::fixture`, the numbers of `python/helitow/data/default.toml`) and small
//! helpers.
//!
//! Every test binary includes this module with `mod common;` and uses only part of it.
#![allow(dead_code)]
#![allow(unused_imports)]

pub use helitow_core::fixture::*;
use helitow_core::math::V3;

/// Submerged weight per unit length of the baseline cable, (m′ − ρ_w A) g [N/m].
pub fn submerged_weight_per_length() -> f64 {
    (M_PRIME - RHO_W * std::f64::consts::PI * D * D / 4.0) * G
}

/// Node j (0 … N) position of a cable state with given end points.
pub fn node_pos(x: &[f64], r0: &V3, rn: &V3, n: usize, j: usize) -> V3 {
    if j == 0 {
        *r0
    } else if j == n {
        *rn
    } else {
        let b = 6 * (j - 1);
        V3::new(x[b + 3], x[b + 4], x[b + 5])
    }
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
