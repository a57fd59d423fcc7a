//! # haptex-control — dimensioning of the HAPTEX explicit force controller
//!
//! Paper Sec. 5 as a procedure: the velocity-loop filter search ([`search`]), the velocity
//! and force loops of Fig. 6 with their margins, bandwidths, static error and zero-force
//! disturbance, the same loops as they run sampled at 1 kHz, and a robustness sweep over
//! users ([`design`]); and the paper's own numbers to compare with ([`paper`]).

pub mod campaign;
pub mod design;
pub mod fieldtest;
pub mod paper;
pub mod params;
pub mod runtime;
pub mod sampled;
pub mod search;

pub use design::{Design, DesignError, DesignKind, DesignOptions, design};
