//! Analog low-pass filter design by family, order and cut-off.
//!
//! Prototypes are built in zero–pole–gain form with cut-off 1 rad/s and then scaled
//! `s → s/ω_c`. Cut-off conventions are scipy's:
//! - Butterworth: `|H(jω_c)| = −3.01 dB`; poles `p_m = −exp(jπ m/(2N))`, `m = −N+1, −N+3, …, N−1`.
//! - Chebyshev I (ripple `r_p` dB): `ω_c` is the edge of the ripple band.
//!   `ε = √(10^{r_p/10} − 1)`, `μ = asinh(1/ε)/N`, `p_m = −sinh(μ + jπ m/(2N))`;
//!   the gain is `Π(−p)` (divided by `√(1+ε²)` for even `N`).
//! - Chebyshev II (stop-band attenuation `r_s` dB): `ω_c` is where the stop band starts
//!   (the gain first reaches `−r_s`). Zeros at `j / sin(π m/(2N))`, poles the inverse of the
//!   Chebyshev-I-like poles built from `ε = 1/√(10^{r_s/10} − 1)`.
//! - Bessel: poles of the reverse Bessel polynomial `θ_N(s) = Σ (2N−k)! / (2^{N−k} k! (N−k)!) s^k`,
//!   normalised by phase (scipy's default: the phase asymptote of a Butterworth; the poles
//!   are scaled by `θ_N(0)^{−1/N}`), by magnitude (−3 dB at `ω_c`) or by delay (group delay
//!   `1/ω_c` at DC).
//! - Elliptic (ripple `r_p`, attenuation `r_s`): `ω_c` is the edge of the ripple band. The
//!   selectivity `m` solves the degree equation for the discrimination
//!   `m1 = ε_p²/(10^{r_s/10} − 1)`; zeros at `j/(√m sn(u_j K/N, m))`; poles from Jacobi
//!   functions at `v0 = K(m) F(atan(1/ε_p) | 1 − m1) / (N K(m1))`.

use crate::error::{LtiError, Result, positive};
use crate::poly::Poly;
use crate::special::{ellipdeg, ellipf, ellipj, ellipk};
use crate::tf::Zpk;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Highest order the designers accept.
pub const MAX_ORDER: usize = 24;

/// Bessel normalisation, as scipy's `norm` argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BesselNorm {
    /// Phase asymptote matches the Butterworth of the same order (scipy's default).
    Phase,
    /// −3 dB at the cut-off.
    Mag,
    /// Group delay `1/ω_c` at DC.
    Delay,
}

/// A low-pass filter family with its shape parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "family", rename_all = "snake_case")]
pub enum Family {
    /// Maximally flat.
    Butterworth,
    /// Equiripple pass band of `ripple_db`.
    Chebyshev1 {
        /// Pass-band ripple, dB.
        ripple_db: f64,
    },
    /// Equiripple stop band at `stop_db` below the pass band.
    Chebyshev2 {
        /// Minimum stop-band attenuation, dB.
        stop_db: f64,
    },
    /// Maximally flat group delay.
    Bessel {
        /// Normalisation of the cut-off.
        norm: BesselNorm,
    },
    /// Equiripple in both bands.
    Elliptic {
        /// Pass-band ripple, dB.
        ripple_db: f64,
        /// Minimum stop-band attenuation, dB.
        stop_db: f64,
    },
}

impl Family {
    /// A short name: `butterworth`, `chebyshev1`, `chebyshev2`, `bessel`, `elliptic`.
    pub fn name(&self) -> &'static str {
        match self {
            Family::Butterworth => "butterworth",
            Family::Chebyshev1 { .. } => "chebyshev1",
            Family::Chebyshev2 { .. } => "chebyshev2",
            Family::Bessel { .. } => "bessel",
            Family::Elliptic { .. } => "elliptic",
        }
    }

    /// Pass-band ripple if the family has one.
    pub fn ripple_db(&self) -> Option<f64> {
        match *self {
            Family::Chebyshev1 { ripple_db } | Family::Elliptic { ripple_db, .. } => {
                Some(ripple_db)
            }
            _ => None,
        }
    }

    /// Stop-band attenuation if the family has one.
    pub fn stop_db(&self) -> Option<f64> {
        match *self {
            Family::Chebyshev2 { stop_db } | Family::Elliptic { stop_db, .. } => Some(stop_db),
            _ => None,
        }
    }

    fn validate(&self) -> Result<()> {
        let check = |what: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(LtiError::InvalidParameter {
                    what,
                    value: v,
                    why: "it must be finite and > 0 dB",
                })
            }
        };
        match *self {
            Family::Chebyshev1 { ripple_db } => check("ripple_db", ripple_db),
            Family::Chebyshev2 { stop_db } => check("stop_db", stop_db),
            Family::Elliptic { ripple_db, stop_db } => {
                check("ripple_db", ripple_db)?;
                check("stop_db", stop_db)?;
                if stop_db <= ripple_db {
                    return Err(LtiError::InvalidParameter {
                        what: "stop_db",
                        value: stop_db,
                        why: "the stop-band attenuation must exceed the pass-band ripple",
                    });
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

fn check_order(order: usize) -> Result<()> {
    if order == 0 || order > MAX_ORDER {
        Err(LtiError::InvalidOrder {
            order,
            max: MAX_ORDER,
        })
    } else {
        Ok(())
    }
}

/// The normalised prototype (cut-off 1 rad/s) in zpk form.
pub fn prototype(family: Family, order: usize) -> Result<Zpk> {
    check_order(order)?;
    family.validate()?;
    let n = order;
    let nf = n as f64;
    let ms: Vec<f64> = (0..n).map(|i| -(nf) + 1.0 + 2.0 * i as f64).collect();
    let zpk = match family {
        Family::Butterworth => {
            let p: Vec<Complex64> = ms
                .iter()
                .map(|&m| -Complex64::from_polar(1.0, PI * m / (2.0 * nf)))
                .collect();
            Zpk::new(vec![], p, 1.0, None)
        }
        Family::Chebyshev1 { ripple_db } => {
            let eps = (10f64.powf(0.1 * ripple_db) - 1.0).sqrt();
            let mu = (1.0 / eps).asinh() / nf;
            let p: Vec<Complex64> = ms
                .iter()
                .map(|&m| -(Complex64::new(mu, PI * m / (2.0 * nf))).sinh())
                .collect();
            let mut k = prod_neg(&p).re;
            if n.is_multiple_of(2) {
                k /= (1.0 + eps * eps).sqrt();
            }
            Zpk::new(vec![], p, k, None)
        }
        Family::Chebyshev2 { stop_db } => {
            let de = 1.0 / (10f64.powf(0.1 * stop_db) - 1.0).sqrt();
            let mu = (1.0 / de).asinh() / nf;
            let zm: Vec<f64> = ms.iter().copied().filter(|m| *m != 0.0).collect();
            let z: Vec<Complex64> = zm
                .iter()
                .map(|&m| -(Complex64::new(0.0, 1.0) / (m * PI / (2.0 * nf)).sin()).conj())
                .collect();
            let p: Vec<Complex64> = ms
                .iter()
                .map(|&m| {
                    let b = -Complex64::from_polar(1.0, PI * m / (2.0 * nf));
                    let q = Complex64::new(mu.sinh() * b.re, mu.cosh() * b.im);
                    1.0 / q
                })
                .collect();
            let k = (prod_neg(&p) / prod_neg(&z)).re;
            Zpk::new(z, p, k, None)
        }
        Family::Bessel { norm } => bessel_prototype(n, norm)?,
        Family::Elliptic { ripple_db, stop_db } => elliptic_prototype(n, ripple_db, stop_db),
    };
    Ok(zpk)
}

fn prod_neg(v: &[Complex64]) -> Complex64 {
    v.iter().fold(Complex64::new(1.0, 0.0), |acc, x| acc * (-x))
}

/// Coefficients (descending) of the reverse Bessel polynomial of order `n`.
pub fn reverse_bessel_poly(n: usize) -> Poly {
    // a_k = (2n−k)! / (2^(n−k) k! (n−k)!), computed by the ratio a_{k}/a_{k+1}.
    let mut asc = vec![0.0; n + 1];
    asc[n] = 1.0;
    for k in (0..n).rev() {
        // a_k / a_{k+1} = (2n−k) (k+1) / (2 (n−k))
        let kf = k as f64;
        let nf = n as f64;
        asc[k] = asc[k + 1] * (2.0 * nf - kf) * (kf + 1.0) / (2.0 * (nf - kf));
    }
    asc.reverse();
    Poly::new(asc)
}

fn bessel_prototype(n: usize, norm: BesselNorm) -> Result<Zpk> {
    let theta = reverse_bessel_poly(n);
    let p = theta.roots()?;
    let a_last = theta.coeff_of_power(0);
    match norm {
        BesselNorm::Delay => Ok(Zpk::new(vec![], p, a_last, None)),
        BesselNorm::Phase => {
            let f = a_last.powf(-1.0 / n as f64);
            let p = p.into_iter().map(|x| x * f).collect();
            Ok(Zpk::new(vec![], p, 1.0, None))
        }
        BesselNorm::Mag => {
            // Start from the phase-normalised prototype and find the frequency where the
            // magnitude is −3 dB (exactly 1/√2 as scipy); rescale so it falls at 1 rad/s.
            let f = a_last.powf(-1.0 / n as f64);
            let pp: Vec<Complex64> = p.into_iter().map(|x| x * f).collect();
            let proto = Zpk::new(vec![], pp.clone(), 1.0, None);
            let target = 1.0 / 2f64.sqrt();
            let g = |w: f64| proto.freq(w).norm() - target;
            let (mut lo, mut hi) = (1e-3_f64, 1e3_f64);
            for _ in 0..200 {
                let mid = (lo * hi).sqrt();
                if g(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let w3 = (lo * hi).sqrt();
            let p: Vec<Complex64> = pp.into_iter().map(|x| x / w3).collect();
            let k = prod_neg(&p).re;
            Ok(Zpk::new(vec![], p, k, None))
        }
    }
}

fn elliptic_prototype(n: usize, rp: f64, rs: f64) -> Zpk {
    let j = Complex64::new(0.0, 1.0);
    if n == 1 {
        let p = -(1.0 / (10f64.powf(0.1 * rp) - 1.0)).sqrt();
        return Zpk::new(vec![], vec![Complex64::new(p, 0.0)], -p, None);
    }
    let eps_sq = 10f64.powf(0.1 * rp) - 1.0;
    let eps = eps_sq.sqrt();
    let ck1_sq = eps_sq / (10f64.powf(0.1 * rs) - 1.0);
    let k_m1 = ellipk(ck1_sq);
    let m = ellipdeg(n, ck1_sq);
    let capk = ellipk(m);
    let js: Vec<f64> = ((1 - n % 2)..n).step_by(2).map(|x| x as f64).collect();
    let sn_cn_dn: Vec<(f64, f64, f64)> = js
        .iter()
        .map(|&jj| ellipj(jj * capk / n as f64, m))
        .collect();
    let mut zeros = Vec::new();
    for &(s, _, _) in &sn_cn_dn {
        if s.abs() > 1e-14 {
            let z = j * (1.0 / (m.sqrt() * s));
            zeros.push(z);
            zeros.push(z.conj());
        }
    }
    let r = ellipf((1.0 / eps).atan(), 1.0 - ck1_sq);
    let v0 = capk * r / (n as f64 * k_m1);
    let (sv, cv, dv) = ellipj(v0, 1.0 - m);
    let mut poles = Vec::new();
    for &(s, c, d) in &sn_cn_dn {
        let p = -(Complex64::new(c * d * sv * cv, 0.0) + j * (s * dv)) / (1.0 - (d * sv).powi(2));
        if p.im.abs() > 1e-14 * p.norm() {
            poles.push(p);
            poles.push(p.conj());
        } else {
            poles.push(Complex64::new(p.re, 0.0));
        }
    }
    let mut k = (prod_neg(&poles) / prod_neg(&zeros)).re;
    if n.is_multiple_of(2) {
        k /= (1.0 + eps_sq).sqrt();
    }
    Zpk::new(zeros, poles, k, None)
}

/// Design an analog low-pass filter with cut-off `cutoff_rad_s` (scipy conventions, see
/// the module docs).
pub fn lowpass(family: Family, order: usize, cutoff_rad_s: f64) -> Result<Zpk> {
    if !(cutoff_rad_s.is_finite() && cutoff_rad_s > 0.0) {
        return Err(LtiError::InvalidFrequency {
            what: "cutoff_rad_s",
            value: cutoff_rad_s,
            why: "a cut-off must be finite and > 0",
        });
    }
    Ok(prototype(family, order)?.lowpass_to_lowpass(cutoff_rad_s))
}

/// First-order low-pass `ω_c/(s + ω_c)`.
pub fn first_order_lowpass(cutoff_rad_s: f64) -> Result<Zpk> {
    let wc = positive("cutoff_rad_s", cutoff_rad_s)?;
    Ok(Zpk::new(vec![], vec![Complex64::new(-wc, 0.0)], wc, None))
}

/// Design a filter for a sampled system: the cut-off is checked against Nyquist.
pub fn lowpass_below_nyquist(
    family: Family,
    order: usize,
    cutoff_rad_s: f64,
    dt: f64,
) -> Result<Zpk> {
    let dt = positive("sample time dt", dt)?;
    let nyq = PI / dt;
    if cutoff_rad_s >= nyq {
        return Err(LtiError::InvalidFrequency {
            what: "cutoff_rad_s",
            value: cutoff_rad_s,
            why: "a cut-off must lie below the Nyquist frequency π/dt",
        });
    }
    lowpass(family, order, cutoff_rad_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn butterworth_is_3db_at_cutoff() {
        for n in 1..=8 {
            let f = lowpass(Family::Butterworth, n, 10.0).expect("design");
            let g = 20.0 * f.freq(10.0).norm().log10();
            assert!((g + 3.0103).abs() < 1e-3, "order {n}: {g}");
        }
    }

    #[test]
    fn chebyshev1_edge_of_ripple_band() {
        for n in 1..=8 {
            let f = lowpass(Family::Chebyshev1 { ripple_db: 1.0 }, n, 3.0).expect("design");
            let g = 20.0 * f.freq(3.0).norm().log10();
            assert!((g + 1.0).abs() < 1e-9, "order {n}: {g}");
        }
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(matches!(
            lowpass(Family::Butterworth, 0, 1.0),
            Err(LtiError::InvalidOrder { order: 0, .. })
        ));
        assert!(lowpass(Family::Butterworth, 2, 0.0).is_err());
        assert!(lowpass(Family::Butterworth, 2, f64::NAN).is_err());
        assert!(lowpass(Family::Chebyshev1 { ripple_db: -1.0 }, 2, 1.0).is_err());
        assert!(
            lowpass(
                Family::Elliptic {
                    ripple_db: 3.0,
                    stop_db: 2.0
                },
                2,
                1.0
            )
            .is_err()
        );
        assert!(lowpass_below_nyquist(Family::Butterworth, 2, 4000.0, 1e-3).is_err());
    }
}
