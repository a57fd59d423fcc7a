//! Typed errors of the contact blocks. Every message names the offending value and where
//! it came from (the parameter's block and field, the input field, or the fabric file and
//! its KES-F key).

use thiserror::Error;

/// What went wrong in a contact block.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ContactError {
    /// A parameter is outside its physical range.
    #[error("{block}.{name} = {value}: must be {range}")]
    Param {
        /// Parameter block (`pad`, `friction`, `stand`).
        block: &'static str,
        /// Field name, with its unit suffix.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        range: &'static str,
    },
    /// A fabric's KES-F values cannot make a contact layer.
    #[error("fabric {fabric:?} ({origin}): {key} = {value}: {why}")]
    Fabric {
        /// Fabric name.
        fabric: String,
        /// Where the fabric was loaded from.
        origin: String,
        /// KES-F key.
        key: &'static str,
        /// The value in the file.
        value: f64,
        /// Why it is unusable.
        why: &'static str,
    },
    /// An input is NaN or infinite.
    #[error("contact input {field} = {value}: must be finite")]
    NonFinite {
        /// Input field (`bone.z`, `normal.x`, `t_s`, ...).
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The tick length is zero, negative or not finite.
    #[error("contact input dt_s = {value} s: must be finite and > 0")]
    Dt {
        /// The value given, s.
        value: f64,
    },
    /// The rigid phalanx is below the stand's surface.
    #[error("contact input bone.z = {z} m: the phalanx is below the stand (z < 0)")]
    BelowStand {
        /// Height of the phalanx's lowest point above the stand, m.
        z: f64,
    },
    /// The pad's face normal is not a unit vector.
    #[error("contact input normal = [{x}, {y}, {z}]: length {len} is not 1 (within 1e-6)")]
    NormalLength {
        /// x component.
        x: f64,
        /// y component.
        y: f64,
        /// z component.
        z: f64,
        /// Its length.
        len: f64,
    },
    /// The pad's face does not point at the stand (more than 60° away from straight down).
    #[error("contact input normal.z = {z}: the pad must face the stand (normal.z <= -0.5)")]
    NotFacing {
        /// z component of the pad normal.
        z: f64,
    },
}
