//! Elliptic integrals and Jacobi elliptic functions for the elliptic (Cauer) filter.
//!
//! Parameter convention: `m = k²` (as scipy's `ellipk(m)` / `ellipj(u, m)`).
//! - `K(m)` by the arithmetic–geometric mean: `K = π / (2 AGM(1, √(1−m)))`.
//! - `sn, cn, dn` by the descending Landen (AGM) recurrence of Abramowitz & Stegun 16.4.
//! - `F(φ | m)` by Carlson's symmetric integral `R_F(cos²φ, 1 − m sin²φ, 1) sin φ`.
//! - The degree equation `N K'(m1)/K(m1) = K'(m)/K(m)` solved for `m` through the nome
//!   `q = exp(−π K'/K)` and theta functions: `m = (θ2(q)/θ3(q))⁴`.

use std::f64::consts::PI;

/// Arithmetic–geometric mean of two non-negative numbers.
fn agm(mut a: f64, mut b: f64) -> f64 {
    for _ in 0..64 {
        let an = 0.5 * (a + b);
        let bn = (a * b).sqrt();
        if (an - bn).abs() <= 1e-16 * an {
            return an;
        }
        a = an;
        b = bn;
    }
    a
}

/// Complete elliptic integral of the first kind `K(m)`, `0 ≤ m < 1`.
pub fn ellipk(m: f64) -> f64 {
    if m >= 1.0 {
        return f64::INFINITY;
    }
    PI / (2.0 * agm(1.0, (1.0 - m).sqrt()))
}

/// `K(1 − m)` computed without forming `1 − m` (accurate for `m` near 0).
pub fn ellipk_complement(m: f64) -> f64 {
    if m <= 0.0 {
        return f64::INFINITY;
    }
    PI / (2.0 * agm(1.0, m.sqrt()))
}

/// Jacobi elliptic functions `(sn, cn, dn)` of real `u` and parameter `0 ≤ m ≤ 1`.
pub fn ellipj(u: f64, m: f64) -> (f64, f64, f64) {
    if m < 1e-12 {
        let (s, c) = u.sin_cos();
        return (s, c, 1.0);
    }
    if m > 1.0 - 1e-14 {
        let t = u.tanh();
        let sech = 1.0 / u.cosh();
        return (t, sech, sech);
    }
    const MAXN: usize = 32;
    let mut a = [0.0; MAXN + 1];
    let mut c = [0.0; MAXN + 1];
    a[0] = 1.0;
    let mut b = (1.0 - m).sqrt();
    c[0] = m.sqrt();
    let mut n = 0;
    while n < MAXN && c[n].abs() > 1e-16 {
        let an = 0.5 * (a[n] + b);
        c[n + 1] = 0.5 * (a[n] - b);
        b = (a[n] * b).sqrt();
        a[n + 1] = an;
        n += 1;
    }
    let mut phi = (1u64 << n) as f64 * a[n] * u;
    let mut phi_prev = phi;
    for k in (1..=n).rev() {
        phi_prev = phi;
        phi = 0.5 * (phi + (c[k] / a[k] * phi.sin()).asin());
    }
    let sn = phi.sin();
    let cn = phi.cos();
    let dn = if n == 0 {
        1.0
    } else {
        cn / (phi_prev - phi).cos()
    };
    (sn, cn, dn)
}

/// Carlson's symmetric elliptic integral `R_F(x, y, z)`.
fn carlson_rf(mut x: f64, mut y: f64, mut z: f64) -> f64 {
    for _ in 0..100 {
        let lambda = (x * y).sqrt() + (y * z).sqrt() + (z * x).sqrt();
        x = 0.25 * (x + lambda);
        y = 0.25 * (y + lambda);
        z = 0.25 * (z + lambda);
        let mu = (x + y + z) / 3.0;
        let dx = 1.0 - x / mu;
        let dy = 1.0 - y / mu;
        let dz = 1.0 - z / mu;
        let e = dx.abs().max(dy.abs()).max(dz.abs());
        if e < 1e-4 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0)
                / mu.sqrt();
        }
    }
    let mu = (x + y + z) / 3.0;
    1.0 / mu.sqrt()
}

/// Incomplete elliptic integral of the first kind `F(φ | m)` for `|φ| ≤ π/2`.
pub fn ellipf(phi: f64, m: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    s * carlson_rf(c * c, 1.0 - m * s * s, 1.0)
}

/// Solve the elliptic degree equation: given the order `n` and `m1`, the `m` with
/// `n K'(m1)/K(m1) = K'(m)/K(m)`.
pub fn ellipdeg(n: usize, m1: f64) -> f64 {
    let k1 = ellipk(m1);
    let k1p = ellipk_complement(m1);
    let q1 = (-PI * k1p / k1).exp();
    let q = q1.powf(1.0 / n as f64);
    let mut num = 0.0;
    let mut den = 1.0;
    for k in 0..12 {
        let kf = k as f64;
        num += q.powf(kf * (kf + 1.0));
        if k >= 1 {
            den += 2.0 * q.powf(kf * kf);
        }
    }
    16.0 * q * (num / den).powi(4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_of_known_values() {
        // K(0) = π/2, K(0.5) = 1.854074677301372 (A&S table 17.1).
        assert!((ellipk(0.0) - PI / 2.0).abs() < 1e-15);
        assert!((ellipk(0.5) - 1.854_074_677_301_372).abs() < 1e-13);
    }

    #[test]
    fn jacobi_identities() {
        for &m in &[0.1, 0.5, 0.9, 0.999] {
            for &u in &[0.1, 0.7, 1.3, 2.0] {
                let (s, c, d) = ellipj(u, m);
                assert!((s * s + c * c - 1.0).abs() < 1e-13);
                assert!((d * d + m * s * s - 1.0).abs() < 1e-13);
            }
            // sn(K) = 1.
            let (s, _, _) = ellipj(ellipk(m), m);
            assert!((s - 1.0).abs() < 1e-10);
            // F is the inverse of am: F(asin(sn(u)), m) = u for u < K.
            let u = 0.6 * ellipk(m);
            let (s, _, _) = ellipj(u, m);
            assert!((ellipf(s.asin(), m) - u).abs() < 1e-12);
        }
    }
}
