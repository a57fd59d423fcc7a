//! The dimensioning procedure of paper Sec. 5 for the loop of Fig. 6.
//!
//! ```text
//! F_des − F_u → F_f(s) → K_f → v_ref;   v_ref − F_V2(s)·v_m → F_V1(s) → K_v → F_m;   v_m = s X_m
//! ```
//!
//! **Velocity loop.** Open loop `L_v = K_v F_V1 F_V2 P_v` with `P_v = v_m/F_m = s·(Eq. 1)`
//! for the stiffest user. `K_v = M_tot·s_p` (`s_p` in rad/s) puts the mass line
//! `K_v/(M_tot s)` at 0 dB at `s_p`. With the user's spring, `P_v(0) = 0`: the closed
//! velocity loop `T_v = K_v F_V1 P_v / (1 + L_v)` has zero DC gain, so its bandwidth is
//! defined here on the same loop with the finger spring removed (`K_u = 0`, finger mass and
//! damping kept): the −3 dB frequency of `T_v` relative to its DC gain (`s_V`).
//!
//! **Force loop.** `L_f = F_f K_f · [K_v F_V1 / (1 + L_v)] · F_u/F_m`, with
//! `F_u/F_m = Eq. 1 · Eq. 2`; `F_f` a 2nd-order Butterworth at `s_u',max`. Its DC gain is
//! exactly `K_f K_v F_V1(0)` (the springs in series make `X_m/F_m · F_u/X_m = 1` at DC), so
//! the static error is `1/(1 + K_f K_v F_V1(0))`, which the paper approximates by
//! `1/(K_v K_f)`. The bandwidth is the −3 dB frequency of `L_f/(1 + L_f)` relative to DC.
//!
//! **Disturbance at zero force.** The user moves at constant speed `v` and the loop tries to
//! hold `F_u = 0`. In steady state the filters are at their DC gains, `v_ref = −K_f F_u` and
//! `F_m = K_v (v_ref − v)`. A transparent device passes `F_u = F_m`, so
//! `F_u = −K_v v/(1 + K_v K_f) ≈ −v/K_f`. A device with viscosities `C_m + C_g` needs
//! `F_m = F_u + (C_m + C_g) v` to move at `v`, so `F_u = −(K_v + C_m + C_g) v/(1 + K_v K_f)`.
//!
//! **Discrete loop.** At `T = 1 ms`: `P_xd = ZOH(X_m/F_m)`, `P_fd = ZOH(F_u/F_m)` (both
//! from the held motor force), encoder differentiation `D(z) = (z−1)/(T z)`, one sample of
//! computation delay `z⁻¹` on the motor command, filters by Tustin prewarped at their
//! cut-off when it lies below 0.9·Nyquist (plain Tustin above: the paper's `F_V2` sits at
//! 500 Hz, the Nyquist frequency itself, where prewarping is undefined).

use crate::search::{Candidate, FilterSpec, SearchSpace, evaluate_shape, filter_search};
use haptex_device::{DeviceParams, HumanParams, ParamError, Plant};
use haptex_lti::discretize::{Method, c2d};
use haptex_lti::filters::{first_order_lowpass, lowpass};
use haptex_lti::freq::{
    Crossing, GainSweep, Margins, bandwidth_below, logspace, margins_from_samples, margins_on,
    sample,
};
use haptex_lti::tf::Block;
use haptex_lti::{Complex64, Family, LtiError, Tf, hz_to_rad, rad_to_hz};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Errors of the design procedure.
#[derive(Debug, Error)]
pub enum DesignError {
    /// Bad model parameters.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A numerical step failed.
    #[error(transparent)]
    Lti(#[from] LtiError),
    /// Bad design options, naming the option.
    #[error("design option `{key}` = {value} is invalid: {why}")]
    Option {
        /// Option name as in the parameter file (`design.<key>`).
        key: &'static str,
        /// The value given.
        value: f64,
        /// What is required.
        why: &'static str,
    },
    /// A step of the procedure found nothing.
    #[error("{0}")]
    Infeasible(String),
}

/// Options of the design procedure, overridable from the `[design]` table of a parameter
/// file. Defaults reproduce the paper's choices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignOptions {
    /// Allowed lag of `F_V1`, degrees (`φ_P`).
    pub phi_p_deg: f64,
    /// Required attenuation of `F_V1` at `s_r`, dB (`A`).
    pub attenuation_db: f64,
    /// Velocity-feedback filter `F_V2` (first order) cut-off, Hz.
    pub fv2_cutoff_hz: f64,
    /// The paper's `F_V1` family: `chebyshev1`, `butterworth`, `bessel`, `chebyshev2`, `elliptic`.
    pub fv1_family: String,
    /// The paper's `F_V1` order.
    pub fv1_order: usize,
    /// The paper's `F_V1` ripple (Chebyshev I, elliptic), dB.
    pub fv1_ripple_db: f64,
    /// The paper's `F_V1` stop-band depth (Chebyshev II, elliptic), dB.
    pub fv1_stop_db: f64,
    /// The paper's `F_V1` cut-off, Hz.
    pub fv1_cutoff_hz: f64,
    /// Order of the Butterworth `F_f` (cut-off at `s_u',max`).
    pub ff_order: usize,
    /// Force gain `K_f` of the paper's design, m/(s·N).
    pub k_f: f64,
    /// Phase margin the margin-based `K_f` must keep for every user, degrees.
    pub pm_min_deg: f64,
    /// Gain margin the margin-based `K_f` must keep for every user, dB.
    pub gm_min_db: f64,
    /// Control period, s.
    pub dt_s: f64,
    /// Number of users in the robustness sweep (log-spaced in `K_u`).
    pub sweep_points: usize,
    /// The sweep runs from `human.k_u_min` to this multiple of `human.k_u_max`.
    pub sweep_beyond_max: f64,
    /// What the filter search tries.
    pub search: SearchSpace,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            phi_p_deg: 60.0,
            attenuation_db: 30.0,
            fv2_cutoff_hz: 500.0,
            fv1_family: "chebyshev1".into(),
            fv1_order: 3,
            fv1_ripple_db: 1.0,
            fv1_stop_db: 40.0,
            fv1_cutoff_hz: 59.6,
            ff_order: 2,
            k_f: 0.52,
            pm_min_deg: 45.0,
            gm_min_db: 6.0,
            dt_s: 1e-3,
            sweep_points: 12,
            sweep_beyond_max: 2.0,
            search: SearchSpace::default(),
        }
    }
}

impl DesignOptions {
    /// Check ranges; errors name `design.<key>`.
    pub fn validate(&self) -> Result<(), DesignError> {
        let pos = |key: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(DesignError::Option {
                    key,
                    value: v,
                    why: "it must be finite and > 0",
                })
            }
        };
        pos("phi_p_deg", self.phi_p_deg)?;
        if self.phi_p_deg >= 180.0 {
            return Err(DesignError::Option {
                key: "phi_p_deg",
                value: self.phi_p_deg,
                why: "the allowed lag must be below 180 degrees",
            });
        }
        pos("attenuation_db", self.attenuation_db)?;
        pos("fv2_cutoff_hz", self.fv2_cutoff_hz)?;
        pos("fv1_cutoff_hz", self.fv1_cutoff_hz)?;
        pos("fv1_ripple_db", self.fv1_ripple_db)?;
        pos("fv1_stop_db", self.fv1_stop_db)?;
        pos("k_f", self.k_f)?;
        pos("pm_min_deg", self.pm_min_deg)?;
        pos("gm_min_db", self.gm_min_db)?;
        pos("dt_s", self.dt_s)?;
        pos("sweep_beyond_max", self.sweep_beyond_max)?;
        if self.sweep_points < 2 || self.sweep_points > 200 {
            return Err(DesignError::Option {
                key: "sweep_points",
                value: self.sweep_points as f64,
                why: "a sweep needs between 2 and 200 users",
            });
        }
        if self.search.max_order == 0 || self.search.max_order > 12 {
            return Err(DesignError::Option {
                key: "search.max_order",
                value: self.search.max_order as f64,
                why: "the search tries orders 1 to at most 12",
            });
        }
        for (key, list) in [
            (
                "search.chebyshev1_ripples_db",
                &self.search.chebyshev1_ripples_db,
            ),
            (
                "search.elliptic_ripples_db",
                &self.search.elliptic_ripples_db,
            ),
        ] {
            if list.len() > 20
                || list
                    .iter()
                    .any(|r| !(r.is_finite() && *r > 0.0 && *r < 20.0))
            {
                return Err(DesignError::Option {
                    key,
                    value: list
                        .iter()
                        .copied()
                        .find(|r| !(r.is_finite() && *r > 0.0 && *r < 20.0))
                        .unwrap_or(list.len() as f64),
                    why: "ripples must be finite, between 0 and 20 dB, at most 20 of them",
                });
            }
        }
        if self.search.stop_band_extra_db.len() > 20
            || self
                .search
                .stop_band_extra_db
                .iter()
                .any(|e| !(e.is_finite() && *e >= 0.0 && *e <= 100.0))
        {
            return Err(DesignError::Option {
                key: "search.stop_band_extra_db",
                value: self
                    .search
                    .stop_band_extra_db
                    .iter()
                    .copied()
                    .find(|e| !(e.is_finite() && *e >= 0.0 && *e <= 100.0))
                    .unwrap_or(self.search.stop_band_extra_db.len() as f64),
                why: "extra stop-band depths must be finite, 0 to 100 dB, at most 20 of them",
            });
        }
        if self.fv1_order == 0 || self.fv1_order > haptex_lti::filters::MAX_ORDER {
            return Err(DesignError::Option {
                key: "fv1_order",
                value: self.fv1_order as f64,
                why: "the order must be between 1 and 24",
            });
        }
        if self.ff_order == 0 || self.ff_order > haptex_lti::filters::MAX_ORDER {
            return Err(DesignError::Option {
                key: "ff_order",
                value: self.ff_order as f64,
                why: "the order must be between 1 and 24",
            });
        }
        let nyq = 0.5 / self.dt_s;
        for (key, f) in [
            ("fv1_cutoff_hz", self.fv1_cutoff_hz),
            ("fv2_cutoff_hz", self.fv2_cutoff_hz),
        ] {
            if f > nyq {
                return Err(DesignError::Option {
                    key,
                    value: f,
                    why: "the cut-off must not exceed the Nyquist frequency 1/(2 dt_s)",
                });
            }
        }
        self.paper_family()?;
        Ok(())
    }

    fn paper_family(&self) -> Result<Family, DesignError> {
        Ok(match self.fv1_family.as_str() {
            "butterworth" => Family::Butterworth,
            "chebyshev1" => Family::Chebyshev1 {
                ripple_db: self.fv1_ripple_db,
            },
            "chebyshev2" => Family::Chebyshev2 {
                stop_db: self.fv1_stop_db,
            },
            "bessel" => Family::Bessel {
                norm: haptex_lti::BesselNorm::Phase,
            },
            "elliptic" => Family::Elliptic {
                ripple_db: self.fv1_ripple_db,
                stop_db: self.fv1_stop_db,
            },
            _ => {
                return Err(DesignError::Infeasible(format!(
                    "design option `fv1_family` = {:?} is not one of butterworth, chebyshev1, chebyshev2, bessel, elliptic",
                    self.fv1_family
                )));
            }
        })
    }

    /// The paper's `F_V1`.
    pub fn paper_filter(&self) -> Result<FilterSpec, DesignError> {
        Ok(FilterSpec::new(
            self.paper_family()?,
            self.fv1_order,
            self.fv1_cutoff_hz,
        ))
    }
}

/// Which design a run reports first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DesignKind {
    /// The paper's filter and `K_f`.
    Paper,
    /// The search winner and the margin-based `K_f`.
    Auto,
}

/// Margins in user units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopMargins {
    /// Worst gain margin, dB (`None`: infinite).
    pub gain_margin_db: Option<f64>,
    /// Where it is measured, Hz.
    pub phase_crossover_hz: Option<f64>,
    /// Worst phase margin, degrees (`None`: no gain crossover).
    pub phase_margin_deg: Option<f64>,
    /// Gain crossover where it is measured, Hz.
    pub crossover_hz: Option<f64>,
    /// Every gain crossover `(Hz, PM°)`.
    pub gain_crossings: Vec<(f64, f64)>,
    /// Every phase crossover `(Hz, GM dB)`.
    pub phase_crossings: Vec<(f64, f64)>,
    /// All closed-loop poles strictly stable.
    pub closed_loop_stable: bool,
}

impl LoopMargins {
    fn from(m: &Margins, stable: bool) -> Self {
        let conv = |v: &[Crossing]| v.iter().map(|c| (rad_to_hz(c.w), c.margin)).collect();
        LoopMargins {
            gain_margin_db: m.gain_margin_db,
            phase_crossover_hz: m.phase_crossover_rad_s.map(rad_to_hz),
            phase_margin_deg: m.phase_margin_deg,
            crossover_hz: m.gain_crossover_rad_s.map(rad_to_hz),
            gain_crossings: conv(&m.gain_crossings),
            phase_crossings: conv(&m.phase_crossings),
            closed_loop_stable: stable,
        }
    }
}

/// Plant frequencies (Hz) and mass of the design case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlantSummary {
    /// `s_u`, Hz.
    pub s_u_hz: f64,
    /// `s_g`, Hz.
    pub s_g_hz: f64,
    /// `s_r`, Hz.
    pub s_r_hz: f64,
    /// `s_u'` of the stiffest user, Hz.
    pub s_u_prime_hz: f64,
    /// `M_tot`, kg.
    pub m_tot_kg: f64,
    /// `M_r`, kg.
    pub m_r_kg: f64,
    /// Parameters used.
    pub device: DeviceParams,
    /// Human parameters used.
    pub human: HumanParams,
}

/// The velocity loop of a design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VelocityLoop {
    /// `F_V1`.
    pub filter: FilterSpec,
    /// `F_V2` cut-off, Hz.
    pub fv2_cutoff_hz: f64,
    /// Attenuation of `F_V1` at `s_r`, dB (positive = attenuation).
    pub attenuation_at_s_r_db: f64,
    /// Where the lag of `F_V1` reaches `φ_P`, Hz.
    pub s_p_hz: f64,
    /// `K_v = M_tot · 2π s_p`, N·s/m.
    pub k_v: f64,
    /// Worst-margin gain crossover, Hz.
    pub crossover_hz: Option<f64>,
    /// Worst phase margin, degrees.
    pub phase_margin_deg: Option<f64>,
    /// Worst gain margin, dB.
    pub gain_margin_db: Option<f64>,
    /// `s_V`: −3 dB bandwidth of `T_v` relative to DC with the finger spring removed, Hz.
    pub bandwidth_hz: Option<f64>,
    /// All crossings and stability.
    pub margins: LoopMargins,
    /// The ranked filter search (all candidates, with their feasibility on this plant).
    pub filter_search: Vec<RankedCandidate>,
    /// The paper's filter evaluated with the search's rule.
    pub paper_filter_check: PaperFilterCheck,
}

/// A search candidate judged as the velocity-loop filter of the design plant: with
/// `K_v = M_tot s_p`, the velocity loop must close stably with the required margins, both
/// continuous and as sampled at `dt_s`, and `s_p` must stay below the anti-resonance `s_g`
/// (paper Sec. 5.1: the velocity bandwidth is kept below `s_g`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RankedCandidate {
    /// The candidate.
    #[serde(flatten)]
    pub candidate: Candidate,
    /// `K_v` it implies, N·s/m.
    pub k_v: f64,
    /// Velocity-loop phase margin with it, degrees.
    pub velocity_phase_margin_deg: Option<f64>,
    /// Velocity-loop gain margin with it, dB.
    pub velocity_gain_margin_db: Option<f64>,
    /// Closed velocity loop stable.
    pub velocity_stable: bool,
    /// Sampled velocity-loop phase margin with it, degrees.
    pub discrete_velocity_phase_margin_deg: Option<f64>,
    /// Sampled velocity-loop gain margin with it, dB.
    pub discrete_velocity_gain_margin_db: Option<f64>,
    /// Sampled closed velocity loop stable.
    pub discrete_velocity_stable: bool,
    /// All requirements met.
    pub feasible: bool,
    /// Why not, when not.
    pub infeasible_because: Option<String>,
}

/// What the ranking of candidates shares: the plant's continuous and sampled parts.
struct RankContext {
    plant: Plant,
    p_v: Block,
    fv2: Tf,
    fb_d: Block,
    delay: Tf,
    grid: Vec<f64>,
    grid_d: Vec<f64>,
    /// `F_V2 P_v` sampled on `grid` (shared by every candidate).
    fb_samples: Vec<Complex64>,
    /// `z⁻¹ F_V2d D P_xd` sampled on `grid_d`.
    fb_d_samples: Vec<Complex64>,
}

impl RankContext {
    fn new(plant: Plant, opts: &DesignOptions) -> Result<Self, DesignError> {
        let dt = opts.dt_s;
        let fv2 = first_order_lowpass(hz_to_rad(opts.fv2_cutoff_hz))?.to_tf()?;
        let mut notes = Vec::new();
        let fv2d = tustin_filter(&fv2, opts.fv2_cutoff_hz, dt, "F_V2", &mut notes)?;
        let p_xd = c2d(&plant.xm_over_fm()?, dt, Method::Zoh)?;
        let diff = Tf::discrete(vec![1.0 / dt, -1.0 / dt], vec![1.0, 0.0], dt)?;
        let p_v = Block::Tf(plant.vm_over_fm()?);
        let fb_d = Block::Tf(fv2d).then(Block::Tf(diff)).then(Block::Tf(p_xd));
        let delay = Tf::delay(dt)?;
        let grid = design_grid();
        let grid_d = discrete_grid(dt);
        let fb = Block::Tf(fv2.clone()).then(p_v.clone());
        let fb_samples = sample(&fb, &grid);
        let fb_d_samples = sample(&Block::Tf(delay.clone()).then(fb_d.clone()), &grid_d);
        Ok(RankContext {
            plant,
            p_v,
            fv2,
            fb_d,
            delay,
            grid,
            grid_d,
            fb_samples,
            fb_d_samples,
        })
    }
}

fn margin_problems(what: &str, m: &LoopMargins, opts: &DesignOptions, why: &mut Vec<String>) {
    if !m.closed_loop_stable {
        why.push(format!("the {what} velocity loop is unstable"));
        return;
    }
    if let Some(pm) = m.phase_margin_deg
        && pm < opts.pm_min_deg
    {
        why.push(format!("{what} PM {pm:.1} deg < {} deg", opts.pm_min_deg));
    }
    if let Some(gm) = m.gain_margin_db
        && gm < opts.gm_min_db
    {
        why.push(format!("{what} GM {gm:.1} dB < {} dB", opts.gm_min_db));
    }
}

fn rank_candidate(
    c: Candidate,
    ctx: &RankContext,
    opts: &DesignOptions,
) -> Result<RankedCandidate, DesignError> {
    let plant = &ctx.plant;
    let fv1 = tf_of(&c.filter)?;
    let k_v = plant.m_tot() * hz_to_rad(c.s_p_hz);
    let l_v = Block::Tf(fv1.scale(k_v))
        .then(Block::Tf(ctx.fv2.clone()))
        .then(ctx.p_v.clone());
    let fv1_zpk = lowpass(
        c.filter.family,
        c.filter.order,
        hz_to_rad(c.filter.cutoff_hz),
    )?;
    let samples: Vec<Complex64> = ctx
        .grid
        .iter()
        .zip(&ctx.fb_samples)
        .map(|(&w, fb)| fv1_zpk.freq(w) * k_v * fb)
        .collect();
    let m = LoopMargins::from(
        &margins_from_samples(&l_v, &ctx.grid, &samples)?,
        closed_loop_stable(&l_v)?,
    );
    let mut why = Vec::new();
    if c.s_p_hz >= rad_to_hz(plant.s_g()) {
        why.push(format!(
            "s_p = {:.1} Hz is not below s_g = {:.1} Hz",
            c.s_p_hz,
            rad_to_hz(plant.s_g())
        ));
    }
    margin_problems("continuous", &m, opts, &mut why);
    // The same loop as it runs.
    let mut notes = Vec::new();
    let fv1d = tustin_filter(&fv1, c.filter.cutoff_hz, opts.dt_s, "F_V1", &mut notes)?;
    let l_vd = Block::Tf(ctx.delay.clone())
        .then(Block::Tf(fv1d.scale(k_v)))
        .then(ctx.fb_d.clone());
    let fv1d_zpk = fv1_zpk.c2d_tustin(opts.dt_s, tustin_prewarp(c.filter.cutoff_hz, opts.dt_s))?;
    let samples_d: Vec<Complex64> = ctx
        .grid_d
        .iter()
        .zip(&ctx.fb_d_samples)
        .map(|(&w, fb)| fv1d_zpk.freq(w) * k_v * fb)
        .collect();
    let md = LoopMargins::from(
        &margins_from_samples(&l_vd, &ctx.grid_d, &samples_d)?,
        closed_loop_stable(&l_vd)?,
    );
    margin_problems("sampled", &md, opts, &mut why);
    Ok(RankedCandidate {
        candidate: c,
        k_v,
        velocity_phase_margin_deg: m.phase_margin_deg,
        velocity_gain_margin_db: m.gain_margin_db,
        velocity_stable: m.closed_loop_stable,
        discrete_velocity_phase_margin_deg: md.phase_margin_deg,
        discrete_velocity_gain_margin_db: md.gain_margin_db,
        discrete_velocity_stable: md.closed_loop_stable,
        feasible: why.is_empty(),
        infeasible_because: if why.is_empty() {
            None
        } else {
            Some(why.join("; "))
        },
    })
}

/// The filter search of Sec. 5.1 with each candidate judged on the design plant.
pub fn ranked_filter_search(
    device: &DeviceParams,
    human: &HumanParams,
    opts: &DesignOptions,
) -> Result<Vec<RankedCandidate>, DesignError> {
    device.validate()?;
    human.validate()?;
    opts.validate()?;
    let plant = Plant::new(*device, human.stiffest())?;
    let raw = filter_search(
        &opts.search,
        plant.s_r(),
        opts.attenuation_db,
        opts.phi_p_deg,
    )?;
    let ctx = RankContext::new(plant, opts)?;
    raw.into_iter()
        .map(|c| rank_candidate(c, &ctx, opts))
        .collect()
}

/// The paper's `F_V1` measured against the search's rule.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperFilterCheck {
    /// The filter.
    pub filter: FilterSpec,
    /// Its attenuation at `s_r`, dB.
    pub attenuation_at_s_r_db: f64,
    /// Its `s_p`, Hz.
    pub s_p_hz: f64,
    /// `s_r − s_p`, Hz.
    pub metric_hz: f64,
    /// The same shape with the cut-off that gives exactly `A` at `s_r`.
    pub same_shape_at_required_attenuation: Option<Candidate>,
    /// Rank of that shape in the search (1 = best).
    pub rank_of_shape: Option<usize>,
}

/// The force loop of a design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ForceLoop {
    /// `F_f`.
    pub filter: FilterSpec,
    /// `K_f` used, m/(s·N).
    pub k_f: f64,
    /// Upper limit `K_F = 2π s_V / K_u,max` with the model's `s_V`.
    pub k_f_upper: Option<f64>,
    /// The same limit with the paper's `s_V` = 20.6 Hz.
    pub k_f_upper_paper_s_v: f64,
    /// Largest `K_f` that keeps the margin requirements for every user in the sweep range
    /// up to `K_u,max` (continuous loop).
    pub k_f_max_for_margins: Option<f64>,
    /// The same for the loop as it runs (sampled, with its delay); the auto design uses it.
    pub k_f_max_for_margins_discrete: Option<f64>,
    /// Worst-margin gain crossover, Hz.
    pub crossover_hz: Option<f64>,
    /// Worst phase margin, degrees.
    pub phase_margin_deg: Option<f64>,
    /// Worst gain margin, dB.
    pub gain_margin_db: Option<f64>,
    /// −3 dB bandwidth of `F_u/F_des` relative to DC, Hz.
    pub bandwidth_hz: Option<f64>,
    /// All crossings and stability.
    pub margins: LoopMargins,
    /// `K_f` at which the continuous gain margin reaches 0 dB.
    pub k_f_critical: Option<f64>,
}

/// Margins of the sampled loops.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiscreteLoops {
    /// Control period, s.
    pub dt_s: f64,
    /// Velocity loop.
    pub velocity_loop: LoopMargins,
    /// Force loop.
    pub force_loop: LoopMargins,
    /// Closed force-loop −3 dB bandwidth relative to DC, Hz.
    pub force_bandwidth_hz: Option<f64>,
    /// `K_f` at which the discrete force-loop gain margin reaches 0 dB.
    pub k_f_critical: Option<f64>,
    /// How each filter was discretised.
    pub filter_discretisation: Vec<String>,
}

/// One user of the robustness sweep (force loop, continuous).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessPoint {
    /// Finger stiffness, N/m.
    pub k_u: f64,
    /// Worst phase margin, degrees.
    pub phase_margin_deg: Option<f64>,
    /// Worst gain margin, dB.
    pub gain_margin_db: Option<f64>,
    /// Closed-loop −3 dB bandwidth, Hz.
    pub bandwidth_hz: Option<f64>,
    /// Closed loop stable.
    pub stable: bool,
    /// Velocity-loop phase margin with this user, degrees.
    pub velocity_phase_margin_deg: Option<f64>,
    /// Beyond the design case (`K_u > K_u,max`).
    pub beyond_design_case: bool,
}

/// A complete design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Design {
    /// Paper or auto.
    pub kind: DesignKind,
    /// Plant of the design case.
    pub plant: PlantSummary,
    /// Velocity loop.
    pub velocity_loop: VelocityLoop,
    /// Force loop.
    pub force_loop: ForceLoop,
    /// Paper's static error `1/(K_v K_f)`, %.
    pub static_error_pct: f64,
    /// Exact static error `1/(1 + L_f(0))`, %.
    pub static_error_exact_pct: f64,
    /// Force per unit user speed at zero desired force, transparent device, N/(m/s).
    pub disturbance_n_per_mps: f64,
    /// The same with the device's viscosities, N/(m/s).
    pub disturbance_with_device_viscosity_n_per_mps: f64,
    /// The paper's approximation `1/K_f`, N/(m/s).
    pub disturbance_approx_n_per_mps: f64,
    /// Sampled loops.
    pub discrete: DiscreteLoops,
    /// Robustness sweep.
    pub robustness: Vec<RobustnessPoint>,
}

/// The controller's loops for one plant, as block diagrams (evaluated part by part).
struct Loops {
    l_v: Block,
    t_v: Block,
    l_f_unit: Block,
}

fn tf_of(spec: &FilterSpec) -> Result<Tf, DesignError> {
    Ok(lowpass(spec.family, spec.order, hz_to_rad(spec.cutoff_hz))?.to_tf()?)
}

fn build_loops(plant: &Plant, fv1: &Tf, fv2: &Tf, ff: &Tf, k_v: f64) -> Result<Loops, DesignError> {
    let p_v = Block::Tf(plant.vm_over_fm()?);
    let c = Block::Tf(fv1.scale(k_v));
    let fb = Block::Tf(fv2.clone()).then(p_v.clone());
    let l_v = c.clone().then(fb.clone());
    let t_v = Block::Feedback {
        forward: Box::new(c.clone().then(p_v)),
        feedback: Box::new(Block::Tf(fv2.clone())),
        sign: -1.0,
    };
    // F_m / v_ref = C / (1 + C F_V2 P_v).
    let fm_over_vref = Block::Feedback {
        forward: Box::new(c),
        feedback: Box::new(fb),
        sign: -1.0,
    };
    let l_f_unit = Block::Tf(ff.clone())
        .then(fm_over_vref)
        .then(Block::Tf(plant.fu_over_fm()?));
    Ok(Loops { l_v, t_v, l_f_unit })
}

fn scaled(l: &Block, k: f64) -> Block {
    Block::Gain(k).then(l.clone())
}

/// Response at DC: `s = 0`, or `z = 1`.
fn at_dc(b: &Block) -> Complex64 {
    match b.dt() {
        None => b.eval(Complex64::new(0.0, 0.0)),
        Some(_) => b.eval(Complex64::new(1.0, 0.0)),
    }
}

/// True when every root of the closed-loop characteristic polynomial `den + num` of the
/// open loop `L = num/den` lies strictly inside the stability region.
fn closed_loop_stable(l: &Block) -> Result<bool, DesignError> {
    let l = l.to_tf()?;
    let ch = l.den() + l.num();
    let roots = ch.roots()?;
    Ok(match l.dt() {
        None => roots.iter().all(|r| r.re < 0.0),
        Some(_) => roots.iter().all(|r| r.norm() < 1.0),
    })
}

fn loop_margins(l: &Block, grid: &[f64]) -> Result<LoopMargins, DesignError> {
    let m = margins_on(l, grid)?;
    Ok(LoopMargins::from(&m, closed_loop_stable(l)?))
}

fn design_grid() -> Vec<f64> {
    logspace(hz_to_rad(0.01), hz_to_rad(5000.0), 1401)
}

fn closed_bandwidth(l: &Block, grid: &[f64]) -> Result<Option<f64>, DesignError> {
    let t = Block::Feedback {
        forward: Box::new(l.clone()),
        feedback: Box::new(Block::Gain(1.0)),
        sign: -1.0,
    };
    let dc = at_dc(&t).norm();
    if !dc.is_finite() || dc == 0.0 {
        return Ok(None);
    }
    Ok(bandwidth_below(&t, dc, 3.0, grid).map(rad_to_hz))
}

/// The smallest gain above `k_f` at which a phase crossover of `k_f·L` reaches 0 dB of
/// gain margin (the loop's gain margin scales as `GM(k) = GM(k_f) − 20 log10(k/k_f)`).
fn critical_gain(m: &LoopMargins, k_f: f64) -> Option<f64> {
    m.phase_crossings
        .iter()
        .map(|&(_, gm)| k_f * 10f64.powf(gm / 20.0))
        .filter(|k| *k > k_f)
        .fold(None, |acc: Option<f64>, k| {
            Some(acc.map_or(k, |a| a.min(k)))
        })
}

/// Largest `K_f ≤ hi` for which every loop `K_f·L` keeps PM ≥ `pm_min` at every gain
/// crossover and GM ≥ `gm_min` at every phase crossover. The loops must be open-loop stable:
/// then positive gain margins at every phase crossover mean the Nyquist curve cannot
/// encircle −1, so the closed loops are stable too. Bisection on `K_f`; each loop is
/// sampled once and scaled.
fn k_f_max_for_margins(
    unit: &[Block],
    grid: &[f64],
    pm_min: f64,
    gm_min: f64,
    hi: f64,
) -> Result<Option<f64>, DesignError> {
    let sweeps = unit
        .iter()
        .map(|l| GainSweep::new(l, grid))
        .collect::<Result<Vec<_>, _>>()?;
    let ok = |k: f64| -> Result<bool, DesignError> {
        for sw in &sweeps {
            let m = sw.margins(k);
            if m.gain_crossings.iter().any(|c| c.margin < pm_min)
                || m.phase_crossings.iter().any(|c| c.margin < gm_min)
            {
                return Ok(false);
            }
        }
        Ok(true)
    };
    if !ok(1e-9)? {
        return Ok(None);
    }
    if ok(hi)? {
        return Ok(Some(hi));
    }
    let (mut lo, mut hi) = (0.0, hi);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(lo))
}

/// Run the whole procedure.
pub fn design(
    device: &DeviceParams,
    human: &HumanParams,
    opts: &DesignOptions,
    kind: DesignKind,
) -> Result<Design, DesignError> {
    let ranked = ranked_filter_search(device, human, opts)?;
    design_with_search(device, human, opts, kind, ranked)
}

/// Run the procedure with a filter search already made by [`ranked_filter_search`] for
/// the same parameters (the paper and auto designs share it).
pub fn design_with_search(
    device: &DeviceParams,
    human: &HumanParams,
    opts: &DesignOptions,
    kind: DesignKind,
    search: Vec<RankedCandidate>,
) -> Result<Design, DesignError> {
    device.validate()?;
    human.validate()?;
    opts.validate()?;
    let plant = Plant::new(*device, human.stiffest())?;
    let grid = design_grid();
    let s_r = plant.s_r();

    // ---- Filter search (Sec. 5.1).
    let fv2 = first_order_lowpass(hz_to_rad(opts.fv2_cutoff_hz))?.to_tf()?;
    let paper_spec = opts.paper_filter()?;
    let fv1_spec = match kind {
        DesignKind::Paper => paper_spec,
        DesignKind::Auto => {
            search
                .iter()
                .find(|c| c.feasible)
                .ok_or_else(|| {
                    DesignError::Infeasible(format!(
                        "the filter search found no feasible filter: {} candidates reach {} dB at s_r, none keeps s_p below s_g with stable continuous and sampled velocity loops of PM >= {} deg and GM >= {} dB",
                        search.len(),
                        opts.attenuation_db,
                        opts.pm_min_deg,
                        opts.gm_min_db
                    ))
                })?
                .candidate
                .filter
        }
    };
    let fv1 = tf_of(&fv1_spec)?;
    let fv1_grid = logspace(hz_to_rad(0.01), hz_to_rad(5000.0), 2001);
    let s_p =
        haptex_lti::freq::frequency_of_lag(&fv1, opts.phi_p_deg, &fv1_grid).ok_or_else(|| {
            DesignError::Infeasible(format!(
                "F_V1 ({}) never reaches the allowed lag of {} degrees",
                fv1_spec.describe(),
                opts.phi_p_deg
            ))
        })?;
    let k_v = plant.m_tot() * s_p;
    let att = |f: &Tf| -20.0 * f.freq(s_r).norm().log10();

    // The paper's filter measured by the search's rule.
    let paper_tf = tf_of(&paper_spec)?;
    let paper_sp = haptex_lti::freq::frequency_of_lag(&paper_tf, opts.phi_p_deg, &fv1_grid);
    let same_shape = evaluate_shape(
        paper_spec.family,
        paper_spec.order,
        s_r,
        opts.attenuation_db,
        opts.phi_p_deg,
    )?;
    let rank_of_shape = search
        .iter()
        .position(|c| {
            c.candidate.filter.family == paper_spec.family
                && c.candidate.filter.order == paper_spec.order
        })
        .map(|i| i + 1);
    let paper_check = PaperFilterCheck {
        filter: paper_spec,
        attenuation_at_s_r_db: att(&paper_tf),
        s_p_hz: paper_sp.map(rad_to_hz).unwrap_or(f64::NAN),
        metric_hz: paper_sp.map(|w| rad_to_hz(s_r - w)).unwrap_or(f64::NAN),
        same_shape_at_required_attenuation: same_shape,
        rank_of_shape,
    };

    // ---- Force filter at s_u',max.
    let ff_spec = FilterSpec::new(
        Family::Butterworth,
        opts.ff_order,
        rad_to_hz(plant.s_u_prime()),
    );
    let ff = tf_of(&ff_spec)?;

    // ---- Loops of the design case.
    let loops = build_loops(&plant, &fv1, &fv2, &ff, k_v)?;
    let v_margins = loop_margins(&loops.l_v, &grid)?;
    // s_V: the same loop without the finger spring.
    let free = Plant::new(*device, human.with_stiffness(0.0))?;
    let free_loops = build_loops(&free, &fv1, &fv2, &ff, k_v)?;
    let t_free = free_loops.t_v;
    let dc_free = at_dc(&t_free).norm();
    let s_v = if dc_free.is_finite() && dc_free != 0.0 {
        bandwidth_below(&t_free, dc_free, 3.0, &grid)
    } else {
        None
    };

    // ---- Force loop.
    let k_f_upper = s_v.map(|w| w / human.k_u_max);
    let k_f_upper_paper = hz_to_rad(crate::paper::S_V_HZ) / human.k_u_max;
    // Margin-based K_f: every user from k_u_min to k_u_max, continuous and as it runs.
    let sweep_users = logspace(human.k_u_min, human.k_u_max, opts.sweep_points);
    let mut unit_c = Vec::with_capacity(sweep_users.len());
    let mut unit_d = Vec::with_capacity(sweep_users.len());
    let mut open_loops_stable = true;
    let mut open_loops_stable_d = true;
    for &k_u in &sweep_users {
        let p = Plant::new(*device, human.with_stiffness(k_u))?;
        let lc = build_loops(&p, &fv1, &fv2, &ff, k_v)?;
        open_loops_stable &= closed_loop_stable(&lc.l_v)?;
        unit_c.push(lc.l_f_unit);
        let ld = discrete_blocks(&p, &fv1_spec, opts.fv2_cutoff_hz, &ff_spec, k_v, opts.dt_s)?;
        open_loops_stable_d &= closed_loop_stable(&ld.l_vd)?;
        unit_d.push(ld.l_fd_unit);
    }
    let hi = 20.0 * k_f_upper.unwrap_or(k_f_upper_paper).max(opts.k_f);
    let grid_d = discrete_grid(opts.dt_s);
    let k_f_max = if open_loops_stable {
        k_f_max_for_margins(&unit_c, &grid, opts.pm_min_deg, opts.gm_min_db, hi)?
    } else {
        None
    };
    let k_f_max_d = if open_loops_stable_d {
        k_f_max_for_margins(&unit_d, &grid_d, opts.pm_min_deg, opts.gm_min_db, hi)?
    } else {
        None
    };
    let k_f = match kind {
        DesignKind::Paper => opts.k_f,
        DesignKind::Auto => k_f_max_d.ok_or_else(|| {
            DesignError::Infeasible(format!(
                "no K_f keeps PM >= {} deg and GM >= {} dB for every user in the sampled loop",
                opts.pm_min_deg, opts.gm_min_db
            ))
        })?,
    };
    let l_f = scaled(&loops.l_f_unit, k_f);
    let f_margins = loop_margins(&l_f, &grid)?;
    let f_bw = closed_bandwidth(&l_f, &grid)?;
    let k_f_critical = critical_gain(&f_margins, k_f);

    // ---- Static error and disturbance.
    let lf0 = at_dc(&l_f).re;
    let fv1_dc = fv1.dc_gain();
    let static_error_pct = 100.0 / (k_v * k_f);
    let static_error_exact_pct = 100.0 / (1.0 + lf0);
    let kv_dc = k_v * fv1_dc;
    let disturbance = kv_dc / (1.0 + kv_dc * k_f);
    let disturbance_visc = (kv_dc + device.c_m + device.c_g) / (1.0 + kv_dc * k_f);

    // ---- Discrete loops.
    let discrete = discrete_loops(
        &plant,
        &fv1_spec,
        opts.fv2_cutoff_hz,
        &ff_spec,
        k_v,
        k_f,
        opts.dt_s,
    )?;

    // ---- Robustness sweep (Fig. 12).
    let sweep = logspace(
        human.k_u_min,
        human.k_u_max * opts.sweep_beyond_max,
        opts.sweep_points,
    );
    let mut robustness = Vec::with_capacity(sweep.len());
    for &k_u in &sweep {
        let p = Plant::new(*device, human.with_stiffness(k_u))?;
        let lp = build_loops(&p, &fv1, &fv2, &ff, k_v)?;
        let lf = scaled(&lp.l_f_unit, k_f);
        let m = loop_margins(&lf, &grid)?;
        let mv = margins_on(&lp.l_v, &grid)?;
        robustness.push(RobustnessPoint {
            k_u,
            phase_margin_deg: m.phase_margin_deg,
            gain_margin_db: m.gain_margin_db,
            bandwidth_hz: closed_bandwidth(&lf, &grid)?,
            stable: m.closed_loop_stable,
            velocity_phase_margin_deg: mv.phase_margin_deg,
            beyond_design_case: k_u > human.k_u_max * (1.0 + 1e-12),
        });
    }

    Ok(Design {
        kind,
        plant: PlantSummary {
            s_u_hz: rad_to_hz(plant.s_u()),
            s_g_hz: rad_to_hz(plant.s_g()),
            s_r_hz: rad_to_hz(s_r),
            s_u_prime_hz: rad_to_hz(plant.s_u_prime()),
            m_tot_kg: plant.m_tot(),
            m_r_kg: plant.m_r(),
            device: *device,
            human: *human,
        },
        velocity_loop: VelocityLoop {
            filter: fv1_spec,
            fv2_cutoff_hz: opts.fv2_cutoff_hz,
            attenuation_at_s_r_db: att(&fv1),
            s_p_hz: rad_to_hz(s_p),
            k_v,
            crossover_hz: v_margins.crossover_hz,
            phase_margin_deg: v_margins.phase_margin_deg,
            gain_margin_db: v_margins.gain_margin_db,
            bandwidth_hz: s_v.map(rad_to_hz),
            margins: v_margins,
            filter_search: search,
            paper_filter_check: paper_check,
        },
        force_loop: ForceLoop {
            filter: ff_spec,
            k_f,
            k_f_upper,
            k_f_upper_paper_s_v: k_f_upper_paper,
            k_f_max_for_margins: k_f_max,
            k_f_max_for_margins_discrete: k_f_max_d,
            crossover_hz: f_margins.crossover_hz,
            phase_margin_deg: f_margins.phase_margin_deg,
            gain_margin_db: f_margins.gain_margin_db,
            bandwidth_hz: f_bw,
            margins: f_margins,
            k_f_critical,
        },
        static_error_pct,
        static_error_exact_pct,
        disturbance_n_per_mps: disturbance,
        disturbance_with_device_viscosity_n_per_mps: disturbance_visc,
        disturbance_approx_n_per_mps: 1.0 / k_f,
        discrete,
        robustness,
    })
}

/// The prewarp frequency for a filter with this cut-off: the cut-off itself when it lies
/// below 0.9·Nyquist, none above.
fn tustin_prewarp(cutoff_hz: f64, dt: f64) -> Option<f64> {
    (cutoff_hz < 0.9 * 0.5 / dt).then(|| hz_to_rad(cutoff_hz))
}

/// Discretise a filter by Tustin, prewarped at its cut-off when that lies below 0.9·Nyquist.
fn tustin_filter(
    tf: &Tf,
    cutoff_hz: f64,
    dt: f64,
    name: &str,
    notes: &mut Vec<String>,
) -> Result<Tf, DesignError> {
    let nyq = 0.5 / dt;
    let prewarp = if cutoff_hz < 0.9 * nyq {
        notes.push(format!("{name}: Tustin prewarped at {cutoff_hz:.3} Hz"));
        Some(hz_to_rad(cutoff_hz))
    } else {
        notes.push(format!(
            "{name}: plain Tustin (cut-off {cutoff_hz:.1} Hz is too close to Nyquist {nyq:.0} Hz to prewarp)"
        ));
        None
    };
    Ok(c2d(
        tf,
        dt,
        Method::Tustin {
            prewarp_rad_s: prewarp,
        },
    )?)
}

/// The sampled loops of one plant: `L_vd` and `L_fd` for `K_f = 1`.
struct DiscreteBlocks {
    l_vd: Block,
    l_fd_unit: Block,
    notes: Vec<String>,
}

fn discrete_grid(dt: f64) -> Vec<f64> {
    haptex_lti::freq::grid_between(hz_to_rad(0.01), hz_to_rad(5000.0), Some(dt))
}

fn discrete_blocks(
    plant: &Plant,
    fv1_spec: &FilterSpec,
    fv2_cutoff_hz: f64,
    ff_spec: &FilterSpec,
    k_v: f64,
    dt: f64,
) -> Result<DiscreteBlocks, DesignError> {
    let mut notes = Vec::new();
    let fv1 = tustin_filter(
        &tf_of(fv1_spec)?,
        fv1_spec.cutoff_hz,
        dt,
        "F_V1",
        &mut notes,
    )?;
    let fv2c = first_order_lowpass(hz_to_rad(fv2_cutoff_hz))?.to_tf()?;
    let fv2 = tustin_filter(&fv2c, fv2_cutoff_hz, dt, "F_V2", &mut notes)?;
    let ff = tustin_filter(&tf_of(ff_spec)?, ff_spec.cutoff_hz, dt, "F_f", &mut notes)?;
    notes.push("plants: zero-order hold of X_m/F_m and F_u/F_m".into());
    notes.push("encoder differentiation (z-1)/(T z); one sample of delay on F_m".into());
    let p_xd = c2d(&plant.xm_over_fm()?, dt, Method::Zoh)?;
    let p_fd = c2d(&plant.fu_over_fm()?, dt, Method::Zoh)?;
    let diff = Tf::discrete(vec![1.0 / dt, -1.0 / dt], vec![1.0, 0.0], dt)?;
    let delay = Tf::delay(dt)?;
    let c = Block::Tf(delay).then(Block::Tf(fv1.scale(k_v)));
    let fb = Block::Tf(fv2).then(Block::Tf(diff)).then(Block::Tf(p_xd));
    let l_vd = c.clone().then(fb.clone());
    let inner = Block::Feedback {
        forward: Box::new(c),
        feedback: Box::new(fb),
        sign: -1.0,
    };
    let l_fd_unit = Block::Tf(ff).then(inner).then(Block::Tf(p_fd));
    Ok(DiscreteBlocks {
        l_vd,
        l_fd_unit,
        notes,
    })
}

/// The sampled loops (see the module docs).
pub fn discrete_loops(
    plant: &Plant,
    fv1_spec: &FilterSpec,
    fv2_cutoff_hz: f64,
    ff_spec: &FilterSpec,
    k_v: f64,
    k_f: f64,
    dt: f64,
) -> Result<DiscreteLoops, DesignError> {
    let b = discrete_blocks(plant, fv1_spec, fv2_cutoff_hz, ff_spec, k_v, dt)?;
    let l_fd = scaled(&b.l_fd_unit, k_f);
    let grid = discrete_grid(dt);
    let vm = loop_margins(&b.l_vd, &grid)?;
    let fm = loop_margins(&l_fd, &grid)?;
    let k_f_critical = critical_gain(&fm, k_f);
    let force_bandwidth_hz = closed_bandwidth(&l_fd, &grid)?;
    Ok(DiscreteLoops {
        dt_s: dt,
        velocity_loop: vm,
        force_loop: fm,
        force_bandwidth_hz,
        k_f_critical,
        filter_discretisation: b.notes,
    })
}

/// Loops of a design, for plotting: `(L_v, T_v, L_f)` as block diagrams.
pub fn design_loops(d: &Design) -> Result<(Block, Block, Block), DesignError> {
    let plant = Plant::new(d.plant.device, d.plant.human.stiffest())?;
    let fv1 = tf_of(&d.velocity_loop.filter)?;
    let fv2 = first_order_lowpass(hz_to_rad(d.velocity_loop.fv2_cutoff_hz))?.to_tf()?;
    let ff = tf_of(&d.force_loop.filter)?;
    let l = build_loops(&plant, &fv1, &fv2, &ff, d.velocity_loop.k_v)?;
    let l_f = scaled(&l.l_f_unit, d.force_loop.k_f);
    Ok((l.l_v, l.t_v, l_f))
}
