//! # haptex-cloth — the cloth of HAPTEX
//!
//! - [`lsm`]: the large-scale cloth model — the whole cloth on its stand at 25 Hz,
//!   implicit Euler solved by L-BFGS on the constant projective-dynamics matrix.
//! - [`meshkes`]: virtual KES-F tests (tensile, shear, pure bending, Peirce cantilever)
//!   on the LSM's mesh.
//!
//! The fabrics and their material laws come from [`haptex_fabric`].

pub mod lsm;
pub mod meshkes;
pub mod study;
