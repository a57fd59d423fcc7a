//! Typed errors of the LTI toolkit. Every variant names the offending value.

use thiserror::Error;

/// Errors returned by `haptex-lti`. No function of this crate panics on bad input; it
/// returns one of these instead.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum LtiError {
    /// A filter order of zero (or beyond what the designer supports).
    #[error("filter order {order} is invalid: it must be between 1 and {max}")]
    InvalidOrder {
        /// The order asked for.
        order: usize,
        /// The largest order supported.
        max: usize,
    },
    /// A frequency that must be positive and finite (and below Nyquist where that applies).
    #[error("{what} = {value} is invalid: {why}")]
    InvalidFrequency {
        /// The quantity's name.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    /// Any other parameter outside its domain (ripple, attenuation, sample time, gain).
    #[error("{what} = {value} is invalid: {why}")]
    InvalidParameter {
        /// The quantity's name.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    /// A denominator that is identically zero.
    #[error("the denominator of {what} is the zero polynomial")]
    ZeroDenominator {
        /// The system whose denominator it is.
        what: &'static str,
    },
    /// A coefficient that is NaN or infinite.
    #[error("{what} has a non-finite coefficient {value} at index {index}")]
    NonFinite {
        /// The polynomial or system.
        what: &'static str,
        /// Index of the coefficient.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Combining systems with different sample times (or continuous with discrete).
    #[error("sample times differ: {left:?} vs {right:?}")]
    SampleTimeMismatch {
        /// Sample time of the left operand, s (`None`: continuous).
        left: Option<f64>,
        /// Sample time of the right operand, s (`None`: continuous).
        right: Option<f64>,
    },
    /// An improper transfer function where a proper one is required.
    #[error("{what} is improper (numerator degree {num_degree} > denominator degree {den_degree})")]
    Improper {
        /// The system.
        what: &'static str,
        /// Degree of its numerator.
        num_degree: usize,
        /// Degree of its denominator.
        den_degree: usize,
    },
    /// A numerical routine that did not converge.
    #[error("{what} did not converge")]
    NoConvergence {
        /// The routine.
        what: &'static str,
    },
    /// An operation that needs a discrete-time (or continuous-time) system got the other.
    #[error("{what} needs a {needs} system")]
    WrongDomain {
        /// The operation.
        what: &'static str,
        /// The domain it needs ("discrete-time" or "continuous-time").
        needs: &'static str,
    },
    /// A search found nothing (for example, no frequency where a filter reaches a lag).
    #[error("{what}")]
    NotFound {
        /// What was searched for, and where.
        what: String,
    },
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
