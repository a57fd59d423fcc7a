//! Material laws of a fabric, in SI, built from its KES-F parameters.
//!
//! **Tensile** (per direction, tension per unit width `T(ε)`, N/m). Loading follows
//! `T_L(ε) = T_m [(1−α)(ε/ε_m)ⁿ + α ε/ε_m]` with `T_m` = 500 gf/cm, `ε_m` = EMT/100 and a
//! small linear share `α` (2 %, so the tangent stiffness at rest is not zero). LT is the
//! ratio of `WT = ∫₀^{ε_m} T_L dε` to the triangle `T_m ε_m/2`, which gives
//! `n = 2(1−α)/(LT−α) − 1`. Unloading from the largest strain reached `(ε_r, T_r)`
//! follows `T_U(ε) = T_r (ε/ε_r)^m`, with `m` set so the recovered energy is RT·(work of
//! loading): `m = T_r ε_r / (RT · W_L(ε_r)) − 1`. Reloading retraces `T_U` up to `ε_r`.
//!
//! **Shear** (force per width `F(γ)`, γ in radians): `F = G γ + F_h`, where `F_h` is a
//! Jenkins element (stiff spring `k_h` in series with a slider) whose slip threshold
//! `h(|γ|)` grows linearly from 2HG/2 at 0.5° to 2HG5/2 at 5° (constant outside), so the
//! loop is 2HG wide at ±0.5° and 2HG5 wide at ±5°, and the mean slope of the two branches
//! between 0.5° and 5° is G.
//!
//! **Bending** (moment per width `M(κ)`, N·m/m): `M = B κ + M_h`, a Jenkins element with
//! threshold 2HB/2, so the loop is 2HB wide and the mean slope is B.
//!
//! **Compression** (pressure `P(t)` on thickness `t`, for the contact layer):
//! `P_L = P₀ + (P_m − P₀) ((T0 − t)/(T0 − TM))^{n_c}` with `P₀` = 0.5 gf/cm² (where T0 is
//! measured) and `P_m` = 50 gf/cm² (where TM is measured); LC fixes `n_c` through WC, RC
//! the unloading exponent.

use crate::fabric::{Fabric, KesKey};
use crate::units::*;
use serde::Serialize;

/// Linear share of the tensile law (keeps a non-zero stiffness at rest).
pub const ALPHA: f64 = 0.02;

/// Stiffness of a Jenkins element's spring (its stick stiffness) over the rigidity in
/// parallel (G for shear, B for bending). KES-F does not measure it: the loop widths are
/// read 8.5° (shear) and 3.5 cm⁻¹ (bending) after the reversal, where the element has long
/// slipped, as long as its stick range `2h/k` is small against them. At 10 it is 0.2° and
/// 0.1 cm⁻¹ for a typical woven fabric (royal-target: `2h/k` from the G, 2HG, B and 2HB
/// that `haptex fabric show royal-target` prints). A larger ratio sharpens the
/// corners of the loop but stiffens the large-scale model's system matrix by as much.
pub const STICK: f64 = 10.0;

/// Tensile law of one direction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tensile {
    /// Tension at EMT (500 gf/cm), N/m.
    pub t_m: f64,
    /// Strain at `t_m` (EMT/100).
    pub eps_m: f64,
    /// Loading exponent.
    pub n: f64,
    /// Resilience RT as a fraction.
    pub rt: f64,
}

impl Tensile {
    /// From LT, EMT (%) and RT (%).
    pub fn from_kes(lt: f64, emt_pct: f64, rt_pct: f64) -> Tensile {
        let n = 2.0 * (1.0 - ALPHA) / (lt - ALPHA).max(1e-3) - 1.0;
        Tensile {
            t_m: gf_per_cm_to_n_per_m(500.0),
            eps_m: percent_to_fraction(emt_pct),
            n: n.max(0.05),
            rt: percent_to_fraction(rt_pct),
        }
    }

    /// Loading tension at strain `e`.
    pub fn loading(&self, e: f64) -> f64 {
        let r = e / self.eps_m;
        if r <= 0.0 {
            // Slack in compression: only the small linear part (the fabric buckles).
            return self.t_m * ALPHA * r;
        }
        self.t_m * ((1.0 - ALPHA) * r.powf(self.n) + ALPHA * r)
    }

    /// Work of loading from 0 to `e` (per area), J/m².
    pub fn loading_work(&self, e: f64) -> f64 {
        let r = (e / self.eps_m).max(0.0);
        self.t_m
            * self.eps_m
            * ((1.0 - ALPHA) * r.powf(self.n + 1.0) / (self.n + 1.0) + ALPHA * r * r / 2.0)
    }

    /// Tension at strain `e` given the largest strain reached `e_r` (history).
    pub fn tension(&self, e: f64, e_r: f64) -> f64 {
        if e >= e_r || e_r <= 0.0 || e <= 0.0 {
            return self.loading(e);
        }
        let t_r = self.loading(e_r);
        let m = t_r * e_r / (self.rt * self.loading_work(e_r)).max(1e-300) - 1.0;
        t_r * (e / e_r).powf(m.max(0.0))
    }
}

/// A Jenkins element (spring `k` in series with a slider of threshold `h`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Jenkins {
    /// Slip of the slider.
    pub slip: f64,
}

impl Jenkins {
    /// Force at displacement `x` with stiffness `k` and threshold `h`; updates the slip.
    pub fn force(&mut self, x: f64, k: f64, h: f64) -> f64 {
        let trial = k * (x - self.slip);
        if trial > h {
            self.slip = x - h / k;
            h
        } else if trial < -h {
            self.slip = x + h / k;
            -h
        } else {
            trial
        }
    }
}

/// Shear law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Shear {
    /// Rigidity, N/m per radian.
    pub g: f64,
    /// Half-width of the loop at 0.5°, N/m.
    pub h_05: f64,
    /// Half-width of the loop at 5°, N/m.
    pub h_5: f64,
    /// Stiffness of the hysteresis spring, N/m per radian.
    pub k_h: f64,
}

impl Shear {
    /// From G (gf/(cm·deg)), 2HG and 2HG5 (gf/cm).
    pub fn from_kes(g: f64, hg: f64, hg5: f64) -> Shear {
        let gs = gf_per_cm_deg_to_n_per_m_rad(g);
        Shear {
            g: gs,
            h_05: gf_per_cm_to_n_per_m(hg) / 2.0,
            h_5: gf_per_cm_to_n_per_m(hg5) / 2.0,
            k_h: STICK * gs,
        }
    }

    /// Threshold at |γ| (radians).
    pub fn threshold(&self, gamma: f64) -> f64 {
        let a = gamma.abs().to_degrees();
        let s = ((a - 0.5) / 4.5).clamp(0.0, 1.0);
        self.h_05 + (self.h_5 - self.h_05) * s
    }

    /// Force per width at γ with the element's history.
    pub fn force(&self, gamma: f64, j: &mut Jenkins) -> f64 {
        self.g * gamma + j.force(gamma, self.k_h, self.threshold(gamma))
    }
}

/// Bending law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bending {
    /// Rigidity, N·m.
    pub b: f64,
    /// Half-width of the loop, N·m/m.
    pub h: f64,
    /// Stiffness of the hysteresis spring, N·m.
    pub k_h: f64,
}

impl Bending {
    /// From B (gf·cm²/cm) and 2HB (gf·cm/cm).
    pub fn from_kes(b: f64, hb: f64) -> Bending {
        let bs = gf_cm2_per_cm_to_n_m(b);
        Bending {
            b: bs,
            h: gf_cm_per_cm_to_n_m_per_m(hb) / 2.0,
            k_h: STICK * bs,
        }
    }

    /// Moment per width at curvature κ (1/m) with the element's history.
    pub fn moment(&self, kappa: f64, j: &mut Jenkins) -> f64 {
        self.b * kappa + j.force(kappa, self.k_h, self.h)
    }
}

/// Compression law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Compression {
    /// Thickness at 0.5 gf/cm², m.
    pub t0: f64,
    /// Thickness at 50 gf/cm², m.
    pub tm: f64,
    /// Reference pressures, Pa.
    pub p0: f64,
    /// Maximum pressure, Pa.
    pub pm: f64,
    /// Loading exponent.
    pub n: f64,
    /// Unloading exponent.
    pub m: f64,
}

impl Compression {
    /// From T0, TM (mm), LC, RC (%).
    pub fn from_kes(t0: f64, tm: f64, lc: f64, rc: f64) -> Compression {
        let (p0, pm) = (gf_per_cm2_to_pa(0.5), gf_per_cm2_to_pa(50.0));
        let n = (pm - p0) / (lc * pm / 2.0 - p0).max(1e-9) - 1.0;
        let wc = (mm_to_m(t0) - mm_to_m(tm)) * (p0 + (pm - p0) / (n + 1.0));
        let m = (pm - p0)
            / (percent_to_fraction(rc) * wc / (mm_to_m(t0) - mm_to_m(tm)) - p0).max(1e-9)
            - 1.0;
        Compression {
            t0: mm_to_m(t0),
            tm: mm_to_m(tm),
            p0,
            pm,
            n: n.max(0.05),
            m: m.max(0.05),
        }
    }

    /// Pressure at thickness `t` on loading (`loading = true`) or unloading.
    pub fn pressure(&self, t: f64, loading: bool) -> f64 {
        let r = ((self.t0 - t) / (self.t0 - self.tm)).max(0.0);
        let e = if loading { self.n } else { self.m };
        self.p0 + (self.pm - self.p0) * r.powf(e)
    }
}

/// All laws of a fabric, warp and weft.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Material {
    /// Areal density, kg/m².
    pub density: f64,
    /// Tensile, warp.
    pub tensile_warp: Tensile,
    /// Tensile, weft.
    pub tensile_weft: Tensile,
    /// Shear (the mean of the warp and weft values: one shear angle).
    pub shear: Shear,
    /// Bending, warp.
    pub bending_warp: Bending,
    /// Bending, weft.
    pub bending_weft: Bending,
    /// Compression.
    pub compression: Compression,
    /// Mean friction coefficient (piano-wire probe; the contact layer's starting value).
    pub miu: f64,
    /// Roughness, m.
    pub smd_m: f64,
}

impl Material {
    /// From a validated fabric.
    pub fn from_fabric(f: &Fabric) -> Material {
        let mean = |k: KesKey| 0.5 * (f.warp(k) + f.weft(k));
        Material {
            density: mg_per_cm2_to_kg_per_m2(f.value(KesKey::W)),
            tensile_warp: Tensile::from_kes(
                f.warp(KesKey::Lt),
                f.warp(KesKey::Emt),
                f.warp(KesKey::Rt),
            ),
            tensile_weft: Tensile::from_kes(
                f.weft(KesKey::Lt),
                f.weft(KesKey::Emt),
                f.weft(KesKey::Rt),
            ),
            shear: Shear::from_kes(mean(KesKey::G), mean(KesKey::TwoHg), mean(KesKey::TwoHg5)),
            bending_warp: Bending::from_kes(f.warp(KesKey::B), f.warp(KesKey::TwoHb)),
            bending_weft: Bending::from_kes(f.weft(KesKey::B), f.weft(KesKey::TwoHb)),
            compression: Compression::from_kes(
                f.value(KesKey::T0),
                f.value(KesKey::Tm),
                f.value(KesKey::Lc),
                f.value(KesKey::Rc),
            ),
            miu: mean(KesKey::Miu),
            smd_m: mean(KesKey::Smd) * 1e-6,
        }
    }
}
