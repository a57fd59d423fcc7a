//! The SSM coupled to the LSM: boundary frames, the region stiffness `K_r`, and the
//! averaged finger force back onto the cloth's nodes.

// Loops over the coordinates and axes index several arrays at once.
#![allow(clippy::needless_range_loop)]

use super::params::check;
use super::{Frame, Ssm, SsmError, SsmInput, SsmOutput};
use haptex_cloth::lsm::{Cloth, NodeId};
use haptex_fabric::material::{Material, Tensile};

/// Settings of the LSM side of the coupling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CouplingParams {
    /// Refresh `K_r` every this many LSM steps (0: only at construction). Default 1.
    pub stiffness_every: u32,
    /// Force step of the finite differences of `K_r`, N. Default 0.01 N.
    pub stiffness_df_n: f64,
}

impl Default for CouplingParams {
    fn default() -> Self {
        CouplingParams {
            stiffness_every: 1,
            stiffness_df_n: 0.01,
        }
    }
}

/// The SSM coupled to a [`Cloth`]: the LSM steps every `lsm_step_s / dt_s` ticks.
#[derive(Clone, Debug)]
pub struct Coupling {
    cloth: Cloth,
    ssm: Ssm,
    p: CouplingParams,
    laws: [Tensile; 2],
    n: usize,
    dx: f64,
    /// The cell under the finger: its four nodes and bilinear weights.
    corners: [NodeId; 4],
    corner_w: [f64; 4],
    region: Vec<NodeId>,
    /// Per boundary node of the patch, its four LSM nodes and weights.
    bmap: Vec<([usize; 4], [f64; 4])>,
    bz: Vec<f64>,
    ticks_per_step: u32,
    tick: u32,
    steps: u64,
    compliance: [[f64; 3]; 3],
    t_s: f64,
    stiffness_failures: u64,
}

fn cell(n: usize, dx: f64, x: f64, y: f64) -> Option<([usize; 4], [f64; 4])> {
    let l = dx * (n - 1) as f64;
    if !(x >= 0.0 && x <= l && y >= 0.0 && y <= l) {
        return None;
    }
    let i = ((x / dx).floor() as usize).min(n - 2);
    let j = ((y / dx).floor() as usize).min(n - 2);
    let fx = x / dx - i as f64;
    let fy = y / dx - j as f64;
    let k = j * n + i;
    Some((
        [k, k + 1, k + n, k + n + 1],
        [
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        ],
    ))
}

fn invert(k: &[[f64; 3]; 3]) -> Result<[[f64; 3]; 3], SsmError> {
    let c = |r: usize, s: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (s1, s2) = ((s + 1) % 3, (s + 2) % 3);
        k[r1][s1] * k[r2][s2] - k[r1][s2] * k[r2][s1]
    };
    let det = k[0][0] * c(0, 0) + k[0][1] * c(0, 1) + k[0][2] * c(0, 2);
    if !(det.is_finite() && det.abs() > 1e-300) {
        return Err(SsmError::Singular { det });
    }
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (s, v) in row.iter_mut().enumerate() {
            *v = c(s, r) / det;
        }
    }
    Ok(out)
}

impl Coupling {
    /// Couples `ssm` (its centre in the cloth's rest plane, `[0, L]²`) to `cloth` made of
    /// `mat`. The cloth's current state is the start; `K_r` is computed here.
    pub fn new(
        cloth: Cloth,
        ssm: Ssm,
        mat: &Material,
        p: CouplingParams,
    ) -> Result<Coupling, SsmError> {
        let n = cloth.grid();
        let dx = cloth.side() / (n - 1) as f64;
        if dx > ssm.p.half_width_m * (1.0 + 1e-9) {
            return Err(SsmError::Spacing {
                lsm_spacing_m: dx,
                half_width_m: ssm.p.half_width_m,
            });
        }
        check(
            "stiffness_df_n",
            p.stiffness_df_n,
            0.0,
            10.0,
            "in (0, 10] N",
        )?;
        let [cx, cy] = ssm.centre;
        let (ci, cw) = cell(n, dx, cx, cy).ok_or(SsmError::Off {
            x: cx,
            y: cy,
            what: "cloth",
        })?;
        let mut bmap = Vec::with_capacity(ssm.boundary_len());
        for k in 0..ssm.boundary_len() {
            let [x, y] = ssm.boundary_point(k);
            bmap.push(cell(n, dx, x, y).ok_or(SsmError::Off {
                x,
                y,
                what: "cloth",
            })?);
        }
        let ticks_per_step = (ssm.p.lsm_step_s / ssm.p.dt_s).round().max(1.0) as u32;
        let mut c = Coupling {
            region: Vec::new(),
            corners: ci.map(NodeId),
            corner_w: cw,
            bz: vec![0.0; bmap.len()],
            bmap,
            cloth,
            ssm,
            p,
            laws: [mat.tensile_warp, mat.tensile_weft],
            n,
            dx,
            ticks_per_step,
            tick: 0,
            steps: 0,
            compliance: [[0.0; 3]; 3],
            t_s: 0.0,
            stiffness_failures: 0,
        };
        let free: Vec<NodeId> = c
            .corners
            .iter()
            .zip(&c.corner_w)
            .filter(|&(_, &w)| w > 1e-9)
            .map(|(&k, _)| k)
            .collect();
        // A node is free when `move_held` (to where it is, a no-op for a held node)
        // refuses it as not held.
        let mut free_nodes = Vec::with_capacity(4);
        for k in free {
            let position = c.cloth.position(k).unwrap_or([0.0; 3]);
            if c.cloth
                .move_held(&[haptex_cloth::lsm::HeldNode { node: k, position }])
                .is_err()
            {
                free_nodes.push(k);
            }
        }
        let free = free_nodes;
        c.region = free;
        c.refresh_stiffness()?;
        let frame = c.frame([0.0; 3]);
        c.read_boundary();
        let bz = std::mem::take(&mut c.bz);
        c.ssm.reset_frames(frame, &bz)?;
        c.bz = bz;
        Ok(c)
    }

    fn refresh_stiffness(&mut self) -> Result<(), SsmError> {
        if self.region.is_empty() {
            return Err(SsmError::Off {
                x: self.ssm.centre[0],
                y: self.ssm.centre[1],
                what: "cloth's free nodes",
            });
        }
        let k = self
            .cloth
            .region_stiffness(&self.region, self.p.stiffness_df_n)?;
        self.compliance = invert(&k)?;
        Ok(())
    }

    fn read_boundary(&mut self) {
        let x = self.cloth.positions();
        for (z, (nodes, w)) in self.bz.iter_mut().zip(&self.bmap) {
            *z = (0..4).map(|q| w[q] * x[nodes[q]][2]).sum();
        }
    }

    fn frame(&self, applied: [f64; 3]) -> Frame {
        let x = self.cloth.positions();
        let [a, b, c, d] = self.corners.map(|k| x[k.index()]);
        let dist = |p: [f64; 3], q: [f64; 3]| {
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        };
        let ex = 0.5 * (dist(a, b) + dist(c, d)) / self.dx - 1.0;
        let ey = 0.5 * (dist(a, c) + dist(b, d)) / self.dx - 1.0;
        let mut tension = [0.0; 2];
        let mut tangent = [0.0; 2];
        for (q, e) in [ex, ey].into_iter().enumerate() {
            let law = &self.laws[q];
            tension[q] = law.loading(e);
            let de = 1e-6 * law.eps_m;
            tangent[q] = ((law.loading(e + de) - law.loading(e - de)) / (2.0 * de)).max(0.0);
        }
        Frame {
            t_s: self.t_s,
            applied_n: applied,
            compliance: self.compliance,
            tension_n_per_m: tension,
            tangent_n_per_m: tangent,
        }
    }

    /// The cloth.
    pub fn cloth(&self) -> &Cloth {
        &self.cloth
    }

    /// The patch.
    pub fn ssm(&self) -> &Ssm {
        &self.ssm
    }

    /// Refreshes of `K_r` that failed (the last one was kept).
    pub fn stiffness_failures(&self) -> u64 {
        self.stiffness_failures
    }

    /// LSM steps so far.
    pub fn lsm_steps(&self) -> u64 {
        self.steps
    }

    /// One 1 kHz tick of the patch; every `lsm_step_s/dt_s` ticks also one LSM step (the
    /// averaged force to the LSM nodes, `Cloth::step`, the new frame, `K_r` refreshed).
    /// The patch tick allocates nothing; an LSM step with a `K_r` refresh does (static
    /// solves on clones: the LSM thread's work).
    pub fn tick(&mut self, x: &SsmInput) -> Result<SsmOutput, SsmError> {
        let out = self.ssm.tick(x)?;
        self.t_s = x.t_s;
        self.tick += 1;
        if self.tick >= self.ticks_per_step {
            self.tick = 0;
            self.lsm_step()?;
        }
        Ok(out)
    }

    fn lsm_step(&mut self) -> Result<(), SsmError> {
        let f = self.ssm.take_mean_force();
        for (&k, &w) in self.corners.iter().zip(&self.corner_w) {
            if self.region.contains(&k) {
                self.cloth.set_force(k, f.map(|v| v * w))?;
            }
        }
        self.cloth.step();
        self.steps += 1;
        let every = u64::from(self.p.stiffness_every);
        if every > 0 && self.steps.is_multiple_of(every) && self.refresh_stiffness().is_err() {
            // The finite differences' static solves did not converge (or the result was
            // singular): keep the last `K_r`, which only shapes the response between LSM
            // steps, never the static answer; counted for the caller.
            self.stiffness_failures += 1;
        }
        let mut frame = self.frame(f);
        frame.t_s = self.t_s;
        self.read_boundary();
        let bz = std::mem::take(&mut self.bz);
        let r = self.ssm.push_frame(frame, &bz);
        self.bz = bz;
        r
    }

    /// The heights of the cloth's rest-plane point `(x, y)` read from the LSM (bilinear),
    /// m.
    pub fn lsm_height(&self, x: f64, y: f64) -> Result<f64, SsmError> {
        let (nodes, w) = cell(self.n, self.dx, x, y).ok_or(SsmError::Off {
            x,
            y,
            what: "cloth",
        })?;
        let p = self.cloth.positions();
        Ok((0..4).map(|q| w[q] * p[nodes[q]][2]).sum())
    }
}
