//! The ranked filter search: every candidate of [`crate::search`] judged as `F_V1` of the
//! design plant, continuous and sampled.

use super::discrete::discrete_grid;
use super::loops::{LoopMargins, closed_loop_stable, design_grid};
use super::{DesignError, DesignOptions};
use crate::sampled::SampledFilter;
use crate::search::{Candidate, filter_search};
use haptex_device::{DeviceParams, HumanParams, Plant};
use haptex_lti::discretize::{Method, c2d};
use haptex_lti::freq::margins_from_samples;
use haptex_lti::freq::sample;
use haptex_lti::tf::Block;
use haptex_lti::{Complex64, Tf, hz_to_rad, rad_to_hz};
use serde::Serialize;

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
        let fv2s = SampledFilter::first_order(opts.fv2_cutoff_hz, dt)?;
        let fv2 = fv2s.continuous().to_tf()?;
        let fv2d = fv2s.tf()?;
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
    let fv1s = SampledFilter::of_spec(&c.filter, opts.dt_s)?;
    let fv1_zpk = fv1s.continuous();
    let fv1 = fv1_zpk.to_tf()?;
    let k_v = plant.m_tot() * hz_to_rad(c.s_p_hz);
    let l_v = Block::Tf(fv1.scale(k_v))
        .then(Block::Tf(ctx.fv2.clone()))
        .then(ctx.p_v.clone());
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
    let fv1d = fv1s.tf()?;
    let l_vd = Block::Tf(ctx.delay.clone())
        .then(Block::Tf(fv1d.scale(k_v)))
        .then(ctx.fb_d.clone());
    let fv1d_zpk = fv1s.zpk()?;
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
