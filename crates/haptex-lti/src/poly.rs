//! Real polynomials in descending powers (the numpy / python-control convention):
//! `Poly::new(vec![a0, a1, ..., an])` is `a0 s^n + a1 s^(n-1) + ... + an`.
//!
//! Roots are found as the eigenvalues of the companion matrix of the polynomial after a
//! change of variable `s = α t` that brings the roots near the unit circle
//! (`α = |an/a0|^(1/n)`), and are then polished by Newton's method on the original
//! polynomial. Conjugate pairs are made exactly conjugate.

use crate::error::{LtiError, Result, finite_all};
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A real polynomial with coefficients in descending powers. Leading zeros are trimmed, so
/// `coeffs()[0]` is non-zero unless the polynomial is zero (then `coeffs() == [0.0]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Poly {
    c: Vec<f64>,
}

impl Poly {
    /// A polynomial from descending coefficients. Leading zeros are dropped; an empty
    /// slice is the zero polynomial.
    pub fn new(coeffs: impl Into<Vec<f64>>) -> Self {
        let mut c: Vec<f64> = coeffs.into();
        let first = c.iter().position(|&x| x != 0.0);
        match first {
            Some(i) => {
                c.drain(..i);
            }
            None => c = vec![0.0],
        }
        Poly { c }
    }

    /// Like [`Poly::new`] but rejects NaN and infinite coefficients.
    pub fn try_new(what: &'static str, coeffs: impl Into<Vec<f64>>) -> Result<Self> {
        let c: Vec<f64> = coeffs.into();
        finite_all(what, &c)?;
        Ok(Self::new(c))
    }

    /// The constant polynomial `k`.
    pub fn constant(k: f64) -> Self {
        Poly::new(vec![k])
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly { c: vec![0.0] }
    }

    /// The polynomial 1.
    pub fn one() -> Self {
        Poly { c: vec![1.0] }
    }

    /// The monomial `s`.
    pub fn s() -> Self {
        Poly { c: vec![1.0, 0.0] }
    }

    /// The monic real polynomial with the given roots. Complex roots should come in
    /// conjugate pairs; the imaginary parts of the product are discarded.
    pub fn from_roots(roots: &[Complex64]) -> Self {
        let mut c = vec![Complex64::new(1.0, 0.0)];
        for &r in roots {
            let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i] += ci;
                next[i + 1] -= ci * r;
            }
            c = next;
        }
        Poly::new(c.iter().map(|z| z.re).collect::<Vec<_>>())
    }

    /// Coefficients, descending powers.
    pub fn coeffs(&self) -> &[f64] {
        &self.c
    }

    /// Degree (0 for constants, including the zero polynomial).
    pub fn degree(&self) -> usize {
        self.c.len() - 1
    }

    /// True for the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.c.len() == 1 && self.c[0] == 0.0
    }

    /// The leading coefficient.
    pub fn leading(&self) -> f64 {
        self.c[0]
    }

    /// Coefficient of `s^k` (0 beyond the degree).
    pub fn coeff_of_power(&self, k: usize) -> f64 {
        if k > self.degree() {
            0.0
        } else {
            self.c[self.degree() - k]
        }
    }

    /// Evaluate at a real point (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().fold(0.0, |acc, &a| acc * x + a)
    }

    /// Evaluate at a complex point (Horner).
    pub fn eval_c(&self, z: Complex64) -> Complex64 {
        self.c
            .iter()
            .fold(Complex64::new(0.0, 0.0), |acc, &a| acc * z + a)
    }

    /// Value and first derivative at a complex point.
    fn eval_with_derivative(&self, z: Complex64) -> (Complex64, Complex64) {
        let mut p = Complex64::new(0.0, 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        for &a in &self.c {
            dp = dp * z + p;
            p = p * z + a;
        }
        (p, dp)
    }

    /// Multiply every coefficient by `k`.
    pub fn scale(&self, k: f64) -> Self {
        Poly::new(self.c.iter().map(|a| a * k).collect::<Vec<_>>())
    }

    /// The derivative.
    pub fn derivative(&self) -> Self {
        let n = self.degree();
        if n == 0 {
            return Poly::zero();
        }
        Poly::new(
            self.c[..n]
                .iter()
                .enumerate()
                .map(|(i, &a)| a * (n - i) as f64)
                .collect::<Vec<_>>(),
        )
    }

    /// `p(s)^k`.
    pub fn powi(&self, k: u32) -> Self {
        let mut r = Poly::one();
        for _ in 0..k {
            r = &r * self;
        }
        r
    }

    /// `p(a s)`: substitute `a s` for `s` (frequency scaling).
    pub fn scale_variable(&self, a: f64) -> Self {
        let n = self.degree();
        let mut f = 1.0;
        let mut c = self.c.clone();
        for k in 0..=n {
            c[n - k] *= f;
            f *= a;
        }
        Poly::new(c)
    }

    /// Largest coefficient magnitude.
    pub fn max_abs_coeff(&self) -> f64 {
        self.c.iter().fold(0.0_f64, |m, a| m.max(a.abs()))
    }

    /// Drop leading coefficients that are below `rel_tol` times the largest one. Used when a
    /// computed polynomial has a leading term that should cancel exactly.
    pub fn trim_relative(&self, rel_tol: f64) -> Self {
        let m = self.max_abs_coeff();
        let first = self.c.iter().position(|a| a.abs() > rel_tol * m);
        match first {
            Some(i) => Poly::new(self.c[i..].to_vec()),
            None => Poly::zero(),
        }
    }

    /// The roots, with multiplicity. The zero polynomial and constants have none.
    pub fn roots(&self) -> Result<Vec<Complex64>> {
        finite_all("polynomial", &self.c)?;
        let mut c = self.c.clone();
        let mut roots = Vec::with_capacity(self.degree());
        // Exact roots at the origin.
        while c.len() > 1 && c[c.len() - 1] == 0.0 {
            c.pop();
            roots.push(Complex64::new(0.0, 0.0));
        }
        let n = c.len() - 1;
        if n == 0 {
            return Ok(roots);
        }
        if n == 1 {
            roots.push(Complex64::new(-c[1] / c[0], 0.0));
            return Ok(roots);
        }
        if n == 2 {
            roots.extend(quadratic_roots(c[0], c[1], c[2]));
            return Ok(roots);
        }
        // Scale the variable so the roots cluster around |t| = 1.
        let alpha = (c[n] / c[0]).abs().powf(1.0 / n as f64);
        let alpha = if alpha.is_finite() && alpha > 0.0 {
            alpha
        } else {
            1.0
        };
        let scaled = Poly::new(c.clone()).scale_variable(alpha);
        let lead = scaled.c[0];
        let monic: Vec<f64> = scaled.c.iter().map(|a| a / lead).collect();
        let mut comp = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            comp[(0, j)] = -monic[j + 1];
        }
        for i in 1..n {
            comp[(i, i - 1)] = 1.0;
        }
        let schur = nalgebra::Schur::try_new(comp, f64::EPSILON, 10_000).ok_or(
            LtiError::NoConvergence {
                what: "companion-matrix eigenvalues",
            },
        )?;
        let eig = schur.complex_eigenvalues();
        let original = Poly::new(c);
        for t in eig.iter() {
            let z0 = *t * alpha;
            roots.push(polish(&original, z0));
        }
        make_conjugate_pairs(&mut roots);
        Ok(roots)
    }
}

/// Roots of `a s^2 + b s + c` without cancellation.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Complex64; 2] {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        if q == 0.0 {
            return [Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)];
        }
        [Complex64::new(q / a, 0.0), Complex64::new(c / q, 0.0)]
    } else {
        let re = -b / (2.0 * a);
        let im = (-disc).sqrt() / (2.0 * a).abs();
        [Complex64::new(re, im), Complex64::new(re, -im)]
    }
}

/// Newton polishing; a step is kept only while it reduces the residual.
fn polish(p: &Poly, z0: Complex64) -> Complex64 {
    let mut z = z0;
    let (mut pz, _) = p.eval_with_derivative(z);
    for _ in 0..8 {
        let (v, dv) = p.eval_with_derivative(z);
        if dv.norm() == 0.0 || v.norm() == 0.0 {
            break;
        }
        let cand = z - v / dv;
        let (pc, _) = p.eval_with_derivative(cand);
        if pc.norm() < pz.norm() {
            z = cand;
            pz = pc;
        } else {
            break;
        }
    }
    z
}

/// Snap nearly-real roots to the real axis and make complex roots exact conjugate pairs.
pub(crate) fn make_conjugate_pairs(roots: &mut [Complex64]) {
    let n = roots.len();
    let mut used = vec![false; n];
    for i in 0..n {
        if used[i] {
            continue;
        }
        let r = roots[i];
        let tol = 1e-9 * r.norm().max(1e-300);
        if r.im.abs() <= tol {
            roots[i] = Complex64::new(r.re, 0.0);
            used[i] = true;
            continue;
        }
        // Find the closest unused partner to the conjugate.
        let target = r.conj();
        let mut best: Option<(usize, f64)> = None;
        for (j, rj) in roots.iter().enumerate().skip(i + 1) {
            if used[j] {
                continue;
            }
            let d = (*rj - target).norm();
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((j, d));
            }
        }
        used[i] = true;
        if let Some((j, d)) = best
            && d <= 1e-6 * r.norm().max(1e-300)
        {
            let re = 0.5 * (r.re + roots[j].re);
            let im = 0.5 * (r.im - roots[j].im);
            roots[i] = Complex64::new(re, im);
            roots[j] = Complex64::new(re, -im);
            used[j] = true;
        }
    }
}

fn add_coeffs(a: &[f64], b: &[f64], sign: f64) -> Poly {
    let n = a.len().max(b.len());
    let mut c = vec![0.0; n];
    for (i, &x) in a.iter().enumerate() {
        c[n - a.len() + i] += x;
    }
    for (i, &x) in b.iter().enumerate() {
        c[n - b.len() + i] += sign * x;
    }
    Poly::new(c)
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, rhs: &Poly) -> Poly {
        add_coeffs(&self.c, &rhs.c, 1.0)
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, rhs: &Poly) -> Poly {
        add_coeffs(&self.c, &rhs.c, -1.0)
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, rhs: &Poly) -> Poly {
        let mut c = vec![0.0; self.c.len() + rhs.c.len() - 1];
        for (i, &a) in self.c.iter().enumerate() {
            for (j, &b) in rhs.c.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        self.scale(-1.0)
    }
}

impl Add for Poly {
    type Output = Poly;
    fn add(self, rhs: Poly) -> Poly {
        &self + &rhs
    }
}

impl Sub for Poly {
    type Output = Poly;
    fn sub(self, rhs: Poly) -> Poly {
        &self - &rhs
    }
}

impl Mul for Poly {
    type Output = Poly;
    fn mul(self, rhs: Poly) -> Poly {
        &self * &rhs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_and_eval() {
        let p = Poly::new(vec![1.0, 2.0, 3.0]);
        let q = Poly::new(vec![1.0, -1.0]);
        assert_eq!((&p * &q).coeffs(), &[1.0, 1.0, 1.0, -3.0]);
        assert_eq!((&p + &q).coeffs(), &[1.0, 3.0, 2.0]);
        assert_eq!((&p - &p).coeffs(), &[0.0]);
        assert_eq!(p.eval(2.0), 11.0);
        assert_eq!(p.derivative().coeffs(), &[2.0, 2.0]);
        assert_eq!(Poly::new(vec![0.0, 0.0, 5.0]).degree(), 0);
    }

    #[test]
    fn roots_round_trip() {
        let r = vec![
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, -2.0),
            Complex64::new(-3.0, 0.0),
            Complex64::new(0.5, 0.0),
        ];
        let p = Poly::from_roots(&r);
        let mut got = p.roots().expect("roots");
        got.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        let mut want = r.clone();
        want.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-12, "{g} vs {w}");
        }
    }

    #[test]
    fn nan_is_an_error() {
        let p = Poly::new(vec![1.0, f64::NAN, 1.0]);
        assert!(matches!(
            p.roots(),
            Err(LtiError::NonFinite { index: 1, .. })
        ));
    }
}
