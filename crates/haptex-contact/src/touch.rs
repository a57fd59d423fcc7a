//! Scripted touches (`haptex touch`): fingertip trajectories in virtual time for the
//! gestures, and the run that records forces, contact state and events.
//!
//! The fingertips are driven by position (no device): each finger's phalanx follows a
//! trajectory computed from the gesture's profile at every tick `t_k = k·Δt`, its pad
//! facing straight down (`n = [0, 0, −1]`), and its own [`Fingertip`] gives the force.
//!
//! **Where.** [`Surface::Stand`]: the cloth lying on the rigid stand (the only place
//! built so far; the suspended cloth needs the SSM patch and is refused as "not yet").
//!
//! **Fingers.** Index and thumb, each with its own [`Fingertip`], both over the stand at
//! different positions (defaults: index at the origin, thumb 60 mm along +y). In press
//! and rub the thumb is **idle**: it is held at the approach height above the cloth and
//! ticked like the index (its force is zero); pinch and stretch will use it.
//!
//! **Profiles** (heights are of the undeformed pad apex above the stand; `T_f` is the
//! fabric's free thickness, where the pad first touches):
//! - [`Gesture::Press`]: *approach* from `T_f + h₀` down to `T_f` at constant speed
//!   (`approach_s`); *ramp* (`ramp_s`): the phalanx moves down at constant speed from
//!   `T_f` to the hold height, which is `T_f − d` for a target depth `d` and, for a target
//!   normal force `F`, the quasi-static inverse of the stand balance
//!   `z = t(F/A(F)) − δ_pad(F)` (so the hold's force is `F` up to the balance's
//!   tolerance); *hold*; *release* (`release_s`) back up to `T_f + h₀` at constant speed.
//!   The ramp is in position, not in force: the KES-F law's thickness falls steeply just
//!   above `P₀` (exponent `n > 1`), and a ramp in position samples that part in small
//!   steps of thickness.
//! - [`Gesture::Rub`]: the press's approach and ramp; then *slide* along +x at constant
//!   `speed` for `stroke`, back along −x, repeated (a triangle wave) until the release,
//!   which lifts the finger where it is.
//!
//! The hold (press) or slide (rub) takes what is left of `seconds` after approach, ramp
//! and release. **Steady phase**, over which the summary means are taken: the hold of a
//! press; for a rub, the slide's ticks in which the skin slips (at the reversals the skin
//! sticks while the tangential force turns round, which is not the Coulomb ratio).
//!
//! **Energy.** The energy the finger puts into the contact, by the time-domain
//! observer of Hannaford & Ryu (2002), `E(n) = Σ_{k≤n} −f_k·(x_k − x_{k−1})` (`f` the
//! force on the finger, `x` its pad apex): the contact on the stand is a passive element
//! (elastic pad and fabric, Coulomb friction), so `E` must stay ≥ 0. This is the contact
//! element alone; the LSM↔SSM coupling it will be needed for does not exist yet.
//!
//! **Sizing.** The run computes its work (`ticks × fingers`) before it starts, refuses
//! more than [`MAX_FINGER_TICKS`], preallocates every buffer, then runs. Each tick's
//! contact work (both fingers) is timed with `std::time::Instant` ([`TouchRun::tick_us`]);
//! everything else is a deterministic function of the spec.

use crate::error::ContactError;
use crate::fingertip::{ContactInput, Fingertip, FingertipParams};
use crate::friction::{EventKind, FrictionEvent};
use crate::pad::Pad;
use crate::stand::FabricLayer;
use haptex_fabric::Fabric;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use thiserror::Error;

/// The most finger-ticks (`ticks × fingers`) one run may hold (each finger-tick keeps
/// about 56 bytes of results: ≈ 0.6 GB at the limit).
pub const MAX_FINGER_TICKS: u64 = 10_000_000;

/// The most pressure frames a run keeps; a longer run spaces its frames evenly over the
/// run instead (the result states the interval used).
pub const MAX_FRAMES: usize = 2_000;

/// The pad normal of a scripted finger: straight down.
const DOWN: [f64; 3] = [0.0, 0.0, -1.0];

/// A gesture. More (pinch, stretch) will follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Gesture {
    /// Approach, ramp down to a target force or depth, hold, release.
    Press,
    /// Press, then slide at constant speed along x and back, release.
    Rub,
}

impl Gesture {
    /// Every gesture built so far.
    pub const ALL: [Gesture; 2] = [Gesture::Press, Gesture::Rub];

    /// Its name (`press`, `rub`).
    pub fn name(self) -> &'static str {
        match self {
            Gesture::Press => "press",
            Gesture::Rub => "rub",
        }
    }

    /// Parses a name; gestures planned but not built yet get [`TouchError::NotYet`].
    pub fn parse(s: &str) -> Result<Gesture, TouchError> {
        match s {
            "press" => Ok(Gesture::Press),
            "rub" => Ok(Gesture::Rub),
            "pinch" | "stretch" => Err(TouchError::NotYet {
                what: "gesture",
                value: s.to_string(),
                why: "two-finger gestures need the SSM patch on the suspended cloth",
            }),
            _ => Err(TouchError::Unknown {
                what: "gesture",
                value: s.to_string(),
                expected: "press or rub",
            }),
        }
    }
}

/// Where the fingers touch the cloth. More (the suspended cloth) will follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Surface {
    /// The cloth lying on the rigid stand.
    Stand,
}

impl Surface {
    /// Its name (`stand`).
    pub fn name(self) -> &'static str {
        match self {
            Surface::Stand => "stand",
        }
    }

    /// Parses a name; `suspended` gets [`TouchError::NotYet`].
    pub fn parse(s: &str) -> Result<Surface, TouchError> {
        match s {
            "stand" => Ok(Surface::Stand),
            "suspended" => Err(TouchError::NotYet {
                what: "surface",
                value: s.to_string(),
                why: "the suspended cloth needs the SSM patch, which is being built",
            }),
            _ => Err(TouchError::Unknown {
                what: "surface",
                value: s.to_string(),
                expected: "stand (suspended: not yet)",
            }),
        }
    }
}

/// What the press ramps to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressTarget {
    /// A normal force, N (in (0, 20]: the device's peak force).
    ForceN(f64),
    /// An indentation of the pad apex below the free cloth surface, m (in (0, 5] mm and
    /// less than the pad's depth under the bone).
    DepthM(f64),
}

/// The two fingers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FingerName {
    /// The index finger.
    Index,
    /// The thumb.
    Thumb,
}

impl FingerName {
    /// Its name (`index`, `thumb`).
    pub fn name(self) -> &'static str {
        match self {
            FingerName::Index => "index",
            FingerName::Thumb => "thumb",
        }
    }
}

/// What a finger does in a gesture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// It performs the gesture.
    Active,
    /// It is held at the approach height above the cloth, not touching.
    Idle,
}

impl Gesture {
    /// The role of `finger` in this gesture.
    pub fn role(self, finger: FingerName) -> Role {
        match (self, finger) {
            (Gesture::Press | Gesture::Rub, FingerName::Index) => Role::Active,
            (Gesture::Press | Gesture::Rub, FingerName::Thumb) => Role::Idle,
        }
    }
}

/// Parameters of a scripted touch (SI units; the suffix names the unit).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TouchParams {
    /// Tick length, s. Default 1 ms (1 kHz); in [0.1, 10] ms.
    pub tick_s: f64,
    /// Total virtual time of the gesture, s. Default 3 s; at least approach + ramp +
    /// release + 0.1 s, and at most what [`MAX_FINGER_TICKS`] allows.
    pub seconds: f64,
    /// Start height of the pad apex above the free cloth surface, m. Default 2 mm; in
    /// [0.1, 50] mm.
    pub approach_height_m: f64,
    /// Approach duration, s. Default 0.2 s; in [0.01, 10] s.
    pub approach_s: f64,
    /// Ramp duration, s. Default 0.5 s; in [0.01, 10] s.
    pub ramp_s: f64,
    /// Release duration, s. Default 0.2 s; in [0.01, 10] s.
    pub release_s: f64,
    /// What the press ramps to. Default 1 N.
    pub target: PressTarget,
    /// Slide speed of a rub, m/s. Default 20 mm/s; in [1, 500] mm/s.
    pub speed_m_s: f64,
    /// Stroke of a rub (one way), m. Default 16 mm (out and back = 32 mm, the period of
    /// the MMD profile at its defaults); in [1, 100] mm.
    pub stroke_m: f64,
    /// Rate of the pressure-map frames, Hz. Default 25 Hz; in [1, 1000] Hz.
    pub frame_hz: f64,
    /// Compression samples per decade of pressure along the loading ramp. Default 10; in
    /// [1, 100].
    pub compression_per_decade: u32,
    /// Position of the index finger in the stand's plane, m. Default (0, 0).
    pub index_xy_m: [f64; 2],
    /// Position of the thumb in the stand's plane, m. Default (0, 60 mm).
    pub thumb_xy_m: [f64; 2],
    /// The fingertip (pad, friction, stand contact), the same for both fingers.
    pub fingertip: FingertipParams,
}

impl Default for TouchParams {
    fn default() -> Self {
        TouchParams {
            tick_s: 1e-3,
            seconds: 3.0,
            approach_height_m: 2e-3,
            approach_s: 0.2,
            ramp_s: 0.5,
            release_s: 0.2,
            target: PressTarget::ForceN(1.0),
            speed_m_s: 0.02,
            stroke_m: 0.016,
            frame_hz: 25.0,
            compression_per_decade: 10,
            index_xy_m: [0.0, 0.0],
            thumb_xy_m: [0.0, 0.06],
            fingertip: FingertipParams::default(),
        }
    }
}

fn range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    r: &'static str,
) -> Result<(), TouchError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(TouchError::Param {
            name,
            value,
            range: r,
        })
    }
}

impl TouchParams {
    /// Ticks of the whole run (`round(seconds / tick_s)`), after [`TouchParams::validate`].
    pub fn ticks(&self) -> u64 {
        (self.seconds / self.tick_s).round() as u64
    }

    /// Checks every field, and the run's size against [`MAX_FINGER_TICKS`].
    pub fn validate(&self) -> Result<(), TouchError> {
        range("tick_s", self.tick_s, 1e-4, 1e-2, "in [0.1, 10] ms")?;
        range(
            "approach_height_m",
            self.approach_height_m,
            1e-4,
            0.05,
            "in [0.1, 50] mm",
        )?;
        range("approach_s", self.approach_s, 0.01, 10.0, "in [0.01, 10] s")?;
        range("ramp_s", self.ramp_s, 0.01, 10.0, "in [0.01, 10] s")?;
        range("release_s", self.release_s, 0.01, 10.0, "in [0.01, 10] s")?;
        match self.target {
            PressTarget::ForceN(f) => range("target.force_n", f, 1e-3, 20.0, "in [0.001, 20] N")?,
            PressTarget::DepthM(d) => {
                range("target.depth_m", d, 1e-5, 5e-3, "in [0.01, 5] mm")?;
                let pad = self.fingertip.pad.depth_m;
                if d >= pad {
                    return Err(TouchError::Param {
                        name: "target.depth_m",
                        value: d,
                        range: "less than the pad's depth under the bone (pad.depth_m)",
                    });
                }
            }
        }
        range("speed_m_s", self.speed_m_s, 1e-3, 0.5, "in [1, 500] mm/s")?;
        range("stroke_m", self.stroke_m, 1e-3, 0.1, "in [1, 100] mm")?;
        range("frame_hz", self.frame_hz, 1.0, 1000.0, "in [1, 1000] Hz")?;
        let c = f64::from(self.compression_per_decade);
        range("compression_per_decade", c, 1.0, 100.0, "in [1, 100]")?;
        for (name, xy) in [
            ("index_xy_m", self.index_xy_m),
            ("thumb_xy_m", self.thumb_xy_m),
        ] {
            range(name, xy[0], -1.0, 1.0, "within 1 m of the stand's origin")?;
            range(name, xy[1], -1.0, 1.0, "within 1 m of the stand's origin")?;
        }
        let gap = (self.index_xy_m[0] - self.thumb_xy_m[0])
            .hypot(self.index_xy_m[1] - self.thumb_xy_m[1]);
        // Apart by the rub's stroke plus two pad diameters, so the pads never overlap.
        let need = self.stroke_m + 4.0 * self.fingertip.pad.radius_m;
        if gap < need {
            return Err(TouchError::Param {
                name: "thumb_xy_m",
                value: gap,
                range: "at least stroke_m + 4 pad radii from the index (m)",
            });
        }
        self.fingertip.validate()?;
        let fixed = self.approach_s + self.ramp_s + self.release_s;
        let s = self.seconds;
        if !(s.is_finite() && s >= fixed + 0.1) {
            return Err(TouchError::Seconds {
                value: s,
                why: format!(
                    "must be finite and at least approach + ramp + release + 0.1 s = {} s",
                    fixed + 0.1
                ),
            });
        }
        let work = (s / self.tick_s).round() * 2.0;
        if work > MAX_FINGER_TICKS as f64 {
            return Err(TouchError::TooBig {
                seconds: s,
                finger_ticks: work,
                limit: MAX_FINGER_TICKS,
            });
        }
        Ok(())
    }
}

/// A scripted touch: the gesture, where, and its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TouchSpec {
    /// The gesture.
    pub gesture: Gesture,
    /// Where.
    pub on: Surface,
    /// Its parameters.
    pub params: TouchParams,
}

/// What went wrong with a touch.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TouchError {
    /// A parameter is outside its range.
    #[error("touch.{name} = {value:?}: must be {range}")]
    Param {
        /// Field name, with its unit suffix.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        range: &'static str,
    },
    /// The duration does not fit the profile.
    #[error("touch.seconds = {value:?}: {why}")]
    Seconds {
        /// The value given, s.
        value: f64,
        /// Why not.
        why: String,
    },
    /// The run would exceed the work limit.
    #[error(
        "touch.seconds = {seconds:?}: {finger_ticks:?} finger-ticks (ticks × 2 fingers) exceed the limit of {limit}"
    )]
    TooBig {
        /// The duration asked for, s.
        seconds: f64,
        /// Its work.
        finger_ticks: f64,
        /// The limit.
        limit: u64,
    },
    /// A name that is not a gesture or surface.
    #[error("{what} {value:?} is unknown: {expected}")]
    Unknown {
        /// `gesture` or `surface`.
        what: &'static str,
        /// The name given.
        value: String,
        /// What exists.
        expected: &'static str,
    },
    /// Planned but not built yet.
    #[error("{what} {value:?}: not yet — {why}")]
    NotYet {
        /// `gesture` or `surface`.
        what: &'static str,
        /// The name given.
        value: String,
        /// Why not yet.
        why: &'static str,
    },
    /// A contact block refused its parameters, the fabric or an input.
    #[error(transparent)]
    Contact(#[from] ContactError),
}

/// One point of the pressure–thickness relation under the pad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CompressionPoint {
    /// Time of the tick, s.
    pub t_s: f64,
    /// Mean pressure under the pad, Pa.
    pub pressure_pa: f64,
    /// Fabric thickness under the pad, m.
    pub thickness_m: f64,
}

/// Thickness at pressure `p` by linear interpolation between the bracketing points
/// (points in rising pressure); `None` outside their range.
pub fn thickness_at(points: &[CompressionPoint], p: f64) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        if a.pressure_pa <= p && p <= b.pressure_pa && b.pressure_pa > a.pressure_pa {
            let u = (p - a.pressure_pa) / (b.pressure_pa - a.pressure_pa);
            Some(a.thickness_m + u * (b.thickness_m - a.thickness_m))
        } else {
            None
        }
    })
}

/// Median and 99th percentile of the tick times, µs (machine-dependent).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TickTimes {
    /// Median, µs.
    pub median: f64,
    /// 99th percentile, µs.
    pub p99: f64,
}

/// Median and p99 (nearest rank) of `v`, which it sorts.
pub fn median_p99(v: &mut [f64]) -> TickTimes {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        v.get(((v.len() as f64 - 1.0) * p).round() as usize)
            .copied()
            .unwrap_or(f64::NAN)
    };
    TickTimes {
        median: q(0.5),
        p99: q(0.99),
    }
}

/// The summary of one finger.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FingerSummary {
    /// Which finger.
    pub name: FingerName,
    /// What it did.
    pub role: Role,
    /// Ticks of the steady phase (see the module documentation).
    pub steady_ticks: usize,
    /// Mean normal force over the steady phase, N (0 with no steady ticks).
    pub normal_n_mean: f64,
    /// Mean tangential force magnitude over the steady phase, N.
    pub tangential_n_mean: f64,
    /// `tangential_n_mean / normal_n_mean` (0 without a normal force).
    pub mu: f64,
    /// Mean of the friction model's µ over the steady phase (0 with no steady ticks).
    pub mu_model_mean: f64,
    /// Stick → slip transitions.
    pub slip_events: usize,
    /// Slip → stick transitions.
    pub stick_events: usize,
    /// Largest normal force, N.
    pub normal_n_max: f64,
    /// Largest pad indentation, m.
    pub indentation_m_max: f64,
    /// Largest contact area, m².
    pub area_m2_max: f64,
    /// Energy the finger put into the contact by the end, J (Hannaford–Ryu observer).
    pub energy_j_end: f64,
    /// The observer's minimum over the run, J.
    pub energy_j_min: f64,
}

/// Everything recorded for one finger.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingerRun {
    /// The summary.
    pub summary: FingerSummary,
    /// Force of the cloth on the finger `(f_x, f_y, f_z)` per tick, N.
    pub force_n: Vec<[f64; 3]>,
    /// Pad indentation per tick, m.
    pub indentation_m: Vec<f64>,
    /// Contact area per tick, m².
    pub area_m2: Vec<f64>,
    /// The friction model's µ per tick.
    pub mu: Vec<f64>,
    /// Pad apex position per tick, m (the scripted trajectory).
    pub apex_m: Vec<[f64; 3]>,
    /// Friction events with their times (touch, release, stick → slip, slip → stick).
    pub events: Vec<FrictionEvent>,
}

/// Pressure-map frames of the active finger.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PressureFrames {
    /// The finger.
    pub finger: FingerName,
    /// Nodes per side of each map.
    pub side: usize,
    /// Node spacing, m (node `(i, j)` lies at `((i − side/2)·h, (j − side/2)·h)` from the
    /// pad apex).
    pub spacing_m: f64,
    /// Interval between frames, s.
    pub interval_s: f64,
    /// Time of each frame, s.
    pub t_s: Vec<f64>,
    /// The maps, one after the other, row-major (`side²` values each), Pa.
    pub pressure_pa: Vec<f64>,
}

/// The result of a scripted touch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TouchRun {
    /// The spec it ran.
    pub spec: TouchSpec,
    /// The fabric's name.
    pub fabric: String,
    /// Ticks run.
    pub ticks: usize,
    /// Time of each tick, s.
    pub t_s: Vec<f64>,
    /// Index then thumb.
    pub fingers: Vec<FingerRun>,
    /// Pressure–thickness points along the loading ramp of the active finger, in rising
    /// pressure: the ramp's first tick (touching, zero pressure at the free thickness),
    /// then the first tick at or above each log-spaced pressure level.
    pub compression: Vec<CompressionPoint>,
    /// Pressure-map frames.
    pub frames: PressureFrames,
    /// The observer's minimum over both fingers and the run, J.
    pub passivity_min_j: f64,
    /// Per-tick contact time of both fingers (machine-dependent; not part of the
    /// bit-identity of a run).
    pub tick_us: TickTimes,
}

/// The phases of a profile, as tick times.
#[derive(Clone, Copy, Debug)]
struct Plan {
    p: TouchParams,
    gesture: Gesture,
    /// Free thickness: the pad touches when its apex is below it.
    t_free: f64,
    /// Apex height at the end of the ramp (hold height).
    z_hold: f64,
    pad: Pad,
    layer: FabricLayer,
    /// Start of the ramp, hold/slide, release; end.
    t_ramp: f64,
    t_hold: f64,
    t_release: f64,
}

/// The phase a tick belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Approach,
    Ramp,
    Hold,
    Release,
}

impl Plan {
    fn new(spec: &TouchSpec, pad: Pad, layer: FabricLayer) -> Plan {
        let p = spec.params;
        let t_free = layer.t_free;
        let t_ramp = p.approach_s;
        let t_hold = t_ramp + p.ramp_s;
        let t_end = p.ticks() as f64 * p.tick_s;
        let t_release = t_end - p.release_s;
        let mut plan = Plan {
            p,
            gesture: spec.gesture,
            t_free,
            z_hold: t_free,
            pad,
            layer,
            t_ramp,
            t_hold,
            t_release,
        };
        plan.z_hold = plan.hold_height();
        plan
    }

    /// The hold's apex height: the quasi-static inverse of the stand balance for a
    /// target force, `T_f − d` for a target depth.
    fn hold_height(&self) -> f64 {
        match self.p.target {
            PressTarget::ForceN(f) => {
                let pr = f / self.pad.area(f);
                self.layer.thickness(pr) - self.pad.indentation(f)
            }
            PressTarget::DepthM(d) => self.t_free - d,
        }
    }

    fn phase(&self, t: f64) -> Phase {
        if t < self.t_ramp {
            Phase::Approach
        } else if t < self.t_hold {
            Phase::Ramp
        } else if t < self.t_release {
            Phase::Hold
        } else {
            Phase::Release
        }
    }

    /// Slide offset along x at time `t` (a triangle wave from the hold's start).
    fn slide_x(&self, t: f64) -> f64 {
        let (v, l) = (self.p.speed_m_s, self.p.stroke_m);
        let d = v * (t.min(self.t_release) - self.t_hold).max(0.0);
        let period = 2.0 * l;
        let r = d - period * (d / period).floor();
        if r <= l { r } else { period - r }
    }

    /// The active finger's pad apex at time `t`, relative to its (x, y).
    fn active_apex(&self, t: f64) -> [f64; 3] {
        let top = self.t_free + self.p.approach_height_m;
        let x = if self.gesture == Gesture::Rub {
            self.slide_x(t)
        } else {
            0.0
        };
        let z = match self.phase(t) {
            Phase::Approach => top - (top - self.t_free) * (t / self.p.approach_s),
            Phase::Ramp => {
                let u = ((t - self.t_ramp) / self.p.ramp_s).min(1.0);
                self.t_free + (self.z_hold - self.t_free) * u
            }
            Phase::Hold => self.z_hold,
            Phase::Release => {
                let u = ((t - self.t_release) / self.p.release_s).min(1.0);
                self.z_hold + (top - self.z_hold) * u
            }
        };
        [x, 0.0, z]
    }
}

/// Per-finger state of the run.
struct Lane {
    name: FingerName,
    role: Role,
    xy: [f64; 2],
    tip: Fingertip,
    out: FingerRun,
    prev_apex: [f64; 3],
    energy: f64,
    sums: [f64; 3],
}

fn lane(
    name: FingerName,
    spec: &TouchSpec,
    xy: [f64; 2],
    fabric: &Fabric,
    ticks: usize,
) -> Result<Lane, TouchError> {
    let tip = Fingertip::new(spec.params.fingertip, fabric)?;
    let role = spec.gesture.role(name);
    let cap = spec.params.fingertip.friction.event_capacity;
    Ok(Lane {
        name,
        role,
        xy,
        tip,
        out: FingerRun {
            summary: FingerSummary {
                name,
                role,
                steady_ticks: 0,
                normal_n_mean: 0.0,
                tangential_n_mean: 0.0,
                mu: 0.0,
                mu_model_mean: 0.0,
                slip_events: 0,
                stick_events: 0,
                normal_n_max: 0.0,
                indentation_m_max: 0.0,
                area_m2_max: 0.0,
                energy_j_end: 0.0,
                energy_j_min: 0.0,
            },
            force_n: Vec::with_capacity(ticks),
            indentation_m: Vec::with_capacity(ticks),
            area_m2: Vec::with_capacity(ticks),
            mu: Vec::with_capacity(ticks),
            apex_m: Vec::with_capacity(ticks),
            events: Vec::with_capacity(cap),
        },
        prev_apex: [f64::NAN; 3],
        energy: 0.0,
        sums: [0.0; 3],
    })
}

/// Runs a scripted touch on `fabric`.
pub fn run(spec: &TouchSpec, fabric: &Fabric) -> Result<TouchRun, TouchError> {
    let p = spec.params;
    p.validate()?;
    let Surface::Stand = spec.on;
    let ticks = usize::try_from(p.ticks()).map_err(|_| TouchError::TooBig {
        seconds: p.seconds,
        finger_ticks: p.ticks() as f64 * 2.0,
        limit: MAX_FINGER_TICKS,
    })?;
    let mut lanes = [
        lane(FingerName::Index, spec, p.index_xy_m, fabric, ticks)?,
        lane(FingerName::Thumb, spec, p.thumb_xy_m, fabric, ticks)?,
    ];
    let pad = *lanes[0].tip.pad();
    let layer = *lanes[0].tip.stand().layer();
    let plan = Plan::new(spec, pad, layer);
    let side = lanes[0].tip.stand().grid_side();
    // Frames: at frame_hz, at most MAX_FRAMES spread over the run.
    let every = ((1.0 / (p.frame_hz * p.tick_s)).round() as usize)
        .max(1)
        .max(ticks.div_ceil(MAX_FRAMES));
    let n_frames = ticks.div_ceil(every);
    let mut frames = PressureFrames {
        finger: FingerName::Index,
        side,
        spacing_m: lanes[0].tip.stand().params().grid_spacing_m,
        interval_s: every as f64 * p.tick_s,
        t_s: Vec::with_capacity(n_frames),
        pressure_pa: Vec::with_capacity(n_frames * side * side),
    };
    // Compression levels: log-spaced from 1 Pa to beyond the largest pressure (1 MPa).
    let per_decade = f64::from(p.compression_per_decade);
    let n_levels = (6.0 * per_decade) as usize + 2;
    // One more for the ramp's first tick.
    let mut compression = Vec::with_capacity(n_levels + 1);
    let mut next_level = 0usize;
    let level = |k: usize| 10f64.powf(k as f64 / per_decade);
    let mut t_s = Vec::with_capacity(ticks);
    let mut times = vec![0.0f64; ticks];
    for (k, slot) in times.iter_mut().enumerate() {
        let t = k as f64 * p.tick_s;
        t_s.push(t);
        let active = plan.active_apex(t);
        let idle_z = plan.t_free + p.approach_height_m;
        let start = Instant::now();
        let mut outs = [None, None];
        for (o, l) in outs.iter_mut().zip(lanes.iter_mut()) {
            let rel = match l.role {
                Role::Active => active,
                Role::Idle => [0.0, 0.0, idle_z],
            };
            let apex = [l.xy[0] + rel[0], l.xy[1] + rel[1], rel[2]];
            let d = l.tip.pad().params().depth_m;
            let u = ContactInput {
                t_s: t,
                dt_s: p.tick_s,
                bone: [apex[0], apex[1], apex[2] + d],
                normal: DOWN,
            };
            *o = Some((apex, l.tip.tick(&u)?));
        }
        *slot = start.elapsed().as_secs_f64() * 1e6;
        let phase = plan.phase(t);
        for (o, l) in outs.iter().zip(lanes.iter_mut()) {
            let Some((apex, c)) = *o else { continue };
            let f = c.force_n;
            if k > 0 {
                let dx = [
                    apex[0] - l.prev_apex[0],
                    apex[1] - l.prev_apex[1],
                    apex[2] - l.prev_apex[2],
                ];
                l.energy -= f[0] * dx[0] + f[1] * dx[1] + f[2] * dx[2];
            }
            l.prev_apex = apex;
            let s = &mut l.out.summary;
            s.energy_j_min = s.energy_j_min.min(l.energy);
            s.normal_n_max = s.normal_n_max.max(c.normal_n);
            s.indentation_m_max = s.indentation_m_max.max(c.indentation_m);
            s.area_m2_max = s.area_m2_max.max(c.area_m2);
            let steady = l.role == Role::Active
                && phase == Phase::Hold
                && (plan.gesture == Gesture::Press || c.slipping);
            if steady {
                s.steady_ticks += 1;
                l.sums[0] += c.normal_n;
                l.sums[1] += c.tangential_n;
                l.sums[2] += c.mu;
            }
            for e in l.tip.events().events() {
                match e.kind {
                    EventKind::StickToSlip => s.slip_events += 1,
                    EventKind::SlipToStick => s.stick_events += 1,
                    EventKind::Touch | EventKind::Release => {}
                }
                if l.out.events.len() < l.out.events.capacity() {
                    l.out.events.push(*e);
                }
            }
            l.tip.clear_events();
            l.out.force_n.push(f);
            l.out.indentation_m.push(c.indentation_m);
            l.out.area_m2.push(c.area_m2);
            l.out.mu.push(c.mu);
            l.out.apex_m.push(apex);
            if l.role == Role::Active && phase == Phase::Ramp {
                let pr = c.mean_pressure_pa;
                if compression.is_empty() || (next_level < n_levels && pr >= level(next_level)) {
                    compression.push(CompressionPoint {
                        t_s: t,
                        pressure_pa: pr,
                        thickness_m: c.thickness_m,
                    });
                    while next_level < n_levels && level(next_level) <= pr {
                        next_level += 1;
                    }
                }
            }
            if l.name == frames.finger && k.is_multiple_of(every) {
                frames.t_s.push(t);
                frames
                    .pressure_pa
                    .extend_from_slice(l.tip.stand().pressure_map());
            }
        }
    }
    let mut passivity_min_j = 0.0f64;
    let fingers = lanes
        .into_iter()
        .map(|mut l| {
            let s = &mut l.out.summary;
            if s.steady_ticks > 0 {
                let n = s.steady_ticks as f64;
                s.normal_n_mean = l.sums[0] / n;
                s.tangential_n_mean = l.sums[1] / n;
                s.mu_model_mean = l.sums[2] / n;
                if s.normal_n_mean > 0.0 {
                    s.mu = s.tangential_n_mean / s.normal_n_mean;
                }
            }
            s.energy_j_end = l.energy;
            passivity_min_j = passivity_min_j.min(s.energy_j_min);
            l.out
        })
        .collect();
    Ok(TouchRun {
        spec: *spec,
        fabric: fabric.name.clone(),
        ticks,
        t_s,
        fingers,
        compression,
        frames,
        passivity_min_j,
        tick_us: median_p99(&mut times),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use haptex_fabric::{KesKey, Library};

    fn fabric() -> Fabric {
        Library::embedded()
            .and_then(|l| l.get("royal-target"))
            .unwrap_or_else(|e| panic!("{e}"))
    }

    fn spec(g: Gesture, seconds: f64) -> TouchSpec {
        TouchSpec {
            gesture: g,
            on: Surface::Stand,
            params: TouchParams {
                seconds,
                ..TouchParams::default()
            },
        }
    }

    #[test]
    fn same_spec_gives_bit_identical_runs() {
        let f = fabric();
        for g in Gesture::ALL {
            let s = spec(g, 2.0);
            let mut a = run(&s, &f).unwrap_or_else(|e| panic!("{e}"));
            let mut b = run(&s, &f).unwrap_or_else(|e| panic!("{e}"));
            a.tick_us = TickTimes::default();
            b.tick_us = TickTimes::default();
            assert_eq!(a, b, "{g:?}");
            let bits = |r: &TouchRun| -> Vec<u64> {
                r.fingers[0]
                    .force_n
                    .iter()
                    .flatten()
                    .map(|v| v.to_bits())
                    .collect()
            };
            assert_eq!(bits(&a), bits(&b));
        }
    }

    #[test]
    fn a_press_reaches_its_target_and_follows_the_kes_curve() {
        let f = fabric();
        let r = run(&spec(Gesture::Press, 2.0), &f).unwrap_or_else(|e| panic!("{e}"));
        let s = r.fingers[0].summary;
        assert!((s.normal_n_mean - 1.0).abs() < 1e-6, "{}", s.normal_n_mean);
        assert_eq!(r.fingers[1].summary.normal_n_max, 0.0, "the thumb is idle");
        let t0 = f.value(KesKey::T0) * 1e-3;
        let tm = f.value(KesKey::Tm) * 1e-3;
        let p0 = haptex_fabric::units::gf_per_cm2_to_pa(0.5);
        let pm = haptex_fabric::units::gf_per_cm2_to_pa(50.0);
        let a = thickness_at(&r.compression, p0).unwrap_or(f64::NAN);
        let b = thickness_at(&r.compression, pm).unwrap_or(f64::NAN);
        assert!((a - t0).abs() < 0.05 * (t0 - tm), "{a} vs {t0}");
        assert!((b - tm).abs() < 0.05 * (t0 - tm), "{b} vs {tm}");
        assert!(r.passivity_min_j >= 0.0);
        assert_eq!(r.frames.t_s.len(), 50);
    }

    #[test]
    fn bad_specs_name_their_value() {
        let f = fabric();
        let mut s = spec(Gesture::Press, f64::NAN);
        let e = run(&s, &f).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("NaN"), "{e}");
        s.params.seconds = 1e300;
        let e = run(&s, &f).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("1e300") && e.contains("limit"), "{e}");
        s.params.seconds = 2.0;
        s.params.speed_m_s = -1.0;
        let e = run(&s, &f).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("speed_m_s = -1"), "{e}");
        assert!(matches!(
            Surface::parse("suspended"),
            Err(TouchError::NotYet { .. })
        ));
        assert!(matches!(
            Gesture::parse("wiggle"),
            Err(TouchError::Unknown { .. })
        ));
    }
}
