//! Transfer functions, continuous (`dt = None`) or discrete (`dt = Some(T)`), as a ratio
//! of real polynomials `G = N/D`, and the factored zero-pole-gain form
//! `G = k Π(s − z_i) / Π(s − p_i)`.
//!
//! Block algebra follows python-control: `series(G1, G2) = G1 G2`,
//! `parallel = G1 + G2`, `feedback(G, H, sign) = G / (1 − sign·G H)` (negative feedback
//! for `sign = −1`). No common factor is cancelled unless [`Tf::minreal`] is asked for.

use crate::error::{LtiError, Result, finite_all, positive};
use crate::poly::{Poly, make_conjugate_pairs};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// A SISO transfer function.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tf {
    num: Poly,
    den: Poly,
    dt: Option<f64>,
}

impl Tf {
    /// A continuous-time transfer function `num(s)/den(s)`, normalised so that the leading
    /// denominator coefficient is 1.
    pub fn new(num: impl Into<Vec<f64>>, den: impl Into<Vec<f64>>) -> Result<Self> {
        Self::build(
            Poly::try_new("numerator", num)?,
            Poly::try_new("denominator", den)?,
            None,
        )
    }

    /// A discrete-time transfer function `num(z)/den(z)` with sample time `dt` seconds.
    pub fn discrete(num: impl Into<Vec<f64>>, den: impl Into<Vec<f64>>, dt: f64) -> Result<Self> {
        let dt = positive("sample time dt", dt)?;
        Self::build(
            Poly::try_new("numerator", num)?,
            Poly::try_new("denominator", den)?,
            Some(dt),
        )
    }

    /// From polynomials.
    pub fn from_polys(num: Poly, den: Poly, dt: Option<f64>) -> Result<Self> {
        finite_all("numerator", num.coeffs())?;
        finite_all("denominator", den.coeffs())?;
        if let Some(t) = dt {
            positive("sample time dt", t)?;
        }
        Self::build(num, den, dt)
    }

    fn build(num: Poly, den: Poly, dt: Option<f64>) -> Result<Self> {
        if den.is_zero() {
            return Err(LtiError::ZeroDenominator {
                what: "transfer function",
            });
        }
        let l = den.leading();
        Ok(Tf {
            num: num.scale(1.0 / l),
            den: den.scale(1.0 / l),
            dt,
        })
    }

    /// A static gain.
    pub fn gain(k: f64, dt: Option<f64>) -> Result<Self> {
        Self::from_polys(Poly::constant(k), Poly::one(), dt)
    }

    /// The differentiator `s` (continuous only).
    pub fn s() -> Self {
        Tf {
            num: Poly::s(),
            den: Poly::one(),
            dt: None,
        }
    }

    /// The one-sample delay `z^-1 = 1/z`.
    pub fn delay(dt: f64) -> Result<Self> {
        Self::discrete(vec![1.0], vec![1.0, 0.0], dt)
    }

    /// Numerator polynomial.
    pub fn num(&self) -> &Poly {
        &self.num
    }

    /// Denominator polynomial (monic).
    pub fn den(&self) -> &Poly {
        &self.den
    }

    /// Sample time; `None` for continuous time.
    pub fn dt(&self) -> Option<f64> {
        self.dt
    }

    /// True for continuous time.
    pub fn is_continuous(&self) -> bool {
        self.dt.is_none()
    }

    /// Numerator degree ≤ denominator degree.
    pub fn is_proper(&self) -> bool {
        self.num.degree() <= self.den.degree() || self.num.is_zero()
    }

    /// Evaluate at a complex point `s` (or `z`).
    pub fn eval(&self, x: Complex64) -> Complex64 {
        self.num.eval_c(x) / self.den.eval_c(x)
    }

    /// Frequency response at `ω` rad/s: `G(jω)`, or `G(e^{jωT})` in discrete time.
    pub fn freq(&self, w: f64) -> Complex64 {
        self.eval(self.point(w))
    }

    /// The complex point that corresponds to frequency `w`.
    pub fn point(&self, w: f64) -> Complex64 {
        match self.dt {
            None => Complex64::new(0.0, w),
            Some(t) => Complex64::from_polar(1.0, w * t),
        }
    }

    /// Poles (roots of the denominator).
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        self.den.roots()
    }

    /// Zeros (roots of the numerator).
    pub fn zeros(&self) -> Result<Vec<Complex64>> {
        if self.num.is_zero() {
            return Ok(Vec::new());
        }
        self.num.roots()
    }

    /// DC gain: `G(0)` in continuous time, `G(1)` in discrete time; infinite (with sign)
    /// when there is a pole at DC, `NaN` for 0/0.
    pub fn dc_gain(&self) -> f64 {
        let x = match self.dt {
            None => 0.0,
            Some(_) => 1.0,
        };
        let n = self.num.eval(x);
        let d = self.den.eval(x);
        if d == 0.0 {
            if n == 0.0 {
                f64::NAN
            } else {
                f64::INFINITY.copysign(n)
            }
        } else {
            n / d
        }
    }

    fn same_dt(&self, other: &Tf) -> Result<Option<f64>> {
        match (self.dt, other.dt) {
            (None, None) => Ok(None),
            (Some(a), Some(b)) if (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) => Ok(Some(a)),
            (l, r) => Err(LtiError::SampleTimeMismatch { left: l, right: r }),
        }
    }

    /// `self · other`.
    pub fn series(&self, other: &Tf) -> Result<Tf> {
        let dt = self.same_dt(other)?;
        Self::build(&self.num * &other.num, &self.den * &other.den, dt)
    }

    /// `self + other`.
    pub fn parallel(&self, other: &Tf) -> Result<Tf> {
        let dt = self.same_dt(other)?;
        let num = &(&self.num * &other.den) + &(&other.num * &self.den);
        Self::build(num, &self.den * &other.den, dt)
    }

    /// `self / (1 − sign · self · other)`; `sign = −1` is negative feedback.
    pub fn feedback(&self, other: &Tf, sign: f64) -> Result<Tf> {
        let dt = self.same_dt(other)?;
        let num = &self.num * &other.den;
        let den = &(&self.den * &other.den) - &(&self.num * &other.num).scale(sign);
        Self::build(num, den, dt)
    }

    /// Negative unity feedback `self / (1 + self)`.
    pub fn unity_feedback(&self) -> Result<Tf> {
        let one = Tf::gain(1.0, self.dt)?;
        self.feedback(&one, -1.0)
    }

    /// Multiply by a constant.
    pub fn scale(&self, k: f64) -> Tf {
        Tf {
            num: self.num.scale(k),
            den: self.den.clone(),
            dt: self.dt,
        }
    }

    /// `1/self`.
    pub fn inverse(&self) -> Result<Tf> {
        Self::build(self.den.clone(), self.num.clone(), self.dt)
    }

    /// Cancel pole–zero pairs closer than `tol` (relative to their magnitude, absolute
    /// near the origin). Returns the reduced system.
    pub fn minreal(&self, tol: f64) -> Result<Tf> {
        let zpk = self.to_zpk()?;
        let mut z = zpk.zeros.clone();
        let mut p = zpk.poles.clone();
        let mut i = 0;
        while i < z.len() {
            let zi = z[i];
            let scale = zi.norm().max(1.0);
            let best = p
                .iter()
                .enumerate()
                .map(|(j, pj)| (j, (*pj - zi).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                Some((j, d)) if d <= tol * scale => {
                    z.remove(i);
                    p.remove(j);
                }
                _ => i += 1,
            }
        }
        Zpk::new(z, p, zpk.gain, self.dt).to_tf()
    }

    /// The factored form.
    pub fn to_zpk(&self) -> Result<Zpk> {
        let zeros = self.zeros()?;
        let poles = self.poles()?;
        let gain = if self.num.is_zero() {
            0.0
        } else {
            self.num.leading() / self.den.leading()
        };
        Ok(Zpk::new(zeros, poles, gain, self.dt))
    }

    /// Change the sample time label (used by discretisation).
    pub(crate) fn with_dt(mut self, dt: Option<f64>) -> Self {
        self.dt = dt;
        self
    }
}

/// Zero-pole-gain form `k Π(x − z_i) / Π(x − p_i)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Zpk {
    /// Zeros.
    pub zeros: Vec<Complex64>,
    /// Poles.
    pub poles: Vec<Complex64>,
    /// Gain `k` (the ratio of leading coefficients).
    pub gain: f64,
    /// Sample time; `None` for continuous time.
    pub dt: Option<f64>,
}

impl Zpk {
    /// Build from roots; conjugate pairs are made exact.
    pub fn new(
        mut zeros: Vec<Complex64>,
        mut poles: Vec<Complex64>,
        gain: f64,
        dt: Option<f64>,
    ) -> Self {
        make_conjugate_pairs(&mut zeros);
        make_conjugate_pairs(&mut poles);
        Zpk {
            zeros,
            poles,
            gain,
            dt,
        }
    }

    /// Expand to polynomials.
    pub fn to_tf(&self) -> Result<Tf> {
        Tf::from_polys(
            Poly::from_roots(&self.zeros).scale(self.gain),
            Poly::from_roots(&self.poles),
            self.dt,
        )
    }

    /// Evaluate at a complex point as a product of factors (more accurate than expanded
    /// polynomials for high orders).
    pub fn eval(&self, x: Complex64) -> Complex64 {
        let mut v = Complex64::new(self.gain, 0.0);
        for z in &self.zeros {
            v *= x - z;
        }
        for p in &self.poles {
            v /= x - p;
        }
        v
    }

    /// Frequency response at `w` rad/s.
    pub fn freq(&self, w: f64) -> Complex64 {
        let x = match self.dt {
            None => Complex64::new(0.0, w),
            Some(t) => Complex64::from_polar(1.0, w * t),
        };
        self.eval(x)
    }

    /// Substitute `s → s/wc`: a prototype with cut-off 1 rad/s becomes one with cut-off
    /// `wc` (scipy's `lp2lp_zpk`).
    pub fn lowpass_to_lowpass(&self, wc: f64) -> Zpk {
        let degree = self.poles.len() as i32 - self.zeros.len() as i32;
        Zpk {
            zeros: self.zeros.iter().map(|z| z * wc).collect(),
            poles: self.poles.iter().map(|p| p * wc).collect(),
            gain: self.gain * wc.powi(degree),
            dt: self.dt,
        }
    }
}

/// A block diagram evaluated point by point: the response of an interconnection is
/// computed from the responses of its parts, never from the expanded polynomials. For
/// high-order sampled loops (roots clustered near `z = 1`) this keeps full precision where
/// Horner's rule on the expanded product loses digits.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A transfer function.
    Tf(Tf),
    /// A constant gain.
    Gain(f64),
    /// The product of the parts.
    Series(Vec<Block>),
    /// `forward / (1 − sign · forward · feedback)`.
    Feedback {
        /// Forward path.
        forward: Box<Block>,
        /// Feedback path.
        feedback: Box<Block>,
        /// −1 for negative feedback.
        sign: f64,
    },
}

impl Block {
    /// Evaluate at a complex point (`s`, or `z` for sampled parts).
    pub fn eval(&self, x: Complex64) -> Complex64 {
        match self {
            Block::Tf(t) => t.eval(x),
            Block::Gain(k) => Complex64::new(*k, 0.0),
            Block::Series(v) => v
                .iter()
                .fold(Complex64::new(1.0, 0.0), |a, b| a * b.eval(x)),
            Block::Feedback {
                forward,
                feedback,
                sign,
            } => {
                let f = forward.eval(x);
                f / (1.0 - *sign * f * feedback.eval(x))
            }
        }
    }

    /// The sample time of the first sampled part, if any.
    pub fn dt(&self) -> Option<f64> {
        match self {
            Block::Tf(t) => t.dt(),
            Block::Gain(_) => None,
            Block::Series(v) => v.iter().find_map(|b| b.dt()),
            Block::Feedback {
                forward, feedback, ..
            } => forward.dt().or(feedback.dt()),
        }
    }

    /// Expand to one transfer function (for poles and closed-loop stability).
    pub fn to_tf(&self) -> Result<Tf> {
        match self {
            Block::Tf(t) => Ok(t.clone()),
            Block::Gain(k) => Tf::gain(*k, None),
            Block::Series(v) => {
                let mut acc: Option<Tf> = None;
                for b in v {
                    let t = b.to_tf()?;
                    acc = Some(match acc {
                        None => t,
                        Some(a) => match (a.dt(), t.dt()) {
                            (Some(_), None) if t.den().degree() == 0 => {
                                a.series(&t.with_dt(a.dt()))?
                            }
                            (None, Some(_)) if a.den().degree() == 0 => {
                                a.with_dt(t.dt()).series(&t)?
                            }
                            _ => a.series(&t)?,
                        },
                    });
                }
                acc.map_or_else(|| Tf::gain(1.0, None), Ok)
            }
            Block::Feedback {
                forward,
                feedback,
                sign,
            } => forward.to_tf()?.feedback(&feedback.to_tf()?, *sign),
        }
    }

    /// Series connection of two blocks.
    pub fn then(self, other: Block) -> Block {
        match self {
            Block::Series(mut v) => {
                v.push(other);
                Block::Series(v)
            }
            b => Block::Series(vec![b, other]),
        }
    }
}

impl From<Tf> for Block {
    fn from(t: Tf) -> Self {
        Block::Tf(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feedback_of_integrator() {
        // 1/s in unity negative feedback is 1/(s+1).
        let g = Tf::new(vec![1.0], vec![1.0, 0.0]).expect("tf");
        let t = g.unity_feedback().expect("fb");
        assert_eq!(t.num().coeffs(), &[1.0]);
        assert_eq!(t.den().coeffs(), &[1.0, 1.0]);
        assert_eq!(g.dc_gain(), f64::INFINITY);
    }

    #[test]
    fn mixing_domains_is_an_error() {
        let g = Tf::new(vec![1.0], vec![1.0, 1.0]).expect("tf");
        let h = Tf::discrete(vec![1.0], vec![1.0, -0.5], 0.1).expect("tf");
        assert!(matches!(
            g.series(&h),
            Err(LtiError::SampleTimeMismatch { .. })
        ));
        assert!(Tf::new(vec![1.0], vec![0.0]).is_err());
        assert!(Tf::discrete(vec![1.0], vec![1.0], -1.0).is_err());
        assert!(Tf::new(vec![f64::NAN], vec![1.0]).is_err());
    }

    #[test]
    fn minreal_cancels() {
        let g = Tf::new(vec![1.0, 1.0], vec![1.0, 3.0, 2.0]).expect("tf");
        let r = g.minreal(1e-8).expect("minreal");
        assert_eq!(r.den().degree(), 1);
        assert!((r.den().coeffs()[1] - 2.0).abs() < 1e-12);
    }
}
