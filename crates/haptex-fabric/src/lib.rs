//! # haptex-fabric — the KES-F fabric domain of HAPTEX
//!
//! - [`fabric`]: the KES-F fabric library (`haptex-fabric/1` files with provenance for
//!   every value; shipped files embedded, user folder, CSV import), validated on load.
//! - [`key`]: the 18 KES-F parameters as a type ([`KesKey`]), the validated set of a
//!   fabric's values, the directions warp and weft ([`Direction`]).
//! - [`units`]: KES-F units to SI, by named functions.
//! - [`material`]: the material laws built from the KES-F parameters — nonlinear
//!   anisotropic tensile curves with the unloading loss RT, shear and bending with their
//!   hysteresis (Jenkins elements), compression for the contact layer.
//! - [`kes`]: virtual KES-F tests that read the parameters back from the simulated curves,
//!   and the Peirce cantilever.

mod estimate;
pub mod fabric;
mod import;
pub mod kes;
pub mod key;
pub mod material;
pub mod units;

pub use fabric::{Fabric, FabricError, Library};
pub use key::{Direction, KesKey};
pub use material::Material;
