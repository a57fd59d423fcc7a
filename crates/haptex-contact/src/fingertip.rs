//! One fingertip on the cloth lying on the stand: pad, stand press and friction in one
//! tick.
//!
//! Per tick (`dt` = 1 ms at 1 kHz):
//! 1. check the input (finite pose and time, `dt > 0`, unit pad normal facing the stand,
//!    the phalanx not below the stand) — an error leaves the state untouched;
//! 2. the pad apex height `z_a = bone_z + d·n_z` (pad depth `d`, normal `n`);
//! 3. the series balance of [`crate::stand`] gives the normal force `N`, indentation,
//!    thickness, area, mean pressure and the pressure map;
//! 4. the friction block of [`crate::friction`] at the apex's position `(x, y)` in the
//!    stand's plane with `N` gives the tangential force and the stick/slip state.
//!
//! The cloth is assumed fixed on the stand (it does not slide over the stand; the
//! cloth–stand friction is taken as higher than the skin–cloth friction: **assumption**).
//! The force on the finger is `(f_x, f_y, N)` in the stand's frame (z up).

use crate::error::ContactError;
use crate::friction::{EventLog, Friction, FrictionInput, FrictionParams, FrictionState, SkinMu};
use crate::pad::{Pad, PadParams};
use crate::stand::{FabricLayer, Stand, StandParams};
use haptex_fabric::{Fabric, KesKey};
use serde::{Deserialize, Serialize};

/// All parameters of one fingertip (the future TOML section).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FingertipParams {
    /// The pad.
    pub pad: PadParams,
    /// The friction block.
    pub friction: FrictionParams,
    /// The stand contact.
    pub stand: StandParams,
}

impl FingertipParams {
    /// Checks all blocks.
    pub fn validate(&self) -> Result<(), ContactError> {
        self.pad.validate()?;
        self.friction.validate()?;
        self.stand.validate()
    }
}

/// Input of one tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactInput {
    /// Time, s.
    pub t_s: f64,
    /// Tick length, s (> 0).
    pub dt_s: f64,
    /// The phalanx's point nearest the pad face, in the stand's frame (z up, stand at
    /// z = 0), m.
    pub bone: [f64; 3],
    /// Unit normal of the pad face (out of the finger); `[0, 0, -1]` presses straight
    /// down.
    pub normal: [f64; 3],
}

/// Output of one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ContactOutput {
    /// Force of the cloth on the finger `(f_x, f_y, N)`, N.
    pub force_n: [f64; 3],
    /// Normal force `N`, N.
    pub normal_n: f64,
    /// Tangential force magnitude, N.
    pub tangential_n: f64,
    /// Pad indentation, m.
    pub indentation_m: f64,
    /// Fabric thickness under the pad, m.
    pub thickness_m: f64,
    /// Contact area, m².
    pub area_m2: f64,
    /// Mean pressure, Pa.
    pub mean_pressure_pa: f64,
    /// µ this tick.
    pub mu: f64,
    /// Whether the skin slips.
    pub slipping: bool,
    /// Whether the pad touches the cloth.
    pub in_contact: bool,
    /// Newton iterations of the balance.
    pub iterations: u32,
    /// Residual of the balance, m.
    pub residual_m: f64,
    /// Whether the fabric is at its rigid floor (clamp).
    pub at_floor: bool,
}

/// One fingertip on the cloth on the stand.
#[derive(Clone, Debug)]
pub struct Fingertip {
    p: FingertipParams,
    pad: Pad,
    stand: Stand,
    friction: Friction,
}

fn finite(field: &'static str, value: f64) -> Result<(), ContactError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ContactError::NonFinite { field, value })
    }
}

impl Fingertip {
    /// A fingertip on fabric `f` (compression from T0, TM, LC, RC; µ from MIU, MMD).
    pub fn new(p: FingertipParams, f: &Fabric) -> Result<Fingertip, ContactError> {
        p.validate()?;
        let layer = FabricLayer::from_fabric(f, &p.stand)?;
        let mu = SkinMu::from_kes(f.value(KesKey::Miu), f.value(KesKey::Mmd), &p.friction);
        Self::from_parts(p, layer, mu)
    }

    /// A fingertip on a given fabric layer and skin µ.
    pub fn from_parts(
        p: FingertipParams,
        layer: FabricLayer,
        mu: SkinMu,
    ) -> Result<Fingertip, ContactError> {
        p.validate()?;
        let pad = Pad::new(p.pad)?;
        let stand = Stand::new(p.stand, layer, &pad)?;
        let friction = Friction::new(p.friction, mu)?;
        Ok(Fingertip {
            p,
            pad,
            stand,
            friction,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &FingertipParams {
        &self.p
    }

    /// The pad.
    pub fn pad(&self) -> &Pad {
        &self.pad
    }

    /// The stand block (pressure map, fabric layer).
    pub fn stand(&self) -> &Stand {
        &self.stand
    }

    /// The friction block.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// The events so far.
    pub fn events(&self) -> &EventLog {
        self.friction.events()
    }

    /// Empties the event buffer.
    pub fn clear_events(&mut self) {
        self.friction.events_mut().clear();
    }

    fn check(u: &ContactInput) -> Result<(), ContactError> {
        finite("t_s", u.t_s)?;
        if !(u.dt_s.is_finite() && u.dt_s > 0.0) {
            return Err(ContactError::Dt { value: u.dt_s });
        }
        finite("bone.x", u.bone[0])?;
        finite("bone.y", u.bone[1])?;
        finite("bone.z", u.bone[2])?;
        finite("normal.x", u.normal[0])?;
        finite("normal.y", u.normal[1])?;
        finite("normal.z", u.normal[2])?;
        let [x, y, z] = u.normal;
        let len = (x * x + y * y + z * z).sqrt();
        if (len - 1.0).abs() > 1e-6 {
            return Err(ContactError::NormalLength { x, y, z, len });
        }
        if z > -0.5 {
            return Err(ContactError::NotFacing { z });
        }
        if u.bone[2] < 0.0 {
            return Err(ContactError::BelowStand { z: u.bone[2] });
        }
        Ok(())
    }

    /// One tick. Allocates nothing; on an error the state is unchanged.
    pub fn tick(&mut self, u: &ContactInput) -> Result<ContactOutput, ContactError> {
        Self::check(u)?;
        // The undeformed pad apex, bone + d·n: its height sets the press, its position in
        // the stand's plane the friction's tangential coordinate.
        let d = self.pad.params().depth_m;
        let apex = [
            u.bone[0] + d * u.normal[0],
            u.bone[1] + d * u.normal[1],
            u.bone[2] + d * u.normal[2],
        ];
        let z_apex = apex[2];
        let b = self.stand.press(&self.pad, z_apex);
        let fr = self.friction.tick(&FrictionInput {
            t_s: u.t_s,
            dt_s: u.dt_s,
            x: [apex[0], apex[1]],
            normal_n: b.force_n,
        });
        Ok(ContactOutput {
            force_n: [fr.force_n[0], fr.force_n[1], b.force_n],
            normal_n: b.force_n,
            tangential_n: fr.force_n[0].hypot(fr.force_n[1]),
            indentation_m: b.indentation_m,
            thickness_m: b.thickness_m,
            area_m2: b.area_m2,
            mean_pressure_pa: b.mean_pressure_pa,
            mu: fr.mu,
            slipping: fr.state == FrictionState::Slip,
            in_contact: b.force_n > 0.0,
            iterations: b.iterations,
            residual_m: b.residual_m,
            at_floor: b.at_floor,
        })
    }
}
