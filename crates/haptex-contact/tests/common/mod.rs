//! Shared helpers of the integration tests (a module, not a test binary of its own).
#![allow(dead_code, missing_docs, clippy::unwrap_used)]

use haptex_contact::{ContactInput, Fingertip, FingertipParams};
use haptex_fabric::{Fabric, Library};

pub fn fabric(name: &str) -> Fabric {
    Library::embedded().unwrap().get(name).unwrap()
}

pub fn fingertip(name: &str, p: FingertipParams) -> Fingertip {
    Fingertip::new(p, &fabric(name)).unwrap()
}

/// Straight down.
pub const DOWN: [f64; 3] = [0.0, 0.0, -1.0];

/// The scripted 2 s press and rub of the determinism and allocation tests at tick `k`:
/// approach over 0.3 s, press, rub ±8 mm at 0.5 Hz in x and a little in y, lift at 1.8 s.
pub fn press_rub(k: usize) -> ContactInput {
    let t = k as f64 * 1e-3;
    let depth = 5e-3;
    let z = if t < 0.3 {
        depth + 1.5e-3 - 2.5e-3 * t / 0.3
    } else if t < 1.8 {
        depth - 1.0e-3 + 0.3e-3 * (std::f64::consts::TAU * 2.0 * t).sin()
    } else {
        depth - 1.0e-3 + 3e-3 * (t - 1.8) / 0.2
    };
    let ph = std::f64::consts::TAU * 0.5 * (t - 0.3).max(0.0);
    ContactInput {
        t_s: t,
        dt_s: 1e-3,
        bone: [8e-3 * ph.sin(), 2e-3 * (2.0 * ph).sin(), z],
        normal: DOWN,
    }
}
