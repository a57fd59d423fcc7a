//! The bending hinges of the quadratic model and their calibration on two cylinders.

use super::*;

/// The bending hinges and their calibration: the hinge records, the coefficient table per
/// hinge shape (weighted by the direction of the rest edge), the thresholds of the
/// bending Jenkins elements per shape and their stick ratio `ρ`.
pub(super) struct HingeParts {
    pub(super) hinges: Vec<Hinge>,
    pub(super) hinge_shapes: Vec<[f64; 4]>,
    pub(super) hinge_limits: Vec<f64>,
    pub(super) bend_ratio: f64,
}

/// Build and calibrate the hinges over the interior edges of the mesh (the second stage
/// of [`Cloth::new`]).
pub(super) fn build_hinges(mat: &Material, side: f64, mesh: &MeshParts) -> HingeParts {
    let (dx, rest, corners) = (mesh.dx, &mesh.rest, &mesh.corners);
    // Bending: quadratic model over interior edges.
    let mut edges: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
    for t in corners {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let opp = t[(e + 2) % 3];
            edges.entry((a.min(b), a.max(b))).or_default().push(opp);
        }
    }
    let p2 = |k: usize| [rest[k][0], rest[k][1]];
    let mut hinges: Vec<Hinge> = Vec::new();
    let mut hinge_keys: Vec<[f64; 5]> = Vec::new();
    for (&(x0, x1), opp) in &edges {
        if opp.len() != 2 {
            continue;
        }
        let (x2, x3) = (opp[0], opp[1]);
        let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
        let e0 = sub(p2(x1), p2(x0));
        let e1 = sub(p2(x2), p2(x0));
        let e2 = sub(p2(x3), p2(x0));
        let e3 = sub(p2(x2), p2(x1));
        let e4 = sub(p2(x3), p2(x1));
        // Cotangents of the interior angles at x0 (between e0 and e1, e2) and at x1
        // (between −e0 and e3, e4); with these K·x vanishes for any flat configuration.
        let m0 = [-e0[0], -e0[1]];
        let c01 = cot(e0, e1);
        let c02 = cot(e0, e2);
        let c03 = cot(m0, e3);
        let c04 = cot(m0, e4);
        let kv = [c03 + c04, c01 + c02, -c01 - c03, -c02 - c04];
        let area = |a: [f64; 2], b: [f64; 2]| 0.5 * (a[0] * b[1] - a[1] * b[0]).abs();
        let a_sum = area(e0, e1) + area(e0, e2);
        let scale = (3.0 / a_sum).sqrt();
        // The class of the hinge's rest edge: along y (it bends with a curvature along x,
        // warp), along x (weft), or diagonal (both).
        let class = if e0[0].abs() < 1e-9 * dx {
            0.0
        } else if e0[1].abs() < 1e-9 * dx {
            1.0
        } else {
            2.0
        };
        let c = kv.map(|c| c * scale * dx);
        let shape = intern(&mut hinge_keys, [c[0], c[1], c[2], c[3], class]);
        hinges.push(Hinge {
            nodes: [x0 as u32, x1 as u32, x2 as u32, x3 as u32],
            free: [FIXED; 4],
            shape,
        });
    }
    let (hinge_shapes, hinge_limits, bend_ratio) =
        calibrate(mat, side, dx, rest, &hinges, &hinge_keys);
    HingeParts {
        hinges,
        hinge_shapes,
        hinge_limits,
        bend_ratio,
    }
}

/// The calibration of the hinges on the two cylinders of curvature `1/L` (along x: warp
/// B and 2HB; along y: weft): the coefficient table per hinge shape scaled by its class
/// weight, the bending thresholds per shape, and the stick ratio `ρ`.
fn calibrate(
    mat: &Material,
    side: f64,
    dx: f64,
    rest: &[[f64; 3]],
    hinges: &[Hinge],
    hinge_keys: &[[f64; 5]],
) -> (Vec<[f64; 4]>, Vec<f64>, f64) {
    let mut hinge_shapes: Vec<[f64; 4]> = hinge_keys
        .iter()
        .map(|k| [k[0] / dx, k[1] / dx, k[2] / dx, k[3] / dx])
        .collect();
    let class: Vec<usize> = hinge_keys.iter().map(|k| k[4] as usize).collect();
    // Calibration on the two cylinders of curvature κ = 1/L, along x (warp B) and along
    // y (weft B). Per hinge shape, σ_d = |v|/κ on the cylinder along d (every hinge of a
    // shape has the same). The hinges of class c are scaled by a weight a_c, so the
    // cylinder along d stores ½ κ² Σ_c a_c S_dc with S_dc = Σ_{h ∈ c} σ_{h,d}²; it must
    // store ½ B_d κ² per area of the n − 2 interior hinge lines, each a strip dx wide
    // (the boundary edges carry no hinge). Two equations, with the diagonal class
    // between the other two, a₂ = (a₀ + a₁)/2.
    let kappa = 1.0 / side;
    let inner = (side - dx) * side;
    let mut sigma = vec![[0.0f64; 2]; hinge_shapes.len()];
    for dir in 0..2 {
        let pos: Vec<[f64; 3]> = rest
            .iter()
            .map(|p| {
                let th = kappa * p[dir];
                let (u, z) = (th.sin() / kappa, (1.0 - th.cos()) / kappa);
                if dir == 0 { [u, p[1], z] } else { [p[0], u, z] }
            })
            .collect();
        for hg in hinges {
            sigma[hg.shape as usize][dir] =
                (2.0 * hinge_energy(hg, &hinge_shapes, &pos)).sqrt() / kappa;
        }
    }
    // Σ_h w_h x_{h,d} over the classes, as the 2×2 system for (a₀, a₁) with a₂ their mean,
    // solved for the right-hand sides; a weight that would come out negative (a fabric
    // far stiffer one way than the mesh's diagonals allow) is held at a small positive
    // value, and the mesh test then shows the error.
    let solve_classes = |x: &dyn Fn(usize, usize) -> f64, rhs: [f64; 2]| -> [f64; 3] {
        let mut m = [[0.0f64; 3]; 2];
        for hg in hinges {
            let sh = hg.shape as usize;
            for d in 0..2 {
                m[d][class[sh]] += x(sh, d);
            }
        }
        let a = [
            [m[0][0] + 0.5 * m[0][2], m[0][1] + 0.5 * m[0][2]],
            [m[1][0] + 0.5 * m[1][2], m[1][1] + 0.5 * m[1][2]],
        ];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let w0 = (rhs[0] * a[1][1] - a[0][1] * rhs[1]) / det;
        let w1 = (a[0][0] * rhs[1] - a[1][0] * rhs[0]) / det;
        let floor = 1e-3 * w0.abs().max(w1.abs());
        let (w0, w1) = (w0.max(floor), w1.max(floor));
        [w0, w1, 0.5 * (w0 + w1)]
    };
    let (bw, bf) = (&mat.bending_warp, &mat.bending_weft);
    let weights = solve_classes(&|sh, d| sigma[sh][d].powi(2), [bw.b * inner, bf.b * inner]);
    for (s, &c) in hinge_shapes.iter_mut().zip(&class) {
        let root = weights[c].sqrt();
        s.iter_mut().for_each(|x| *x *= root);
    }
    for (sg, &c) in sigma.iter_mut().zip(&class) {
        let root = weights[c].sqrt();
        sg.iter_mut().for_each(|x| *x *= root);
    }
    // The bending Jenkins elements: stick stiffness ρ times the hinge's own (ρ = k_h/B,
    // the same both ways) and a threshold r = c_class·σ̄ per hinge (σ̄ the mean of its σ_d),
    // set so a cylinder along d bent past the stick range carries the moment 2HB_d/2 on
    // top of B_d κ: Σ_h ρ r_h σ_{h,d} = (2HB_d/2)·(inner area).
    let bend_ratio = (bw.k_h + bf.k_h) / (bw.b + bf.b).max(1e-300);
    let mean_sigma = |sh: usize| 0.5 * (sigma[sh][0] + sigma[sh][1]);
    let c_lim = solve_classes(
        &|sh, d| bend_ratio * mean_sigma(sh) * sigma[sh][d],
        [bw.h * inner, bf.h * inner],
    );
    // The diagonal hinges do not bend on either cylinder (their four nodes stay
    // coplanar): they carry twist, and no threshold (rounding is set to zero).
    let top = (0..hinge_shapes.len()).map(mean_sigma).fold(0.0, f64::max);
    let hinge_limits: Vec<f64> = (0..hinge_shapes.len())
        .map(|sh| {
            let s = mean_sigma(sh);
            if s > 1e-9 * top {
                c_lim[class[sh]] * s
            } else {
                0.0
            }
        })
        .collect();
    (hinge_shapes, hinge_limits, bend_ratio)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lsm::test_support::*;

    #[test]
    fn bending_vanishes_when_flat_and_under_rigid_motion() {
        let m = material();
        let mut c = Cloth::new(&m, 9, 0.1, Clamp::OneEdge, LsmParams::default()).expect("cloth");
        let flat: f64 = c
            .hinges
            .iter()
            .map(|hg| hinge_energy(hg, &c.hinge_shapes, &c.x))
            .sum();
        // A flat in-plane stretch and a rigid rotation about the clamp line.
        let th = 0.7f64;
        for p in c.x.iter_mut() {
            let (x, y) = (1.01 * p[0], 0.98 * p[1]);
            *p = [x * th.cos(), y, x * th.sin()];
        }
        let moved: f64 = c
            .hinges
            .iter()
            .map(|hg| hinge_energy(hg, &c.hinge_shapes, &c.x))
            .sum();
        assert!(
            flat < 1e-20 && moved < 1e-20,
            "flat {flat:e} J, rotated {moved:e} J"
        );
    }
}
