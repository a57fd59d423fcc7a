//! Virtual users: a reproducible population of fingers around Table 1.
//!
//! The paper identified five users and reports the stiffest (`K_u,max` = 100 N/m) with a
//! finger mass that "remains almost constant" (Sec. 4). Our population (an assumption,
//! documented here): `K_u` uniform in `[0.4, 1.0]·K_u,max` (so no user exceeds the design
//! case), `M_u` within ±10 % of Table 1, `C_u` within ±20 % of Table 1. User 0 is always
//! the design case itself (Table 1 exactly), so every population contains the worst case.

use crate::{Finger, HumanParams};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    lo + (hi - lo) * u
}

/// `n` users from `seed`; user 0 is the stiffest user of Table 1.
pub fn population(human: &HumanParams, n: usize, seed: u64) -> Vec<Finger> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_0FF1_A6E5);
    let mut v = Vec::with_capacity(n);
    for i in 0..n {
        if i == 0 {
            v.push(human.stiffest());
            continue;
        }
        let k_u = uniform(&mut rng, 0.4, 1.0) * human.k_u_max;
        let m_u = uniform(&mut rng, 0.9, 1.1) * human.m_u;
        let c_u = uniform(&mut rng, 0.8, 1.2) * human.c_u;
        v.push(Finger { k_u, c_u, m_u });
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproducible_and_within_the_design_case() {
        let h = HumanParams::TABLE1;
        let a = population(&h, 5, 7);
        let b = population(&h, 5, 7);
        assert_eq!(a, b);
        assert_ne!(a, population(&h, 5, 8));
        assert_eq!(a[0], h.stiffest());
        for f in &a {
            assert!(f.k_u <= h.k_u_max && f.k_u >= 0.4 * h.k_u_max);
        }
    }
}
