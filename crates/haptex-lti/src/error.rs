//! Typed errors of the LTI toolkit. Every variant names the offending value.

use thiserror::Error;

/// Errors returned by `haptex-lti`. No function of this crate panics on bad input; it
/// returns one of these instead.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LtiError {
    /// A filter order of zero (or beyond what the designer supports).
    #[error("filter order {order} is invalid: it must be between 1 and {max}")]
    InvalidOrder { order: usize, max: usize },
    /// A frequency that must be positive and finite (and below Nyquist where that applies).
    #[error("{what} = {value} is invalid: {why}")]
    InvalidFrequency {
        what: &'static str,
        value: f64,
        why: &'static str,
    },
    /// Any other parameter outside its domain (ripple, attenuation, sample time, gain).
    #[error("{what} = {value} is invalid: {why}")]
    InvalidParameter {
        what: &'static str,
        value: f64,
        why: &'static str,
    },
    /// A denominator that is identically zero.
    #[error("the denominator of {what} is the zero polynomial")]
    ZeroDenominator { what: &'static str },
    /// A coefficient that is NaN or infinite.
    #[error("{what} has a non-finite coefficient {value} at index {index}")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    /// Combining systems with different sample times (or continuous with discrete).
    #[error("sample times differ: {left:?} vs {right:?}")]
    SampleTimeMismatch {
        left: Option<f64>,
        right: Option<f64>,
    },
    /// An improper transfer function where a proper one is required.
    #[error("{what} is improper (numerator degree {num_degree} > denominator degree {den_degree})")]
    Improper {
        what: &'static str,
        num_degree: usize,
        den_degree: usize,
    },
    /// A numerical routine that did not converge.
    #[error("{what} did not converge")]
    NoConvergence { what: &'static str },
    /// An operation that needs a discrete-time (or continuous-time) system got the other.
    #[error("{what} needs a {needs} system")]
    WrongDomain {
        what: &'static str,
        needs: &'static str,
    },
    /// A search found nothing (for example, no frequency where a filter reaches a lag).
    #[error("{what}")]
    NotFound { what: String },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, LtiError>;

/// Check that `value` is finite and strictly positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(LtiError::InvalidParameter {
            what,
            value,
            why: "it must be finite and > 0",
        })
    }
}

/// Check a slice of coefficients for NaN and infinity.
pub(crate) fn finite_all(what: &'static str, c: &[f64]) -> Result<()> {
    match c.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(LtiError::NonFinite {
            what,
            index,
            value: c[index],
        }),
        None => Ok(()),
    }
}
