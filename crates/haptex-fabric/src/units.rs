//! KES-F units to SI, by named functions (the only place where KES units are converted).
//!
//! Standard gravity `g₀ = 9.80665 m/s²`, so `1 gf = 9.80665e-3 N`.

/// One gram-force in newtons.
pub const GF: f64 = 9.80665e-3;

/// Weight per area: mg/cm² → kg/m² (×0.01).
pub fn mg_per_cm2_to_kg_per_m2(x: f64) -> f64 {
    x * 1e-6 / 1e-4
}

/// Force per width: gf/cm → N/m (×0.980665).
pub fn gf_per_cm_to_n_per_m(x: f64) -> f64 {
    x * GF / 1e-2
}

/// Energy per area: gf·cm/cm² → J/m² (×0.980665; 1 gf·cm/cm² = 1 gf/cm). The project's
/// reference notes print ×0.0980665, which is off by ten: 1 gf·cm = 9.80665e-5 J and
/// 1 cm² = 1e-4 m².
pub fn gf_cm_per_cm2_to_j_per_m2(x: f64) -> f64 {
    x * GF * 1e-2 / 1e-4
}

/// Bending rigidity per width: gf·cm²/cm → N·m (moment per width per curvature; ×9.80665e-5).
pub fn gf_cm2_per_cm_to_n_m(x: f64) -> f64 {
    x * GF * 1e-4 / 1e-2
}

/// Bending moment per width: gf·cm/cm → N·m/m (×9.80665e-3).
pub fn gf_cm_per_cm_to_n_m_per_m(x: f64) -> f64 {
    x * GF * 1e-2 / 1e-2
}

/// Shear rigidity: gf/(cm·deg) → N/m per radian (×0.980665 × 180/π).
pub fn gf_per_cm_deg_to_n_per_m_rad(x: f64) -> f64 {
    gf_per_cm_to_n_per_m(x) * 180.0 / std::f64::consts::PI
}

/// Pressure: gf/cm² → Pa (×98.0665).
pub fn gf_per_cm2_to_pa(x: f64) -> f64 {
    x * GF / 1e-4
}

/// Length: mm → m.
pub fn mm_to_m(x: f64) -> f64 {
    x * 1e-3
}

/// Curvature: cm⁻¹ → m⁻¹.
pub fn per_cm_to_per_m(x: f64) -> f64 {
    x * 100.0
}

/// Percent → fraction.
pub fn percent_to_fraction(x: f64) -> f64 {
    x / 100.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_match_the_reference_factors() {
        // Factors from the reference notes (fabrics.md), except WT (see its doc).
        assert!((mg_per_cm2_to_kg_per_m2(1.0) - 0.01).abs() < 1e-15);
        assert!((gf_cm_per_cm2_to_j_per_m2(1.0) - 0.980665).abs() < 1e-12);
        assert!((gf_cm2_per_cm_to_n_m(1.0) - 9.80665e-5).abs() < 1e-15);
        assert!((gf_cm_per_cm_to_n_m_per_m(1.0) - 9.80665e-3).abs() < 1e-15);
        assert!((gf_per_cm_to_n_per_m(500.0) - 490.3325).abs() < 1e-9);
        assert!((gf_per_cm_deg_to_n_per_m_rad(1.0) - 0.980665 * 57.29577951308232).abs() < 1e-9);
        assert!((gf_per_cm2_to_pa(50.0) - 4903.325).abs() < 1e-9);
    }
}
