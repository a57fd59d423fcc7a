//! Discretisation and time responses.
//!
//! - **Tustin** (bilinear): `s = c (z − 1)/(z + 1)` with `c = 2/T`, or with prewarping at
//!   `ω_w`, `c = ω_w / tan(ω_w T/2)` so that the discrete response equals the continuous one
//!   exactly at `ω_w`. Applied to the zpk form, a root `r` maps to `(c + r)/(c − r)`, every
//!   excess pole adds a zero at `z = −1`, and the gain becomes `k Π(c − z_i)/Π(c − p_i)`.
//! - **Zero-order hold**: for `ẋ = A x + B u`, `exp([[A, B],[0, 0]] T) = [[A_d, B_d],[0, I]]`.
//!   The realisation is the companion form of `G(ω₀ σ)` with `ω₀ = |a_n|^{1/n}`, so the
//!   matrix exponential sees entries of order `ω₀ T`. The discrete denominator is
//!   `Π(z − e^{p_i T})` (exact), the numerator follows from the Markov parameters
//!   `h_0 = D`, `h_k = C A_d^{k−1} B_d` as the first `n+1` terms of `den(z⁻¹) H(z⁻¹)`.

use crate::error::{LtiError, Result, positive};
use crate::poly::Poly;
use crate::tf::{Tf, Zpk};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// The bilinear constant `c` of Tustin's method, with optional prewarping (rad/s).
pub fn tustin_constant(dt: f64, prewarp_rad_s: Option<f64>) -> Result<f64> {
    let dt = positive("sample time dt", dt)?;
    match prewarp_rad_s {
        None => Ok(2.0 / dt),
        Some(w) => {
            let w = positive("prewarp frequency", w)?;
            if w * dt >= std::f64::consts::PI {
                return Err(LtiError::InvalidFrequency {
                    what: "prewarp frequency",
                    value: w,
                    why: "prewarping must be below the Nyquist frequency π/dt",
                });
            }
            Ok(w / (w * dt / 2.0).tan())
        }
    }
}

impl Zpk {
    /// Tustin discretisation of a continuous zpk.
    pub fn c2d_tustin(&self, dt: f64, prewarp_rad_s: Option<f64>) -> Result<Zpk> {
        if self.dt.is_some() {
            return Err(LtiError::WrongDomain {
                what: "Tustin discretisation",
                needs: "continuous-time",
            });
        }
        if self.zeros.len() > self.poles.len() {
            return Err(LtiError::Improper {
                what: "system to discretise",
                num_degree: self.zeros.len(),
                den_degree: self.poles.len(),
            });
        }
        let c = tustin_constant(dt, prewarp_rad_s)?;
        let map = |r: &Complex64| (c + r) / (c - r);
        let mut zeros: Vec<Complex64> = self.zeros.iter().map(map).collect();
        let poles: Vec<Complex64> = self.poles.iter().map(map).collect();
        zeros.extend(std::iter::repeat_n(
            Complex64::new(-1.0, 0.0),
            self.poles.len() - self.zeros.len(),
        ));
        let mut g = Complex64::new(self.gain, 0.0);
        for z in &self.zeros {
            g *= c - z;
        }
        for p in &self.poles {
            g /= c - p;
        }
        Ok(Zpk::new(zeros, poles, g.re, Some(dt)))
    }
}

/// Discretisation method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Bilinear transform, optionally prewarped at a frequency in rad/s.
    Tustin {
        /// Prewarp frequency, rad/s.
        prewarp_rad_s: Option<f64>,
    },
    /// Zero-order hold on the input.
    Zoh,
}

/// Discretise a continuous transfer function (python-control's `sample_system`).
pub fn c2d(tf: &Tf, dt: f64, method: Method) -> Result<Tf> {
    if !tf.is_continuous() {
        return Err(LtiError::WrongDomain {
            what: "c2d",
            needs: "continuous-time",
        });
    }
    positive("sample time dt", dt)?;
    if !tf.is_proper() {
        return Err(LtiError::Improper {
            what: "system to discretise",
            num_degree: tf.num().degree(),
            den_degree: tf.den().degree(),
        });
    }
    match method {
        Method::Tustin { prewarp_rad_s } => tustin_poly(tf, dt, prewarp_rad_s),
        Method::Zoh => zoh(tf, dt),
    }
}

/// Tustin by polynomial substitution: `N(s)/D(s)` with `s = c(z−1)/(z+1)` becomes
/// `Σ n_k c^k (z−1)^k (z+1)^{n−k} / Σ d_k c^k (z−1)^k (z+1)^{n−k}`.
fn tustin_poly(tf: &Tf, dt: f64, prewarp: Option<f64>) -> Result<Tf> {
    let c = tustin_constant(dt, prewarp)?;
    let n = tf.den().degree();
    let zm1 = Poly::new(vec![1.0, -1.0]);
    let zp1 = Poly::new(vec![1.0, 1.0]);
    let subst = |p: &Poly| {
        let mut acc = Poly::zero();
        for k in 0..=p.degree() {
            let a = p.coeff_of_power(k);
            if a == 0.0 {
                continue;
            }
            let term =
                (&zm1.powi(k as u32) * &zp1.powi((n - k) as u32)).scale(a * c.powi(k as i32));
            acc = &acc + &term;
        }
        acc
    };
    Tf::from_polys(subst(tf.num()), subst(tf.den()), Some(dt))
}

/// A state-space realisation `ẋ = A x + B u, y = C x + D u` (or its discrete analogue).
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input column.
    pub b: DVector<f64>,
    /// Output row.
    pub c: DVector<f64>,
    /// Feed-through.
    pub d: f64,
    /// Sample time, `None` for continuous time.
    pub dt: Option<f64>,
}

impl StateSpace {
    /// Frequency-scaled controllable companion realisation of a proper transfer function.
    pub fn from_tf(tf: &Tf) -> Result<Self> {
        if !tf.is_proper() {
            return Err(LtiError::Improper {
                what: "system to realise",
                num_degree: tf.num().degree(),
                den_degree: tf.den().degree(),
            });
        }
        let n = tf.den().degree();
        let dcoef = tf.den().coeffs().to_vec(); // monic, length n+1
        let mut ncoef = vec![0.0; n + 1];
        let nc = tf.num().coeffs();
        ncoef[n + 1 - nc.len()..].copy_from_slice(nc);
        if n == 0 {
            return Ok(StateSpace {
                a: DMatrix::zeros(0, 0),
                b: DVector::zeros(0),
                c: DVector::zeros(0),
                d: ncoef[0] / dcoef[0],
                dt: tf.dt(),
            });
        }
        let w0 = if tf.is_continuous() {
            let x = dcoef[n].abs().powf(1.0 / n as f64);
            if x.is_finite() && x > 0.0 { x } else { 1.0 }
        } else {
            1.0
        };
        // Scaled coefficients: d̃_k = d_k / w0^k (k = 1..n counts from the leading term).
        let ds: Vec<f64> = (0..=n).map(|k| dcoef[k] / w0.powi(k as i32)).collect();
        let ns: Vec<f64> = (0..=n).map(|k| ncoef[k] / w0.powi(k as i32)).collect();
        let d = ns[0];
        // Strictly proper remainder: ñ − d·d̃, coefficients of σ^{n-1} .. σ^0.
        let rem: Vec<f64> = (1..=n).map(|k| ns[k] - d * ds[k]).collect();
        let mut a = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            a[(0, j)] = -ds[j + 1];
        }
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        let mut b = DVector::<f64>::zeros(n);
        b[0] = 1.0;
        let c = DVector::from_vec(rem);
        Ok(StateSpace {
            a: a * w0,
            b: b * w0,
            c,
            d,
            dt: tf.dt(),
        })
    }

    /// Zero-order-hold discretisation of the realisation.
    pub fn c2d_zoh(&self, dt: f64) -> Result<StateSpace> {
        let dt = positive("sample time dt", dt)?;
        let n = self.a.nrows();
        let mut m = DMatrix::<f64>::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&(&self.a * dt));
        m.view_mut((0, n), (n, 1)).copy_from(&(&self.b * dt));
        let e = m.exp();
        if e.iter().any(|x| !x.is_finite()) {
            return Err(LtiError::NoConvergence {
                what: "matrix exponential of the ZOH discretisation",
            });
        }
        Ok(StateSpace {
            a: e.view((0, 0), (n, n)).into_owned(),
            b: e.view((0, n), (n, 1)).column(0).into_owned(),
            c: self.c.clone(),
            d: self.d,
            dt: Some(dt),
        })
    }

    /// Simulate the discrete system from zero state for the input sequence `u`.
    pub fn simulate(&self, u: &[f64]) -> Vec<f64> {
        let n = self.a.nrows();
        let mut x = DVector::<f64>::zeros(n);
        let mut y = Vec::with_capacity(u.len());
        for &uk in u {
            y.push(self.c.dot(&x) + self.d * uk);
            x = &self.a * &x + &self.b * uk;
        }
        y
    }
}

fn zoh(tf: &Tf, dt: f64) -> Result<Tf> {
    let n = tf.den().degree();
    let ss = StateSpace::from_tf(tf)?;
    let sd = ss.c2d_zoh(dt)?;
    let poles = tf.poles()?;
    let zp: Vec<Complex64> = poles.iter().map(|p| (p * dt).exp()).collect();
    let den = Poly::from_roots(&zp);
    // Markov parameters h_0..h_n.
    let mut h = vec![sd.d];
    let mut v = sd.b.clone();
    for _ in 0..n {
        h.push(sd.c.dot(&v));
        v = &sd.a * &v;
    }
    let dc = den.coeffs();
    let num: Vec<f64> = (0..=n)
        .map(|j| (0..=j).map(|i| dc[i] * h[j - i]).sum())
        .collect();
    Ok(Tf::from_polys(Poly::new(num), den, None)?.with_dt(Some(dt)))
}

/// Step response at the uniformly spaced times `t` (starting at 0). Continuous systems are
/// simulated exactly through their ZOH equivalent (exact for a step input); discrete
/// systems at their own samples (then `t` is read as sample times `k·dt`).
pub fn step_response(tf: &Tf, t: &[f64]) -> Result<Vec<f64>> {
    if t.is_empty() {
        return Ok(Vec::new());
    }
    match tf.dt() {
        None => {
            if t.len() < 2 {
                return Ok(vec![StateSpace::from_tf(tf)?.d]);
            }
            let h = t[1] - t[0];
            let ss = StateSpace::from_tf(tf)?.c2d_zoh(h)?;
            Ok(ss.simulate(&vec![1.0; t.len()]))
        }
        Some(_) => {
            let ss = StateSpace::from_tf(tf)?;
            Ok(ss.simulate(&vec![1.0; t.len()]))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_of_first_order() {
        // a/(s+a) → (1−e^{−aT})/(z − e^{−aT}).
        let a = 3.0;
        let t = 0.1;
        let g = Tf::new(vec![a], vec![1.0, a]).expect("tf");
        let d = c2d(&g, t, Method::Zoh).expect("zoh");
        let e = (-a * t).exp();
        assert!((d.den().coeffs()[1] + e).abs() < 1e-14);
        assert!((d.num().coeffs().last().copied().unwrap_or(0.0) - (1.0 - e)).abs() < 1e-14);
    }

    #[test]
    fn tustin_matches_at_prewarp() {
        let g = Tf::new(vec![100.0], vec![1.0, 100.0]).expect("tf");
        let w = 200.0;
        let d = c2d(
            &g,
            0.01,
            Method::Tustin {
                prewarp_rad_s: Some(w),
            },
        )
        .expect("tustin");
        assert!((d.freq(w) - g.freq(w)).norm() < 1e-12);
        assert!(c2d(&d, 0.01, Method::Zoh).is_err());
    }
}
