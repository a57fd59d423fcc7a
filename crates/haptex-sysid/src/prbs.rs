//! Pseudo-random binary sequences from maximal-length linear-feedback shift registers.
//!
//! An order-`n` register with the taps of a primitive polynomial cycles through all
//! `2ⁿ − 1` non-zero states. Held for `p` samples per bit (the clock divider), the
//! sequence has a line spectrum at multiples of `1/(N p T)` (`N = 2ⁿ − 1`) whose envelope
//! is `sinc²(π f p T)`: flat to within 3 dB up to about `0.443/(p T)`, with its first null
//! at `1/(p T)`. For a wanted band `[f_min, f_max]` the divider is the largest `p` with
//! `0.443/(p T) ≥ f_max` and the order the smallest `n` whose period reaches `1/f_min`.

use serde::Serialize;

/// Feedback taps (1-based bit positions) of maximal-length registers, orders 2–24.
const TAPS: [&[u32]; 23] = [
    &[2, 1],
    &[3, 2],
    &[4, 3],
    &[5, 3],
    &[6, 5],
    &[7, 6],
    &[8, 6, 5, 4],
    &[9, 5],
    &[10, 7],
    &[11, 9],
    &[12, 6, 4, 1],
    &[13, 4, 3, 1],
    &[14, 5, 3, 1],
    &[15, 14],
    &[16, 15, 13, 4],
    &[17, 14],
    &[18, 11],
    &[19, 6, 2, 1],
    &[20, 17],
    &[21, 19],
    &[22, 21],
    &[23, 18],
    &[24, 23, 22, 17],
];

/// A PRBS design.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Prbs {
    /// Register order `n`.
    pub order: u32,
    /// Samples per bit `p`.
    pub divider: usize,
    /// Low level (e.g. 0 N).
    pub low: f64,
    /// High level (e.g. 8 N).
    pub high: f64,
}

impl Prbs {
    /// Choose order and divider for a band at sample time `dt`.
    pub fn for_band(f_min_hz: f64, f_max_hz: f64, dt: f64, low: f64, high: f64) -> Option<Prbs> {
        if !(f_min_hz > 0.0 && f_max_hz > f_min_hz && dt > 0.0 && f_max_hz < 0.5 / dt) {
            return None;
        }
        let divider = ((0.443 / (f_max_hz * dt)).floor() as usize).max(1);
        let bits_needed = 1.0 / (f_min_hz * divider as f64 * dt);
        let order = ((bits_needed + 1.0).log2().ceil() as u32).clamp(2, 24);
        Some(Prbs {
            order,
            divider,
            low,
            high,
        })
    }

    /// Bits in one period, `2ⁿ − 1`.
    pub fn bits(&self) -> usize {
        (1usize << self.order) - 1
    }

    /// Samples in one period.
    pub fn period_samples(&self) -> usize {
        self.bits() * self.divider
    }

    /// One period of the binary sequence (0/1), `bits()` long.
    pub fn bit_sequence(&self) -> Vec<u8> {
        let idx = (self.order as usize).clamp(2, 24) - 2;
        let taps = TAPS[idx];
        let n = self.order;
        let mut state: u32 = 1;
        let mut out = Vec::with_capacity(self.bits());
        for _ in 0..self.bits() {
            out.push((state & 1) as u8);
            let mut fb = 0;
            for &t in taps {
                fb ^= (state >> (n - t)) & 1;
            }
            state = (state >> 1) | (fb << (n - 1));
        }
        out
    }

    /// `periods` periods of the signal, each bit held for `divider` samples.
    pub fn signal(&self, periods: usize) -> Vec<f64> {
        let bits = self.bit_sequence();
        let mut v = Vec::with_capacity(periods * self.period_samples());
        for _ in 0..periods {
            for &b in &bits {
                let x = if b == 1 { self.high } else { self.low };
                for _ in 0..self.divider {
                    v.push(x);
                }
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::rfft;

    #[test]
    fn registers_are_maximal_length() {
        for order in 2..=18 {
            let p = Prbs {
                order,
                divider: 1,
                low: 0.0,
                high: 1.0,
            };
            let s = p.bit_sequence();
            // Maximal length: the state sequence does not repeat before 2^n − 1, which shows
            // as exactly 2^(n−1) ones per period.
            let ones = s.iter().filter(|&&b| b == 1).count();
            assert_eq!(ones, 1 << (order - 1), "order {order}");
            // And the periodic autocorrelation of ±1 is −1 at every non-zero lag.
            if order <= 10 {
                let pm: Vec<f64> = s.iter().map(|&b| if b == 1 { 1.0 } else { -1.0 }).collect();
                let n = pm.len();
                for lag in 1..n {
                    let r: f64 = (0..n).map(|i| pm[i] * pm[(i + lag) % n]).sum();
                    assert_eq!(r, -1.0, "order {order} lag {lag}");
                }
            }
        }
    }

    #[test]
    fn spectrum_is_flat_then_sinc_squared() {
        // One period with divider 1: every harmonic carries the same power.
        let p = Prbs {
            order: 9,
            divider: 1,
            low: -1.0,
            high: 1.0,
        };
        let x = p.signal(1);
        let spec = rfft(&x);
        let pw: Vec<f64> = spec[1..].iter().map(|c| c.norm_sqr()).collect();
        let mean = pw.iter().sum::<f64>() / pw.len() as f64;
        assert!(pw.iter().all(|&q| (q / mean - 1.0).abs() < 1e-9));
        // With divider 3 the envelope is sinc²(π k / N_bits) at harmonic k of the bit period.
        let p3 = Prbs { divider: 3, ..p };
        let x3 = p3.signal(1);
        let s3 = rfft(&x3);
        let n = p.bits() as f64;
        for k in [1usize, 50, 100, 200, 300] {
            // Hold of 3 samples: |H(k)|² = sin²(π k/N) / sin²(π k/(3N)).
            let arg = std::f64::consts::PI * k as f64 / (3.0 * n);
            let env = (3.0 * arg).sin().powi(2) / arg.sin().powi(2);
            let ratio = s3[k].norm_sqr() / s3[1].norm_sqr();
            let env1 = {
                let a = std::f64::consts::PI / (3.0 * n);
                (3.0 * a).sin().powi(2) / a.sin().powi(2)
            };
            assert!(
                (ratio - env / env1).abs() < 1e-6 * (env / env1).max(1e-3),
                "k = {k}"
            );
        }
    }

    #[test]
    fn band_choice() {
        let p = Prbs::for_band(0.5, 200.0, 1e-3, 0.0, 8.0).expect("prbs");
        assert_eq!(p.divider, 2);
        assert!(p.period_samples() as f64 * 1e-3 >= 2.0);
        assert!(Prbs::for_band(0.5, 600.0, 1e-3, 0.0, 8.0).is_none());
    }
}
