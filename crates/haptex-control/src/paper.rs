//! The paper's published values (Tables 1–3 as cleaned in the project's reading notes) and
//! their comparison with a computed design.
//!
//! Every paper value here is quoted from the paper; every model value comes from
//! [`crate::design::design`]. Where they differ by more than 2 % the comparison carries a
//! one-line explanation of why.

use crate::design::Design;
use serde::Serialize;

/// Table 1: `s_u`, Hz.
pub const S_U_HZ: f64 = 2.1;
/// Table 1: `s_g`, Hz.
pub const S_G_HZ: f64 = 43.7;
/// Table 1: `s_r`, Hz.
pub const S_R_HZ: f64 = 131.4;
/// Sec. 5.2: `s_u',max`, Hz.
pub const S_U_PRIME_HZ: f64 = 7.1;
/// Sec. 5.1: `s_p`, Hz.
pub const S_P_HZ: f64 = 27.8;
/// Table 2: `K_v`, N·s/m.
pub const K_V: f64 = 98.4;
/// Table 2: velocity bandwidth `s_V`, Hz.
pub const S_V_HZ: f64 = 20.6;
/// Table 2: velocity phase margin, degrees.
pub const PM_V_DEG: f64 = 60.0;
/// Table 2: velocity gain margin, dB.
pub const GM_V_DB: f64 = 8.2;
/// Sec. 5.1: required attenuation at `s_r`, dB.
pub const ATTENUATION_DB: f64 = 30.0;
/// Table 3: `K_f`, m/(s·N).
pub const K_F: f64 = 0.52;
/// Sec. 5.2: upper limit `K_F = s_V/K_u,max` (as 2π·20.6/100).
pub const K_F_UPPER: f64 = 1.29;
/// Table 3: force bandwidth, Hz.
pub const BW_F_HZ: f64 = 23.6;
/// Table 3: force phase margin, degrees.
pub const PM_F_DEG: f64 = 54.4;
/// Table 3: force gain margin, dB.
pub const GM_F_DB: f64 = 5.9;
/// Sec. 5.2: static error, %.
pub const STATIC_ERROR_PCT: f64 = 1.96;
/// Sec. 5.2: 0.2 N at 0.1 m/s, as N/(m/s).
pub const DISTURBANCE_N_PER_MPS: f64 = 2.0;

/// The paper's values, for the JSON output.
#[derive(Clone, Debug, Serialize)]
pub struct PaperValues {
    /// Table 1 frequencies, Hz.
    pub s_u_hz: f64,
    /// Hz.
    pub s_g_hz: f64,
    /// Hz.
    pub s_r_hz: f64,
    /// Hz.
    pub s_u_prime_hz: f64,
    /// Sec. 5.1.
    pub s_p_hz: f64,
    /// Table 2.
    pub k_v: f64,
    /// Table 2.
    pub velocity_bandwidth_hz: f64,
    /// Table 2.
    pub velocity_phase_margin_deg: f64,
    /// Table 2.
    pub velocity_gain_margin_db: f64,
    /// Sec. 5.1 requirement.
    pub attenuation_at_s_r_db: f64,
    /// Table 3.
    pub k_f: f64,
    /// Sec. 5.2.
    pub k_f_upper: f64,
    /// Table 3.
    pub force_bandwidth_hz: f64,
    /// Table 3.
    pub force_phase_margin_deg: f64,
    /// Table 3.
    pub force_gain_margin_db: f64,
    /// Sec. 5.2.
    pub static_error_pct: f64,
    /// Sec. 5.2.
    pub disturbance_n_per_mps: f64,
}

/// The paper's values.
pub fn values() -> PaperValues {
    PaperValues {
        s_u_hz: S_U_HZ,
        s_g_hz: S_G_HZ,
        s_r_hz: S_R_HZ,
        s_u_prime_hz: S_U_PRIME_HZ,
        s_p_hz: S_P_HZ,
        k_v: K_V,
        velocity_bandwidth_hz: S_V_HZ,
        velocity_phase_margin_deg: PM_V_DEG,
        velocity_gain_margin_db: GM_V_DB,
        attenuation_at_s_r_db: ATTENUATION_DB,
        k_f: K_F,
        k_f_upper: K_F_UPPER,
        force_bandwidth_hz: BW_F_HZ,
        force_phase_margin_deg: PM_F_DEG,
        force_gain_margin_db: GM_F_DB,
        static_error_pct: STATIC_ERROR_PCT,
        disturbance_n_per_mps: DISTURBANCE_N_PER_MPS,
    }
}

/// One row of the model-versus-paper table.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// Unit.
    pub unit: &'static str,
    /// The model's value (`None` where the model has none).
    pub model: Option<f64>,
    /// The paper's value.
    pub paper: f64,
    /// `(model − paper)/paper`.
    pub rel_diff: Option<f64>,
    /// Why they differ (empty when within 2 %).
    pub explanation: String,
}

fn row(
    quantity: &str,
    unit: &'static str,
    model: Option<f64>,
    paper: f64,
    why: String,
) -> Comparison {
    let rel = model.map(|m| (m - paper) / paper);
    let explanation = match rel {
        Some(r) if r.abs() <= 0.02 => String::new(),
        _ => why,
    };
    Comparison {
        quantity: quantity.into(),
        unit,
        model,
        paper,
        rel_diff: rel,
        explanation,
    }
}

/// Compare a design (normally the paper design) with the paper's tables.
pub fn compare(d: &Design) -> Vec<Comparison> {
    let v = &d.velocity_loop;
    let f = &d.force_loop;
    let pc = &v.paper_filter_check;
    let rounding =
        "the paper rounds; the model computes from Table 1 masses and stiffnesses".to_string();
    vec![
        row("s_u", "Hz", Some(d.plant.s_u_hz), S_U_HZ, rounding.clone()),
        row("s_g", "Hz", Some(d.plant.s_g_hz), S_G_HZ, rounding.clone()),
        row("s_r", "Hz", Some(d.plant.s_r_hz), S_R_HZ, rounding.clone()),
        row("s_u',max", "Hz", Some(d.plant.s_u_prime_hz), S_U_PRIME_HZ, rounding.clone()),
        row(
            "F_V1 attenuation at s_r",
            "dB",
            Some(pc.attenuation_at_s_r_db),
            ATTENUATION_DB,
            format!(
                "the paper asks for {ATTENUATION_DB} dB but its own filter ({}) gives {:.1} dB at s_r; the same shape with {ATTENUATION_DB} dB needs a cut-off of {}",
                pc.filter.describe(),
                pc.attenuation_at_s_r_db,
                pc.same_shape_at_required_attenuation
                    .map(|c| format!("{:.1} Hz", c.filter.cutoff_hz))
                    .unwrap_or_else(|| "none".into())
            ),
        ),
        row("s_p", "Hz", Some(v.s_p_hz), S_P_HZ, rounding.clone()),
        row("K_v", "N s/m", Some(v.k_v), K_V, rounding.clone()),
        row(
            "velocity bandwidth s_V",
            "Hz",
            v.bandwidth_hz,
            S_V_HZ,
            "the paper does not define s_V; here it is the -3 dB point of v_m/v_ref without the finger spring (with the spring the loop has zero DC gain), from the full Eq. 1 model whose transmission zero s_g lowers the loop gain near s_p".into(),
        ),
        row(
            "velocity phase margin",
            "deg",
            v.phase_margin_deg,
            PM_V_DEG,
            format!(
                "K_v puts the mass line at 0 dB at s_p, but the full model crosses at {} where F_V1 lags less than 60 deg; the paper's 60 deg equals the design lag phi_P, i.e. a mass-line estimate",
                v.crossover_hz.map(|x| format!("{x:.1} Hz")).unwrap_or_else(|| "no frequency".into())
            ),
        ),
        row(
            "velocity gain margin",
            "dB",
            v.gain_margin_db,
            GM_V_DB,
            "the phase crossover lies near the transmission resonance s_r, where the margin depends on the lightly damped resonance and on F_V2; the paper's measurement setup (discrete loop, sensors) is not fully specified".into(),
        ),
        row("K_f", "m/(s N)", Some(f.k_f), K_F, "the auto design uses the margin-based K_f, not the paper's".into()),
        row(
            "K_F upper limit",
            "m/(s N)",
            f.k_f_upper,
            K_F_UPPER,
            "K_F = 2 pi s_V / K_u,max with the model's s_V instead of the paper's 20.6 Hz".into(),
        ),
        row(
            "force bandwidth",
            "Hz",
            f.bandwidth_hz,
            BW_F_HZ,
            format!(
                "K_f K_u,max = {:.0} rad/s puts the force crossover near {:.1} Hz; a closed-loop bandwidth of 23.6 Hz cannot follow from Table 1 with this K_f",
                f.k_f * d.plant.human.k_u_max,
                f.k_f * d.plant.human.k_u_max / (2.0 * std::f64::consts::PI)
            ),
        ),
        row(
            "force phase margin",
            "deg",
            f.phase_margin_deg,
            PM_F_DEG,
            "at the model's lower force crossover the velocity loop and F_f lag less than at the crossover the paper's bandwidth implies".into(),
        ),
        row(
            "force gain margin",
            "dB",
            f.gain_margin_db,
            GM_F_DB,
            "the phase crossover of the force loop sits where the velocity loop's phase rolls off; it follows from the model's velocity loop, which differs from the paper's (see the velocity margins)".into(),
        ),
        row(
            "static error 1/(K_v K_f)",
            "%",
            Some(d.static_error_pct),
            STATIC_ERROR_PCT,
            "K_v and K_f differ from the paper's".into(),
        ),
        row(
            "zero-force disturbance (transparent device)",
            "N/(m/s)",
            Some(d.disturbance_n_per_mps),
            DISTURBANCE_N_PER_MPS,
            format!(
                "the paper rounds 0.1 m/s x K_v/(1+K_v K_f) = {:.3} N to 0.2 N",
                0.1 * d.disturbance_n_per_mps
            ),
        ),
    ]
}
