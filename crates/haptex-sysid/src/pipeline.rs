//! From logs to an identification.
//!
//! Per log: `X_m/F_m` and `F_u/F_m` by Welch (for a periodic PRBS: rectangular segments of
//! exactly one period, i.e. synchronous averaging without leakage; otherwise Hann segments
//! with 50 % overlap), both hold-compensated, and `F_u/X_m` as their ratio. Set 1 is the
//! first log; set 2 is every log.

use crate::fit::{FitError, Identified, identify};
use crate::log::{Experiment, Log, LogError, simulate};
use crate::spectral::{Estimate, Window, etfe, etfe_smoothed, welch};
use haptex_device::sim::{Palm, SimConfig};
use haptex_device::{DeviceParams, Finger};
use thiserror::Error;

/// Errors of the pipeline.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// A log problem.
    #[error(transparent)]
    Log(#[from] LogError),
    /// A fit problem.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// The estimates of one log.
#[derive(Clone, Debug)]
pub struct LogEstimates {
    /// `X_m/F_m` (Welch, hold-compensated).
    pub xm_fm: Estimate,
    /// `F_u/X_m` (ratio of Welch estimates, hold-compensated).
    pub fu_xm: Estimate,
    /// Raw ETFE of `X_m/F_m` over the whole record (hold-compensated).
    pub xm_fm_raw: Estimate,
    /// The paper's smoothed ETFE of `X_m/F_m`.
    pub xm_fm_smoothed: Estimate,
    /// Raw ETFE of `F_u/X_m`.
    pub fu_xm_raw: Estimate,
    /// The paper's smoothed ETFE of `F_u/X_m`.
    pub fu_xm_smoothed: Estimate,
}

/// Half-width (bins) of the Hamming smoothing window, scaled so that it spans about one
/// hertz whatever the record length.
fn smoothing_half_width(n: usize, dt: f64) -> usize {
    let df = 1.0 / (n as f64 * dt);
    ((0.5 / df).round() as usize).max(1)
}

/// Estimates of one log.
pub fn estimates(log: &Log) -> LogEstimates {
    let n = log.f_m.len();
    let (seg, step, win) = match log.period_samples {
        Some(p) if p >= 64 && n >= 2 * p => (p, p, Window::Rectangular),
        _ => {
            let seg = 4096.min(n / 4).max(64);
            (seg, seg / 2, Window::Hann)
        }
    };
    let g1 = welch(&log.f_m, &log.x_m, log.dt, seg, step, win).hold_compensated(log.dt);
    let gf = welch(&log.f_m, &log.f_u, log.dt, seg, step, win).hold_compensated(log.dt);
    let g2 = gf.ratio(&g1);
    let m = smoothing_half_width(n, log.dt);
    let r1 = etfe(&log.f_m, &log.x_m, log.dt).hold_compensated(log.dt);
    let rf = etfe(&log.f_m, &log.f_u, log.dt).hold_compensated(log.dt);
    let s1 = etfe_smoothed(&log.f_m, &log.x_m, log.dt, m).hold_compensated(log.dt);
    let sf = etfe_smoothed(&log.f_m, &log.f_u, log.dt, m).hold_compensated(log.dt);
    LogEstimates {
        fu_xm_raw: rf.ratio(&r1),
        fu_xm_smoothed: sf.ratio(&s1),
        xm_fm_raw: r1,
        xm_fm_smoothed: s1,
        xm_fm: g1,
        fu_xm: g2,
    }
}

/// Identify from logs (the first is set 1).
pub fn identify_logs(
    logs: &[Log],
    cad: &DeviceParams,
    band: (f64, f64),
) -> Result<(Identified, Vec<LogEstimates>), PipelineError> {
    let est: Vec<LogEstimates> = logs.iter().map(estimates).collect();
    let first = est
        .first()
        .ok_or_else(|| FitError::NoData("no log to identify from".into()))?;
    let set2: Vec<Estimate> = est.iter().map(|e| e.fu_xm.clone()).collect();
    let id = identify(&first.xm_fm, &set2, cad, band)?;
    Ok((id, est))
}

/// Simulate the paper's two experiment sets: set 1 with the first user, set 2 with every
/// user (the first log serves both). Seeds differ per experiment. With `palm`, every user's
/// finger sits on a palm/forearm mode.
pub fn simulate_sets(
    device: DeviceParams,
    users: &[Finger],
    sim: SimConfig,
    exp: &Experiment,
    seed: u64,
    palm: Option<Palm>,
) -> Result<Vec<Log>, LogError> {
    users
        .iter()
        .enumerate()
        .map(|(i, u)| {
            simulate(
                device,
                *u,
                sim,
                exp,
                seed.wrapping_mul(7919).wrapping_add(i as u64),
                palm,
            )
        })
        .collect()
}
