//! The loops as they run, sampled at `dt`: ZOH plants, encoder differentiation
//! `(z−1)/(T z)`, one sample of computation delay, Tustin filters.

use super::DesignError;
use super::loops::{LoopMargins, closed_bandwidth, critical_gain, loop_margins, scaled};
use crate::sampled::SampledFilter;
use crate::search::FilterSpec;
use haptex_device::Plant;
use haptex_lti::discretize::{Method, c2d};
use haptex_lti::tf::Block;
use haptex_lti::{Tf, hz_to_rad};
use serde::Serialize;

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

/// The sampled loops of one plant: `L_vd` and `L_fd` for `K_f = 1`.
pub(super) struct DiscreteBlocks {
    pub(super) l_vd: Block,
    pub(super) l_fd_unit: Block,
    pub(super) notes: Vec<String>,
}

pub(super) fn discrete_grid(dt: f64) -> Vec<f64> {
    haptex_lti::freq::grid_between(hz_to_rad(0.01), hz_to_rad(5000.0), Some(dt))
}

pub(super) fn discrete_blocks(
    plant: &Plant,
    fv1_spec: &FilterSpec,
    fv2_cutoff_hz: f64,
    ff_spec: &FilterSpec,
    k_v: f64,
    dt: f64,
) -> Result<DiscreteBlocks, DesignError> {
    let fv1s = SampledFilter::of_spec(fv1_spec, dt)?;
    let fv2s = SampledFilter::first_order(fv2_cutoff_hz, dt)?;
    let ffs = SampledFilter::of_spec(ff_spec, dt)?;
    let mut notes = vec![fv1s.note("F_V1"), fv2s.note("F_V2"), ffs.note("F_f")];
    let (fv1, fv2, ff) = (fv1s.tf()?, fv2s.tf()?, ffs.tf()?);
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
