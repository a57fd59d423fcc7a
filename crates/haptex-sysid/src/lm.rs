//! Levenberg–Marquardt for small nonlinear least-squares problems, with standard errors.
//!
//! Minimises `Σ r_i(p)²` by steps `(JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr`, `λ` shrinking after a
//! successful step and growing after a failed one. The Jacobian is by central differences.
//! At the optimum the parameter covariance is `s² (JᵀJ)⁻¹` with `s² = SSR/(N − P)`.

use nalgebra::{DMatrix, DVector};

/// Result of a fit.
#[derive(Clone, Debug)]
pub struct LmResult {
    /// Parameters at the optimum.
    pub p: Vec<f64>,
    /// Standard errors of the parameters (NaN where the problem is singular).
    pub std_error: Vec<f64>,
    /// Sum of squared residuals.
    pub ssr: f64,
    /// Residual count.
    pub n: usize,
    /// Iterations taken.
    pub iterations: usize,
}

fn ssr(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

fn jacobian(f: &impl Fn(&[f64], &mut Vec<f64>), p: &[f64], n: usize) -> DMatrix<f64> {
    let mut j = DMatrix::<f64>::zeros(n, p.len());
    let mut rp = Vec::with_capacity(n);
    let mut rm = Vec::with_capacity(n);
    let mut q = p.to_vec();
    for k in 0..p.len() {
        let h = 1e-6 * p[k].abs().max(1e-3);
        q[k] = p[k] + h;
        f(&q, &mut rp);
        q[k] = p[k] - h;
        f(&q, &mut rm);
        q[k] = p[k];
        for i in 0..n {
            j[(i, k)] = (rp[i] - rm[i]) / (2.0 * h);
        }
    }
    j
}

/// Fit. `f(p, r)` fills the residual vector (always the same length).
pub fn levenberg_marquardt(
    f: impl Fn(&[f64], &mut Vec<f64>),
    p0: &[f64],
    max_iter: usize,
) -> LmResult {
    let mut p = p0.to_vec();
    let mut r = Vec::new();
    f(&p, &mut r);
    let n = r.len();
    let mut cost = ssr(&r);
    let mut lambda = 1e-3;
    let mut it = 0;
    let mut trial = Vec::with_capacity(n);
    let mut converged = false;
    while it < max_iter && !converged {
        it += 1;
        let j = jacobian(&f, &p, n);
        let jt = j.transpose();
        let jtj = &jt * &j;
        let g = &jt * DVector::from_column_slice(&r);
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for k in 0..p.len() {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(delta) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let cand: Vec<f64> = p.iter().zip(delta.iter()).map(|(x, d)| x + d).collect();
            f(&cand, &mut trial);
            let c = ssr(&trial);
            if c.is_finite() && c < cost {
                let rel = (cost - c) / cost.max(1e-300);
                let step = delta.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
                p = cand;
                std::mem::swap(&mut r, &mut trial);
                cost = c;
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                if rel < 1e-10 || step < 1e-10 {
                    converged = true;
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let j = jacobian(&f, &p, n);
    let jtj = j.transpose() * &j;
    let dof = n.saturating_sub(p.len()).max(1);
    let s2 = cost / dof as f64;
    let std_error = match jtj.try_inverse() {
        Some(inv) => (0..p.len())
            .map(|k| (s2 * inv[(k, k)]).max(0.0).sqrt())
            .collect(),
        None => vec![f64::NAN; p.len()],
    };
    LmResult {
        p,
        std_error,
        ssr: cost,
        n,
        iterations: it,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential() {
        // y = 2 exp(−0.7 t) sampled exactly: recovers (2, 0.7).
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|&t| 2.0 * (-0.7 * t).exp()).collect();
        let res = levenberg_marquardt(
            |p, r| {
                r.clear();
                r.extend(
                    t.iter()
                        .zip(&y)
                        .map(|(&t, &y)| p[0] * (-p[1] * t).exp() - y),
                );
            },
            &[1.0, 0.2],
            100,
        );
        assert!(
            (res.p[0] - 2.0).abs() < 1e-8 && (res.p[1] - 0.7).abs() < 1e-8,
            "{:?}",
            res.p
        );
    }
}
