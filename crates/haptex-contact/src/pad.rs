//! The fingertip: a rigid distal phalanx with a soft pad.
//!
//! **Normal force** (Pawluk & Howe 1999: stiffness exponential in displacement; Serina,
//! Mote & Rempel 1997):
//! `F(δ) = (k₀/b)(e^{bδ} − 1)`, so `dF/dδ = k₀ e^{bδ} = k₀ + b F` (the stiffness grows
//! linearly with the force) and the inverse is closed form: `δ(F) = ln(1 + b F/k₀)/b`.
//!
//! **Contact area** `A(F) = min(A₁ F^p, π R²)`, with `F` in newtons. The power law with
//! `p = 1/3` is chosen because the pulp stiffens with force: a linear-elastic sphere
//! (Hertz) gives `A ∝ F^{2/3}`; a stiffening one grows its area more slowly, and measured
//! fingertip areas rise fast at low force and flatten (Serina et al. measured area at
//! 0.25–7 N). `A₁` = 50 mm² puts the area at "tens of mm² at 1 N". The area is capped at
//! the pad's disc `π R²` (a documented clamp; at the defaults the cap is reached only
//! above ~ 64 N).
//!
//! **Frame.** The phalanx is given by the point of the bone nearest the pad face,
//! `bone`, and the unit normal `n` of the pad face (pointing out of the finger, towards
//! what it touches). The undeformed pad surface's apex is `bone + d·n`, with `d` the
//! pad's soft-tissue depth under the bone.
//!
//! Values from reference notes marked \[R\] (unconfirmed) are **assumptions**: the stiffness
//! band 0.5–2 N/mm near 1 N, the area "tens of mm² at 1 N", the pad radius ~8 mm.

use crate::error::ContactError;
use serde::{Deserialize, Serialize};

/// Parameters of the fingertip pad (SI units; the suffix names the unit).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PadParams {
    /// Stiffness at zero indentation `k₀`, N/m. Default 300 N/m (0.3 N/mm): with
    /// `b` it gives 1.3 N/mm at 1 N, inside the 0.5–2 N/mm band near 1 N
    /// (Pawluk & Howe 1999, Serina et al. 1997; the band is \[R\]: **assumption**).
    pub k0_n_per_m: f64,
    /// Exponential rate `b`, 1/m. Default 1000 /m (1 /mm): the indentation at 1 N is
    /// `ln(1 + b/k₀)/b` = 1.47 mm and at 10 N 3.5 mm (**assumption**, chosen with `k₀`).
    pub b_per_m: f64,
    /// Area coefficient `A₁` (area at 1 N), m². Default 50 mm² (**assumption**, "tens of
    /// mm² at 1 N", \[R\]).
    pub area_1n_m2: f64,
    /// Area exponent `p`. Default 1/3 (**assumption**: slower than Hertz's 2/3, see the
    /// module documentation).
    pub area_exponent: f64,
    /// Pad radius `R`, m: caps the contact area at `π R²` and sizes the pressure map.
    /// Default 8 mm (\[R\]: **assumption**).
    pub radius_m: f64,
    /// Soft-tissue depth under the bone `d`, m: the undeformed pad apex lies `d` beyond
    /// the bone along the pad normal. Default 5 mm (**assumption**; the force at `δ = d`
    /// is 44 N at the defaults, beyond the device's 20 N peak).
    pub depth_m: f64,
}

impl Default for PadParams {
    fn default() -> Self {
        PadParams {
            k0_n_per_m: 300.0,
            b_per_m: 1000.0,
            area_1n_m2: 50e-6,
            area_exponent: 1.0 / 3.0,
            radius_m: 8e-3,
            depth_m: 5e-3,
        }
    }
}

fn check(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<(), ContactError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ContactError::Param {
            block: "pad",
            name,
            value,
            range,
        })
    }
}

impl PadParams {
    /// Checks every field against its physical range.
    pub fn validate(&self) -> Result<(), ContactError> {
        check("k0_n_per_m", self.k0_n_per_m, 10.0, 1e4, "in [10, 1e4] N/m")?;
        check("b_per_m", self.b_per_m, 10.0, 1e4, "in [10, 1e4] 1/m")?;
        check("area_1n_m2", self.area_1n_m2, 1e-6, 5e-4, "in [1, 500] mm²")?;
        check("area_exponent", self.area_exponent, 0.0, 0.9, "in [0, 0.9]")?;
        check("radius_m", self.radius_m, 2e-3, 20e-3, "in [2, 20] mm")?;
        check("depth_m", self.depth_m, 1e-3, 15e-3, "in [1, 15] mm")?;
        Ok(())
    }
}

/// The pad's constitutive laws (stateless: the pad is elastic here; the relaxation Pawluk
/// & Howe measured is not modelled yet).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pad {
    p: PadParams,
    area_max: f64,
}

impl Pad {
    /// From validated parameters.
    pub fn new(p: PadParams) -> Result<Pad, ContactError> {
        p.validate()?;
        Ok(Pad {
            p,
            area_max: std::f64::consts::PI * p.radius_m * p.radius_m,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PadParams {
        &self.p
    }

    /// Normal force at indentation `δ` (m), N; zero for `δ ≤ 0`.
    pub fn force(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        self.p.k0_n_per_m / self.p.b_per_m * (self.p.b_per_m * delta).exp_m1()
    }

    /// Stiffness `dF/dδ = k₀ + b F` at indentation `δ`, N/m.
    pub fn stiffness(&self, delta: f64) -> f64 {
        self.p.k0_n_per_m + self.p.b_per_m * self.force(delta)
    }

    /// Indentation at force `F` (closed-form inverse), m; zero for `F ≤ 0`.
    pub fn indentation(&self, force: f64) -> f64 {
        if force <= 0.0 {
            return 0.0;
        }
        (self.p.b_per_m * force / self.p.k0_n_per_m).ln_1p() / self.p.b_per_m
    }

    /// `dδ/dF = 1/(k₀ + b F)`, m/N.
    pub fn compliance_at_force(&self, force: f64) -> f64 {
        1.0 / (self.p.k0_n_per_m + self.p.b_per_m * force.max(0.0))
    }

    /// Contact area at force `F`, m²: `min(A₁ F^p, π R²)`.
    pub fn area(&self, force: f64) -> f64 {
        if force <= 0.0 {
            return 0.0;
        }
        (self.p.area_1n_m2 * force.powf(self.p.area_exponent)).min(self.area_max)
    }

    /// The largest contact area `π R²`, m².
    pub fn area_max(&self) -> f64 {
        self.area_max
    }

    /// Force at which the mean pressure `F/A(F)` equals `pressure` (Pa): the inverse of
    /// `F ↦ F/A(F)`, closed form in both branches (power law and capped area), N.
    pub fn force_at_mean_pressure(&self, pressure: f64) -> f64 {
        if pressure <= 0.0 {
            return 0.0;
        }
        let q = 1.0 - self.p.area_exponent;
        // Below the cap: P = F^q / A₁  ⇒  F = (A₁ P)^{1/q}.
        let f = (self.p.area_1n_m2 * pressure).powf(1.0 / q);
        if self.p.area_1n_m2 * f.powf(self.p.area_exponent) <= self.area_max {
            f
        } else {
            pressure * self.area_max
        }
    }

    /// `dF/dP` of [`Pad::force_at_mean_pressure`], m².
    pub fn dforce_dpressure(&self, pressure: f64) -> f64 {
        if pressure <= 0.0 {
            return 0.0;
        }
        let f = self.force_at_mean_pressure(pressure);
        if self.area(f) < self.area_max {
            // F = (A₁P)^{1/q}: dF/dP = F / (q P).
            f / ((1.0 - self.p.area_exponent) * pressure)
        } else {
            self.area_max
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pad() -> Pad {
        match Pad::new(PadParams::default()) {
            Ok(p) => p,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn stiffness_matches_finite_differences() {
        let p = pad();
        for &d in &[1e-4, 5e-4, 1e-3, 2e-3, 3.5e-3] {
            let h = 1e-8;
            let fd = (p.force(d + h) - p.force(d - h)) / (2.0 * h);
            let k = p.stiffness(d);
            assert!((fd - k).abs() <= 1e-6 * k, "δ={d}: fd {fd} vs {k}");
        }
    }

    #[test]
    fn inverse_round_trip() {
        let p = pad();
        for &f in &[1e-6, 1e-3, 0.1, 1.0, 5.0, 20.0] {
            let d = p.indentation(f);
            assert!((p.force(d) - f).abs() <= 1e-12 * f.max(1.0), "F={f}");
        }
        for &d in &[1e-6, 1e-3, 4e-3] {
            assert!((p.indentation(p.force(d)) - d).abs() <= 1e-15);
        }
    }

    #[test]
    fn stiffness_near_one_newton_in_the_literature_band() {
        let p = pad();
        let d = p.indentation(1.0);
        // Finite difference of the force law itself, not the closed-form stiffness.
        let h = 1e-7;
        let k = (p.force(d + h) - p.force(d - h)) / (2.0 * h);
        assert!((500.0..=2000.0).contains(&k), "stiffness at 1 N = {k} N/m");
        let a = p.area(1.0);
        assert!((10e-6..=100e-6).contains(&a), "area at 1 N = {a} m²");
    }

    #[test]
    fn mean_pressure_inverse_round_trip() {
        let p = pad();
        for &f in &[1e-4, 0.01, 1.0, 10.0, 100.0] {
            let pr = f / p.area(f);
            let back = p.force_at_mean_pressure(pr);
            assert!((back - f).abs() <= 1e-10 * f, "F={f}: {back}");
            let h = 1e-6 * pr;
            let fd =
                (p.force_at_mean_pressure(pr + h) - p.force_at_mean_pressure(pr - h)) / (2.0 * h);
            let an = p.dforce_dpressure(pr);
            assert!((fd - an).abs() <= 1e-5 * an, "F={f}: fd {fd} vs {an}");
        }
    }

    #[test]
    fn validate_names_the_field() {
        let bad = PadParams {
            radius_m: -1.0,
            ..PadParams::default()
        };
        let e = bad.validate().map_err(|e| e.to_string());
        assert_eq!(
            e,
            Err("pad.radius_m = -1: must be in [2, 20] mm".to_string())
        );
    }
}
