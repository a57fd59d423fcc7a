//! Virtual KES-F tests on the large-scale model's mesh: the tests of [`crate::kes`] run on
//! the material laws; these run on the discretised cloth the LSM simulates, so they check
//! the mesh, its calibration and the solver together.
//!
//! - Tensile: a 5 cm square sample (the KES-FB1 gauge length), clamped along one edge and
//!   pulled along the opposite, free edge by a line tension raised to 500 gf/cm, without
//!   gravity, then unloaded to zero; each load is a static solve whose state enters the
//!   loading history (the LSM's unloading loss RT). EMT is the mean strain of the pulled
//!   edge at 500 gf/cm, WT the work `∫T dε` of the loading curve, LT = WT/(500·EMT/2),
//!   RT the recovered work over WT (KES units).
//! - Peirce cantilever: a cloth clamped along one edge (two lines of nodes held) droops
//!   under its weight; the overhang whose tip line (clamp to the middle of the free edge)
//!   droops 41.5° is found
//!   by bisection, and the bending length is half of it. The LSM's bending is isotropic
//!   (its hinges are calibrated to the mean of warp and weft B), so the reference is
//!   `(B̄/W)^{1/3}` with `B̄` that mean.

use crate::kes::{Curve, Recovered};
use crate::lsm::{Clamp, Cloth};
use crate::material::Material;
use crate::units::*;

/// Nodes per side of the test meshes.
pub const GRID: usize = 21;

/// Recovered parameters with their keys, and the curves, of the mesh tests.
pub type MeshReport = (Vec<(String, Recovered)>, Vec<Curve>);

/// Recovered `[EMT %, LT, WT gf·cm/cm², RT %]` and the curve, loading then unloading
/// (strain %, tension gf/cm).
pub type TensileResult = ([f64; 4], Vec<(f64, f64)>);

/// Tension steps of the tensile test.
const STEPS: usize = 25;

/// The tensile test on the mesh along warp (`warp = true`) or weft, loading to 500 gf/cm
/// and unloading to zero.
pub fn tensile(m: &Material, warp: bool, n: usize) -> Result<TensileResult, String> {
    let mut mat = m.clone();
    if !warp {
        // The test pulls along the mesh's x axis: give x the weft law.
        std::mem::swap(&mut mat.tensile_warp, &mut mat.tensile_weft);
    }
    let side = 0.05;
    let mut c = Cloth::new(&mat, n, side, Clamp::OneEdge, 0.04)?;
    c.set_gravity(0.0)?;
    let dx = side / (n - 1) as f64;
    let tm = gf_per_cm_to_n_per_m(500.0);
    let edge: Vec<usize> = (0..n).filter_map(|j| c.node(n - 1, j)).collect();
    let load = |c: &mut Cloth, t: f64| -> Result<f64, String> {
        for (j, &node) in edge.iter().enumerate() {
            let trib = if j == 0 || j == n - 1 { dx / 2.0 } else { dx };
            c.set_force(node, [t * trib, 0.0, 0.0])?;
        }
        c.solve_static(1e-9, 200_000)?;
        // Quasi-static: each load's state enters the loading history.
        c.commit_history();
        Ok(edge.iter().map(|&k| c.x[k][0] - side).sum::<f64>() / (n as f64 * side))
    };
    let mut up = vec![(0.0, 0.0)];
    for k in 1..=STEPS {
        let t = tm * k as f64 / STEPS as f64;
        up.push((load(&mut c, t)?, t));
    }
    let mut down = vec![*up.last().unwrap_or(&(0.0, 0.0))];
    for k in (0..STEPS).rev() {
        let t = tm * k as f64 / STEPS as f64;
        down.push((load(&mut c, t)?, t));
    }
    let area = |p: &[(f64, f64)]| -> f64 {
        p.windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
            .sum()
    };
    let emt = up.last().map_or(0.0, |p| p.0);
    let wt = area(&up);
    let wr = -area(&down);
    let lt = wt / (tm * emt / 2.0);
    let kes_curve = up
        .iter()
        .chain(&down)
        .map(|&(e, t)| (100.0 * e, t / gf_per_cm_to_n_per_m(1.0)))
        .collect();
    Ok((
        [
            100.0 * emt,
            lt,
            wt / gf_cm_per_cm2_to_j_per_m2(1.0),
            100.0 * wr / wt,
        ],
        kes_curve,
    ))
}

/// Droop (radians) of the tip line of a cloth with an overhang `l` beyond its clamp. The
/// clamp holds two lines of nodes (one line alone is a hinge for the bending hinges), so
/// the mesh is `l` plus one cell long.
pub fn droop(m: &Material, l: f64, n: usize) -> Result<f64, String> {
    let dx = l / (n - 2) as f64;
    let side = l + dx;
    let mut c = Cloth::new(m, n, side, Clamp::OneEdge, 0.04)?;
    let second: Vec<(usize, [f64; 3])> = (0..n)
        .filter_map(|j| c.node(1, j))
        .map(|k| (k, c.x[k]))
        .collect();
    c.set_constraints(&second)?;
    c.solve_static(1e-7 * l, 200_000)?;
    let tip = c.node(n - 1, n / 2).ok_or("no tip node")?;
    let p = c.x[tip];
    Ok((-p[2]).atan2(p[0] - dx))
}

/// The Peirce bending length (m) on the mesh: half the overhang that droops 41.5°.
pub fn bending_length(m: &Material, n: usize) -> Result<f64, String> {
    let q = m.density * 9.80665;
    let b = 0.5 * (m.bending_warp.b + m.bending_weft.b);
    let c0 = (b / q).cbrt();
    let target = 41.5f64.to_radians();
    let (mut lo, mut hi) = (0.5 * c0, 4.0 * c0);
    if droop(m, lo, n)? > target || droop(m, hi, n)? < target {
        return Err(format!(
            "the droop does not cross 41.5° between overhangs {lo} and {hi} m"
        ));
    }
    // 16 halvings of 3.5 c: the overhang to 5e-5 c.
    for _ in 0..16 {
        let mid = 0.5 * (lo + hi);
        if droop(m, mid, n)? < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.25 * (lo + hi))
}

/// Every mesh test of a fabric: parameters keyed like [`crate::kes::KesReport`] with a
/// `mesh.` prefix, and the tensile curves.
pub fn run(f: &crate::Fabric, n: usize) -> Result<MeshReport, String> {
    let m = Material::from_fabric(f);
    let mut params = Vec::new();
    let mut curves = Vec::new();
    let rec = |measured: f64, recovered: f64| Recovered {
        measured,
        recovered,
        rel_err: (recovered - measured) / measured,
    };
    for (dir, warp) in [("warp", true), ("weft", false)] {
        let v = |k: &str| if warp { f.warp(k) } else { f.weft(k) };
        let ([emt, lt, wt, rt], c) = tensile(&m, warp, n)?;
        params.push((format!("mesh.EMT.{dir}"), rec(v("EMT"), emt)));
        params.push((format!("mesh.LT.{dir}"), rec(v("LT"), lt)));
        params.push((format!("mesh.WT.{dir}"), rec(v("WT"), wt)));
        params.push((format!("mesh.RT.{dir}"), rec(v("RT"), rt)));
        curves.push(Curve {
            name: format!("mesh tensile {dir}"),
            x: "strain (%)".into(),
            y: "tension (gf/cm)".into(),
            points: c,
        });
    }
    let c_m = bending_length(&m, n)?;
    let b_mean = 0.5 * (f.warp("B") + f.weft("B"));
    let c_kes = (b_mean / (f.value("W") * 1e-3)).cbrt();
    params.push(("mesh.bending_length_cm".into(), rec(c_kes, 100.0 * c_m)));
    Ok((params, curves))
}
