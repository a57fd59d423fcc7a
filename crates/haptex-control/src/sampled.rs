//! The one discretisation rule of the controller's filters.
//!
//! Every filter (`F_V1`, `F_V2`, `F_f`) is discretised by Tustin's rule
//! `s = (2/T)(z − 1)/(z + 1)`, prewarped at its cut-off `ω_c` (so that the discrete
//! filter's response at `ω_c` equals the continuous one) when the cut-off lies below
//! 0.9·Nyquist, `0.9/(2T)`; above, prewarping is ill-conditioned (undefined at Nyquist,
//! where the paper's `F_V2` sits at `T = 1 ms`) and plain Tustin is used.
//!
//! A [`SampledFilter`] holds the continuous filter and that decision. The analysed sampled
//! loops ([`crate::design`](mod@crate::design)) take its transfer function ([`SampledFilter::tf`]) and its
//! zeros and poles ([`SampledFilter::zpk`]); the runtime controller
//! ([`crate::runtime::ForceController`]) runs its second-order sections
//! ([`SampledFilter::sos`]), built from the same discrete zeros and poles. So the loop
//! that is analysed and the loop that runs use the same discrete filter.

use crate::search::FilterSpec;
use haptex_lti::discretize::{Method, c2d};
use haptex_lti::filters::{first_order_lowpass, lowpass};
use haptex_lti::{LtiError, SosFilter, Tf, Zpk, hz_to_rad};

/// The prewarp frequency (rad/s) of a filter with this cut-off at period `dt`: the
/// cut-off itself when it lies below 0.9·Nyquist, none above.
pub fn prewarp_rad_s(cutoff_hz: f64, dt: f64) -> Option<f64> {
    (cutoff_hz < 0.9 * (0.5 / dt)).then(|| hz_to_rad(cutoff_hz))
}

/// A continuous low-pass filter and its Tustin discretisation at `dt`.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledFilter {
    continuous: Zpk,
    cutoff_hz: f64,
    dt: f64,
    prewarp_rad_s: Option<f64>,
}

impl SampledFilter {
    /// A designed filter (family, order, cut-off) sampled at `dt` seconds.
    pub fn of_spec(spec: &FilterSpec, dt: f64) -> Result<Self, LtiError> {
        let z = lowpass(spec.family, spec.order, hz_to_rad(spec.cutoff_hz))?;
        Ok(Self::new(z, spec.cutoff_hz, dt))
    }

    /// The first-order low-pass `ω_c/(s + ω_c)` (the velocity-feedback filter `F_V2`)
    /// with cut-off `cutoff_hz`, sampled at `dt` seconds.
    pub fn first_order(cutoff_hz: f64, dt: f64) -> Result<Self, LtiError> {
        Ok(Self::new(
            first_order_lowpass(hz_to_rad(cutoff_hz))?,
            cutoff_hz,
            dt,
        ))
    }

    fn new(continuous: Zpk, cutoff_hz: f64, dt: f64) -> Self {
        SampledFilter {
            continuous,
            cutoff_hz,
            dt,
            prewarp_rad_s: prewarp_rad_s(cutoff_hz, dt),
        }
    }

    /// The continuous filter.
    pub fn continuous(&self) -> &Zpk {
        &self.continuous
    }

    /// The prewarp frequency used, rad/s (`None`: plain Tustin).
    pub fn prewarp(&self) -> Option<f64> {
        self.prewarp_rad_s
    }

    /// The discrete filter as zeros, poles and gain.
    pub fn zpk(&self) -> Result<Zpk, LtiError> {
        self.continuous.c2d_tustin(self.dt, self.prewarp_rad_s)
    }

    /// The discrete filter as a transfer function (Tustin on the continuous polynomials).
    pub fn tf(&self) -> Result<Tf, LtiError> {
        c2d(
            &self.continuous.to_tf()?,
            self.dt,
            Method::Tustin {
                prewarp_rad_s: self.prewarp_rad_s,
            },
        )
    }

    /// The discrete filter as the runtime's cascade of second-order sections.
    pub fn sos(&self) -> Result<SosFilter, LtiError> {
        SosFilter::from_zpk(&self.zpk()?)
    }

    /// How the filter named `name` was discretised, for reports.
    pub fn note(&self, name: &str) -> String {
        let cutoff_hz = self.cutoff_hz;
        match self.prewarp_rad_s {
            Some(_) => format!("{name}: Tustin prewarped at {cutoff_hz:.3} Hz"),
            None => {
                let nyq = 0.5 / self.dt;
                format!(
                    "{name}: plain Tustin (cut-off {cutoff_hz:.1} Hz is too close to Nyquist {nyq:.0} Hz to prewarp)"
                )
            }
        }
    }
}
