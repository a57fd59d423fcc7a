//! Allocation-free runtime filters: a cascade of second-order sections, each in
//! transposed direct form II
//!
//! ```text
//! y  = b0 x + s1
//! s1 = b1 x − a1 y + s2
//! s2 = b2 x − a2 y
//! ```
//!
//! Sections are built from a discrete zpk by pairing conjugate poles (real poles two by
//! two), and giving each pole pair the nearest remaining zeros. `process` touches only the
//! preallocated state: no allocation, no branch on data.

use crate::error::{LtiError, Result};
use crate::tf::{Tf, Zpk};
use num_complex::Complex64;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
    s: [f64; 2],
}

/// A cascade of biquads.
#[derive(Clone, Debug, PartialEq)]
pub struct SosFilter {
    sections: Vec<Section>,
}

/// Group roots into factors of degree ≤ 2 with real coefficients: conjugate pairs, then
/// real roots two by two (sorted, so neighbours pair).
fn group_roots(roots: &[Complex64]) -> Vec<Vec<Complex64>> {
    let mut complex: Vec<Complex64> = roots.iter().copied().filter(|r| r.im > 0.0).collect();
    let mut real: Vec<f64> = roots.iter().filter(|r| r.im == 0.0).map(|r| r.re).collect();
    real.sort_by(|a, b| a.total_cmp(b));
    // Closest to the unit circle last, as is usual for numerical robustness.
    complex.sort_by(|a, b| {
        (1.0 - a.norm())
            .abs()
            .total_cmp(&(1.0 - b.norm()).abs())
            .reverse()
    });
    let mut groups: Vec<Vec<Complex64>> = complex.iter().map(|c| vec![*c, c.conj()]).collect();
    for ch in real.chunks(2) {
        groups.push(ch.iter().map(|&x| Complex64::new(x, 0.0)).collect());
    }
    groups
}

fn poly2(roots: &[Complex64]) -> Vec<f64> {
    match roots.len() {
        0 => vec![1.0],
        1 => vec![1.0, -roots[0].re],
        _ => {
            let (r0, r1) = (roots[0], roots[1]);
            vec![1.0, -(r0 + r1).re, (r0 * r1).re]
        }
    }
}

impl SosFilter {
    /// Build from a discrete zpk.
    pub fn from_zpk(zpk: &Zpk) -> Result<Self> {
        if zpk.dt.is_none() {
            return Err(LtiError::WrongDomain {
                what: "runtime filter",
                needs: "discrete-time",
            });
        }
        if zpk.zeros.len() > zpk.poles.len() {
            return Err(LtiError::Improper {
                what: "runtime filter",
                num_degree: zpk.zeros.len(),
                den_degree: zpk.poles.len(),
            });
        }
        let pole_groups = group_roots(&zpk.poles);
        let mut zero_groups = group_roots(&zpk.zeros);
        // Assign zero groups: pole pairs first take zero pairs (there are never more zero
        // pairs than pole pairs when the filter is proper), then single zeros fill what is
        // left; each time the nearest candidate wins.
        let mut assigned: Vec<Vec<Complex64>> = vec![Vec::new(); pole_groups.len()];
        for want in [2usize, 1] {
            for (gi, pg) in pole_groups.iter().enumerate() {
                if !assigned[gi].is_empty() || pg.len() < want {
                    continue;
                }
                let centre = pg.iter().sum::<Complex64>() / pg.len() as f64;
                let best = zero_groups
                    .iter()
                    .enumerate()
                    .filter(|(_, zg)| zg.len() == want)
                    .map(|(i, zg)| {
                        let zc = zg.iter().sum::<Complex64>() / zg.len() as f64;
                        (i, (zc - centre).norm())
                    })
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((i, _)) = best {
                    assigned[gi] = zero_groups.remove(i);
                }
            }
            if want == 2 {
                // Split left-over real zero pairs so they can fill single slots.
                let mut split = Vec::new();
                for zg in zero_groups.drain(..) {
                    if zg.len() == 2 && zg[0].im == 0.0 {
                        split.push(vec![zg[0]]);
                        split.push(vec![zg[1]]);
                    } else {
                        split.push(zg);
                    }
                }
                zero_groups = split;
            }
        }
        // Single zeros may still go into second-order sections that have room.
        for (gi, pg) in pole_groups.iter().enumerate() {
            while assigned[gi].len() < pg.len() {
                match zero_groups.iter().position(|zg| zg.len() == 1) {
                    Some(i) => {
                        let z = zero_groups.remove(i);
                        assigned[gi].extend(z);
                    }
                    None => break,
                }
            }
        }
        let mut sections = Vec::with_capacity(pole_groups.len().max(1));
        for (pg, zg) in pole_groups.iter().zip(&assigned) {
            let den = poly2(pg);
            let mut num = poly2(zg);
            // Align the numerator to the denominator degree (powers of z), then read both
            // as polynomials in z^-1.
            while num.len() < den.len() {
                num.insert(0, 0.0);
            }
            let mut b = [0.0; 3];
            let mut a = [0.0; 2];
            b[..num.len()].copy_from_slice(&num);
            for (i, &x) in den.iter().enumerate().skip(1) {
                a[i - 1] = x;
            }
            sections.push(Section { b, a, s: [0.0; 2] });
        }
        if !zero_groups.is_empty() {
            return Err(LtiError::Improper {
                what: "runtime filter (zeros could not be paired with poles)",
                num_degree: zpk.zeros.len(),
                den_degree: zpk.poles.len(),
            });
        }
        if sections.is_empty() {
            sections.push(Section {
                b: [1.0, 0.0, 0.0],
                a: [0.0, 0.0],
                s: [0.0; 2],
            });
        }
        for x in sections[0].b.iter_mut() {
            *x *= zpk.gain;
        }
        Ok(SosFilter { sections })
    }

    /// Build from a discrete transfer function.
    pub fn from_tf(tf: &Tf) -> Result<Self> {
        Self::from_zpk(&tf.to_zpk()?)
    }

    /// Build from rows `[b0, b1, b2, 1, a1, a2]` (scipy's `sos` layout).
    pub fn from_rows(rows: &[[f64; 6]]) -> Result<Self> {
        let mut sections = Vec::with_capacity(rows.len());
        for (i, r) in rows.iter().enumerate() {
            if r.iter().any(|x| !x.is_finite()) {
                return Err(LtiError::NonFinite {
                    what: "second-order section",
                    index: i,
                    value: r
                        .iter()
                        .copied()
                        .find(|x| !x.is_finite())
                        .unwrap_or(f64::NAN),
                });
            }
            if r[3] == 0.0 {
                return Err(LtiError::ZeroDenominator {
                    what: "second-order section",
                });
            }
            let a0 = r[3];
            sections.push(Section {
                b: [r[0] / a0, r[1] / a0, r[2] / a0],
                a: [r[4] / a0, r[5] / a0],
                s: [0.0; 2],
            });
        }
        Ok(SosFilter { sections })
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        self.sections.len()
    }

    /// True when there are no sections.
    pub fn is_empty(&self) -> bool {
        self.sections.is_empty()
    }

    /// Clear the state.
    pub fn reset(&mut self) {
        for s in &mut self.sections {
            s.s = [0.0; 2];
        }
    }

    /// Set the state to the steady state for a constant input `x` (no start-up transient).
    pub fn reset_to(&mut self, x: f64) {
        let mut u = x;
        for sec in &mut self.sections {
            let den = 1.0 + sec.a[0] + sec.a[1];
            let y = if den.abs() > 1e-300 {
                u * (sec.b[0] + sec.b[1] + sec.b[2]) / den
            } else {
                0.0
            };
            sec.s[1] = sec.b[2] * u - sec.a[1] * y;
            sec.s[0] = y - sec.b[0] * u;
            u = y;
        }
    }

    /// Filter one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let mut u = x;
        for sec in &mut self.sections {
            let y = sec.b[0] * u + sec.s[0];
            sec.s[0] = sec.b[1] * u - sec.a[0] * y + sec.s[1];
            sec.s[1] = sec.b[2] * u - sec.a[1] * y;
            u = y;
        }
        u
    }

    /// Response at `z = e^{jωT}` of the cascade (for checks).
    pub fn freq_z(&self, z: Complex64) -> Complex64 {
        let zi = 1.0 / z;
        self.sections
            .iter()
            .fold(Complex64::new(1.0, 0.0), |acc, s| {
                let n = s.b[0] + s.b[1] * zi + s.b[2] * zi * zi;
                let d = 1.0 + s.a[0] * zi + s.a[1] * zi * zi;
                acc * n / d
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::{Method, c2d};
    use crate::filters::{Family, lowpass};

    #[test]
    fn cascade_equals_transfer_function() {
        let f = lowpass(
            Family::Chebyshev1 { ripple_db: 1.0 },
            3,
            2.0 * 59.6 * std::f64::consts::PI,
        )
        .expect("design")
        .to_tf()
        .expect("tf");
        let d = c2d(
            &f,
            1e-3,
            Method::Tustin {
                prewarp_rad_s: None,
            },
        )
        .expect("c2d");
        let sos = SosFilter::from_tf(&d).expect("sos");
        for &w in &[1.0, 100.0, 1000.0, 3000.0] {
            let z = Complex64::from_polar(1.0, w * 1e-3);
            assert!((sos.freq_z(z) - d.eval(z)).norm() < 1e-10);
        }
    }

    #[test]
    fn reset_to_gives_steady_state() {
        let f = lowpass(Family::Butterworth, 4, 100.0)
            .expect("design")
            .to_tf()
            .expect("tf");
        let d = c2d(&f, 1e-3, Method::Zoh).expect("c2d");
        let mut sos = SosFilter::from_tf(&d).expect("sos");
        sos.reset_to(2.0);
        for _ in 0..10 {
            assert!((sos.process(2.0) - 2.0).abs() < 1e-9);
        }
    }
}
