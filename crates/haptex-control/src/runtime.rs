//! The explicit force controller as it runs: one tick per control period.
//!
//! Built from a [`Design`] (never from hand-copied numbers). Per tick, with the sample of
//! tick `k`:
//!
//! ```text
//! x_m = counts · m_per_count,       v_m = (x_m[k] − x_m[k−1]) / T
//! e = F_des − F_u,                  v_ref = K_f · F_f(e)
//! F_m = K_v · F_V1(v_ref − F_V2(v_m)) · ramp(t)      then clamped to ±force_limit_n
//! ```
//!
//! Filters are the design's, discretised by the one rule of [`crate::sampled`] (Tustin,
//! prewarped at their cut-off below 0.9·Nyquist) that the analysed sampled loops use too,
//! and run as second-order sections. A tick allocates nothing, locks nothing
//! and never blocks.
//!
//! **Safety**, beyond the paper: a command clamp; a linear ramp-in of the command over
//! `ramp_s` when the loop engages (and after a reset); fault latching on a NaN force, a
//! force outside the sensor range (ADC at a rail), or an ADC code frozen for
//! `frozen_ticks` ticks while the encoder moves; while latched the output is zero until
//! [`ForceController::reset`]. A gap between ticks longer than `max_tick_gap_s` is logged
//! and restarts the ramp (the device's own watchdog has zeroed the force meanwhile).
//! Every event is logged with its time in a preallocated log.

use crate::design::Design;
use crate::sampled::SampledFilter;
use haptex_device::sim::{SensorReading, SensorScale};
use haptex_lti::{LtiError, SosFilter};
use serde::{Deserialize, Serialize};

/// Safety settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyConfig {
    /// Command clamp, ±N.
    pub force_limit_n: f64,
    /// Ramp-in time when the loop engages, s.
    pub ramp_s: f64,
    /// An ADC code unchanged for this many ticks while the encoder moves is a frozen sensor.
    pub frozen_ticks: u32,
    /// A gap between ticks longer than this restarts the ramp, s.
    pub max_tick_gap_s: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            force_limit_n: 8.0,
            ramp_s: 0.2,
            frozen_ticks: 100,
            max_tick_gap_s: 0.005,
        }
    }
}

impl SafetyConfig {
    /// Check ranges; errors name `safety.<key>`.
    pub fn validate(&self) -> Result<(), crate::design::DesignError> {
        for (key, v) in [
            ("safety.force_limit_n", self.force_limit_n),
            ("safety.ramp_s", self.ramp_s),
            ("safety.max_tick_gap_s", self.max_tick_gap_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(crate::design::DesignError::Option {
                    key,
                    value: v,
                    why: "it must be finite and > 0",
                });
            }
        }
        if self.frozen_ticks < 2 {
            return Err(crate::design::DesignError::Option {
                key: "safety.frozen_ticks",
                value: self.frozen_ticks as f64,
                why: "it must be at least 2",
            });
        }
        Ok(())
    }
}

/// What happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The loop engaged (ramp starts).
    Engaged,
    /// The ramp finished.
    RampDone,
    /// The command hit the clamp (logged when clamping starts).
    Clamped,
    /// Fault: the force reading was NaN or infinite.
    FaultNanForce,
    /// Fault: the force reading was at an ADC rail.
    FaultOutOfRange,
    /// Fault: the ADC code did not change while the device moved.
    FaultFrozenSensor,
    /// Ticks stopped arriving for longer than allowed; the ramp restarts.
    TickGap,
    /// A reset cleared the fault.
    Reset,
}

/// A logged event.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Event {
    /// Device time, s.
    pub t_s: f64,
    /// What.
    pub kind: EventKind,
}

/// Controller state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Not yet ticked.
    Idle,
    /// Ramping in.
    Ramping,
    /// Normal operation.
    Running,
    /// A sensor fault is latched; output is zero.
    Fault,
}

const LOG_CAPACITY: usize = 256;

/// The runtime controller of one axis.
#[derive(Clone, Debug)]
pub struct ForceController {
    k_v: f64,
    k_f: f64,
    dt: f64,
    fv1: SosFilter,
    fv2: SosFilter,
    ff: SosFilter,
    scale: SensorScale,
    safety: SafetyConfig,
    state: State,
    x_prev: f64,
    t_prev: f64,
    t_engaged: f64,
    adc_prev: i32,
    counts_at_freeze_start: i64,
    same_adc: u32,
    clamping: bool,
    log: Vec<Event>,
    dropped_events: u64,
    last: TickOutput,
}

/// Internal signals of the last tick (for telemetry and tests).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct TickOutput {
    /// Motor force command, N.
    pub command_n: f64,
    /// Measured velocity, m/s.
    pub v_m: f64,
    /// Velocity reference, m/s.
    pub v_ref: f64,
    /// Force error, N.
    pub error_n: f64,
}

impl ForceController {
    /// The controller of a design, with `k_f` overriding the design's force gain if given.
    pub fn from_design(
        d: &Design,
        k_f: Option<f64>,
        scale: SensorScale,
        safety: SafetyConfig,
    ) -> Result<Self, LtiError> {
        let dt = d.discrete.dt_s;
        let k_f = k_f.unwrap_or(d.force_loop.k_f);
        if !(k_f.is_finite() && k_f >= 0.0) {
            return Err(LtiError::InvalidParameter {
                what: "k_f",
                value: k_f,
                why: "the force gain must be finite and >= 0",
            });
        }
        Ok(ForceController {
            k_v: d.velocity_loop.k_v,
            k_f,
            dt,
            fv1: SampledFilter::of_spec(&d.velocity_loop.filter, dt)?.sos()?,
            fv2: SampledFilter::first_order(d.velocity_loop.fv2_cutoff_hz, dt)?.sos()?,
            ff: SampledFilter::of_spec(&d.force_loop.filter, dt)?.sos()?,
            scale,
            safety,
            state: State::Idle,
            x_prev: 0.0,
            t_prev: 0.0,
            t_engaged: 0.0,
            adc_prev: 0,
            counts_at_freeze_start: 0,
            same_adc: 0,
            clamping: false,
            log: Vec::with_capacity(LOG_CAPACITY),
            dropped_events: 0,
            last: TickOutput::default(),
        })
    }

    /// `K_v`.
    pub fn k_v(&self) -> f64 {
        self.k_v
    }

    /// `K_f`.
    pub fn k_f(&self) -> f64 {
        self.k_f
    }

    /// State.
    pub fn state(&self) -> State {
        self.state
    }

    /// Events so far (at most 256 are kept; see [`ForceController::dropped_events`]).
    pub fn events(&self) -> &[Event] {
        &self.log
    }

    /// Events that did not fit the log.
    pub fn dropped_events(&self) -> u64 {
        self.dropped_events
    }

    /// Internal signals of the last tick.
    pub fn last(&self) -> TickOutput {
        self.last
    }

    fn event(&mut self, t_s: f64, kind: EventKind) {
        if self.log.len() < LOG_CAPACITY {
            self.log.push(Event { t_s, kind });
        } else {
            self.dropped_events += 1;
        }
    }

    /// Clear a latched fault and the filter states; the loop ramps in again.
    pub fn reset(&mut self, t_s: f64) {
        self.fv1.reset();
        self.fv2.reset();
        self.ff.reset();
        self.same_adc = 0;
        self.clamping = false;
        if self.state != State::Idle {
            self.event(t_s, EventKind::Reset);
        }
        self.state = State::Idle;
    }

    fn fault(&mut self, t: f64, kind: EventKind) -> f64 {
        if self.state != State::Fault {
            self.state = State::Fault;
            self.event(t, kind);
        }
        self.last = TickOutput::default();
        0.0
    }

    /// One control tick: the sensor sample of this period and the desired force on the
    /// finger; returns the motor force command, N.
    pub fn tick(&mut self, r: &SensorReading, f_des: f64) -> f64 {
        let t = r.t_s;
        let x = r.encoder_counts as f64 * self.scale.m_per_count;
        if self.state == State::Fault {
            self.x_prev = x;
            self.t_prev = t;
            return 0.0;
        }
        // Sensor checks.
        if !r.force_n.is_finite() || !f_des.is_finite() {
            return self.fault(t, EventKind::FaultNanForce);
        }
        if r.force_adc <= self.scale.adc_min || r.force_adc >= self.scale.adc_max {
            return self.fault(t, EventKind::FaultOutOfRange);
        }
        if self.state != State::Idle && r.force_adc == self.adc_prev {
            if self.same_adc == 0 {
                self.counts_at_freeze_start = r.encoder_counts;
            }
            self.same_adc += 1;
            if self.same_adc >= self.safety.frozen_ticks
                && r.encoder_counts != self.counts_at_freeze_start
            {
                return self.fault(t, EventKind::FaultFrozenSensor);
            }
        } else {
            self.same_adc = 0;
        }
        self.adc_prev = r.force_adc;
        match self.state {
            State::Idle => {
                self.state = State::Ramping;
                self.t_engaged = t;
                self.x_prev = x;
                self.event(t, EventKind::Engaged);
            }
            _ if t - self.t_prev > self.safety.max_tick_gap_s => {
                self.event(t, EventKind::TickGap);
                self.state = State::Ramping;
                self.t_engaged = t;
                self.x_prev = x;
            }
            _ => {}
        }
        let v_m = (x - self.x_prev) / self.dt;
        self.x_prev = x;
        self.t_prev = t;
        let e = f_des - r.force_n;
        let v_ref = self.k_f * self.ff.process(e);
        let v_fb = self.fv2.process(v_m);
        let mut u = self.k_v * self.fv1.process(v_ref - v_fb);
        if self.state == State::Ramping {
            let a = ((t - self.t_engaged) / self.safety.ramp_s).clamp(0.0, 1.0);
            u *= a;
            if a >= 1.0 {
                self.state = State::Running;
                self.event(t, EventKind::RampDone);
            }
        }
        let lim = self.safety.force_limit_n;
        let clamped = u.abs() > lim;
        if clamped && !self.clamping {
            self.event(t, EventKind::Clamped);
        }
        self.clamping = clamped;
        let cmd = u.clamp(-lim, lim);
        self.last = TickOutput {
            command_n: cmd,
            v_m,
            v_ref,
            error_n: e,
        };
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{DesignKind, DesignOptions, design};
    use haptex_device::{DeviceParams, HumanParams};
    use haptex_lti::{Complex64, hz_to_rad};

    /// The filters that run equal, in frequency response, the discrete filters of the
    /// analysed sampled loop (the transfer functions `design::discrete_loops` chains).
    #[test]
    fn runtime_filters_respond_as_the_analysed_ones() {
        let d = design(
            &DeviceParams::TABLE1,
            &HumanParams::TABLE1,
            &DesignOptions::default(),
            DesignKind::Paper,
        )
        .expect("paper design");
        let scale = SensorScale {
            m_per_count: 1e-6,
            n_per_lsb: 20.0 / 32768.0,
            adc_min: -32768,
            adc_max: 32767,
        };
        let ctl = ForceController::from_design(&d, None, scale, SafetyConfig::default())
            .expect("controller");
        let dt = d.discrete.dt_s;
        let analysed = [
            SampledFilter::of_spec(&d.velocity_loop.filter, dt).expect("F_V1"),
            SampledFilter::first_order(d.velocity_loop.fv2_cutoff_hz, dt).expect("F_V2"),
            SampledFilter::of_spec(&d.force_loop.filter, dt).expect("F_f"),
        ];
        let running = [&ctl.fv1, &ctl.fv2, &ctl.ff];
        for (a, r) in analysed.iter().zip(running) {
            let tf = a.tf().expect("discrete tf");
            for f_hz in [0.1, 1.0, 7.0, 30.0, 59.6, 120.0, 300.0, 480.0] {
                let w = hz_to_rad(f_hz);
                let z = Complex64::from_polar(1.0, w * dt);
                let (ha, hr) = (tf.freq(w), r.freq_z(z));
                let rel = (ha - hr).norm() / ha.norm().max(1e-12);
                assert!(rel < 1e-8, "{f_hz} Hz: analysed {ha}, running {hr}");
            }
        }
    }
}
