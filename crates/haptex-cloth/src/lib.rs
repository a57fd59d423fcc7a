//! # haptex-cloth — fabrics for HAPTEX
//!
//! - [`fabric`]: the KES-F fabric library (`haptex-fabric/1` files with provenance for
//!   every value; shipped files embedded, user folder, CSV import), validated on load.
//! - [`units`]: KES-F units to SI, by named functions.
//! - [`material`]: the material laws built from the KES-F parameters — nonlinear
//!   anisotropic tensile curves with the unloading loss RT, shear and bending with their
//!   hysteresis (Jenkins elements), compression for the contact layer.
//! - [`kes`]: virtual KES-F tests that read the parameters back from the simulated curves,
//!   and the Peirce cantilever.
//!
//! - [`lsm`]: the large-scale cloth model — the whole cloth on its stand at 25 Hz,
//!   implicit Euler solved by L-BFGS on the constant projective-dynamics matrix.
//! - [`meshkes`]: virtual KES-F tests (tensile, Peirce cantilever) on the LSM's mesh.

mod estimate;
pub mod fabric;
pub mod kes;
pub mod lsm;
pub mod material;
pub mod meshkes;
pub mod units;

pub use fabric::{Fabric, FabricError, Library};
pub use material::Material;
