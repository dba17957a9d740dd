//! Shared set-up for the helicopter (SM1) integration tests: the crate's UH-60A fixture.
#![allow(unused_imports)]

pub use helitow_core::heli::fixture::*;
