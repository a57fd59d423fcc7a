//! Virtual KES-F tests: the standard protocols driven on the simulated material, and the
//! KES parameters read back from the simulated curves the way KES-FB reads them.
//!
//! - Tensile (KES-FB1): strain-controlled loading to 500 gf/cm and unloading to zero
//!   tension. EMT = strain at 500 gf/cm; WT = ∫T dε (loading); LT = WT/(500·EMT/200);
//!   RT = recovered work / WT.
//! - Shear (KES-FB1): ±8° cycle. G = mean slope of both branches between 0.5° and 5°
//!   (positive and negative sides); 2HG, 2HG5 = loop widths at ±0.5°, ±5°.
//! - Pure bending (KES-FB2): ±2.5 cm⁻¹ cycle. B = mean slope of both branches between
//!   0.5 and 1.5 cm⁻¹; 2HB = loop width at ±1 cm⁻¹.
//! - Compression (KES-FB3): 0.5 → 50 gf/cm² and back. T0, TM = thickness at 0.5 and
//!   50 gf/cm²; WC = ∫P dT; LC = WC/(50·(T0−TM)/2); RC = recovered/WC.
//! - Peirce cantilever: a strip of the fabric's weight and elastic bending rigidity slides
//!   over a platform edge until its tip line droops 41.5°; the bending length is half
//!   the overhang. The strip is solved as a large-deflection elastica.
//!
//! These tests exercise the material laws (history, Jenkins slip, numerical reading of
//! the curves); the mesh-level versions are `haptex_cloth::meshkes`, on the large-scale
//! model's mesh.

use crate::fabric::{Fabric, KesKey};
use crate::material::{Bending, Compression, Jenkins, Shear, Tensile};
use crate::units::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// One recovered parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Recovered {
    /// The fabric file's value.
    pub measured: f64,
    /// Read back from the simulated curve.
    pub recovered: f64,
    /// `(recovered − measured)/measured`.
    pub rel_err: f64,
}

/// A simulated test curve (x, y) in KES units, for plotting.
#[derive(Clone, Debug, Serialize)]
pub struct Curve {
    /// Name, e.g. `tensile warp`.
    pub name: String,
    /// X axis label.
    pub x: String,
    /// Y axis label.
    pub y: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// Result of all tests.
#[derive(Clone, Debug, Serialize)]
pub struct KesReport {
    /// Parameter (e.g. `EMT.warp`, `bending_length_cm`) → recovered.
    pub params: BTreeMap<String, Recovered>,
    /// Curves.
    #[serde(skip)]
    pub curves: Vec<Curve>,
}

fn rec(measured: f64, recovered: f64) -> Recovered {
    Recovered {
        measured,
        recovered,
        rel_err: (recovered - measured) / measured,
    }
}

fn trapz(p: &[(f64, f64)]) -> f64 {
    p.windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum()
}

/// Value of a branch at x by linear interpolation (branch sorted by x or reverse).
fn at(branch: &[(f64, f64)], x: f64) -> f64 {
    for w in branch.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a.0 - x) * (b.0 - x) <= 0.0 && a.0 != b.0 {
            return a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0);
        }
    }
    f64::NAN
}

/// Tensile test of one direction; returns (EMT %, LT, WT gf·cm/cm², RT %) and the curve.
pub fn tensile_test(t: &Tensile) -> ([f64; 4], Vec<(f64, f64)>) {
    let tm = gf_per_cm_to_n_per_m(500.0);
    let de = t.eps_m / 4000.0;
    let mut load = vec![(0.0, 0.0)];
    let mut e = 0.0;
    let mut e_r: f64 = 0.0;
    // Load until 500 gf/cm.
    loop {
        e += de;
        e_r = e_r.max(e);
        let tt = t.tension(e, e_r);
        if tt >= tm {
            let (e0, t0) = *load.last().unwrap_or(&(0.0, 0.0));
            let ec = e0 + (tm - t0) * (e - e0) / (tt - t0);
            load.push((ec, tm));
            e = ec;
            e_r = ec;
            break;
        }
        load.push((e, tt));
        if e > 10.0 {
            break;
        }
    }
    let emt = e;
    // Unload to zero tension.
    let mut unload = vec![(e, t.tension(e, e_r))];
    while e > 0.0 {
        e = (e - de).max(0.0);
        let tt = t.tension(e, e_r);
        unload.push((e, tt));
        if tt <= 0.0 {
            break;
        }
    }
    let wt = trapz(&load);
    let wr = -trapz(&unload);
    let lt = wt / (tm * emt / 2.0);
    let kes = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
        p.iter()
            .map(|&(e, t)| (100.0 * e, t / gf_per_cm_to_n_per_m(1.0)))
            .collect()
    };
    let mut curve = kes(&load);
    curve.extend(kes(&unload));
    (
        [
            100.0 * emt,
            lt,
            wt / gf_cm_per_cm2_to_j_per_m2(1.0),
            100.0 * wr / wt,
        ],
        curve,
    )
}

/// A branch of a test curve, (x, y) points.
pub type Branch = Vec<(f64, f64)>;

/// A symmetric cycle 0 → +a → −a → +a of a hysteretic law; returns the branch going down
/// (+a → −a) and the branch going up (−a → +a).
pub fn cycle(a: f64, steps: usize, mut f: impl FnMut(f64) -> f64) -> (Branch, Branch) {
    let dx = a / steps as f64;
    for i in 0..=steps {
        f(i as f64 * dx);
    }
    let down: Vec<(f64, f64)> = (0..=2 * steps)
        .map(|i| {
            let x = a - i as f64 * dx;
            (x, f(x))
        })
        .collect();
    let up: Vec<(f64, f64)> = (0..=2 * steps)
        .map(|i| {
            let x = -a + i as f64 * dx;
            (x, f(x))
        })
        .collect();
    (down, up)
}

/// Mean slope of both branches between `lo` and `hi` on both sides, and loop widths at `w1`
/// and `w2` (averaged over ±).
pub fn read_loop(
    down: &[(f64, f64)],
    up: &[(f64, f64)],
    lo: f64,
    hi: f64,
    w1: f64,
    w2: f64,
) -> (f64, f64, f64) {
    let slope = |b: &[(f64, f64)], x0: f64, x1: f64| (at(b, x1) - at(b, x0)) / (x1 - x0);
    let g = 0.25
        * (slope(up, lo, hi) + slope(down, lo, hi) + slope(up, -hi, -lo) + slope(down, -hi, -lo));
    let width = |x: f64| 0.5 * ((at(up, x) - at(down, x)) + (at(up, -x) - at(down, -x)));
    (g, width(w1), width(w2))
}

/// Shear test; returns (G gf/(cm·deg), 2HG, 2HG5 gf/cm) and the curve (deg, gf/cm).
pub fn shear_test(s: &Shear) -> ([f64; 3], Vec<(f64, f64)>) {
    let mut j = Jenkins::default();
    let a = 8f64.to_radians();
    let (down, up) = cycle(a, 8000, |g| s.force(g, &mut j));
    let k = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
        p.iter()
            .map(|&(g, f)| (g.to_degrees(), f / gf_per_cm_to_n_per_m(1.0)))
            .collect()
    };
    let (dk, uk) = (k(&down), k(&up));
    let (g, w05, w5) = read_loop(&dk, &uk, 0.5, 5.0, 0.5, 5.0);
    let mut curve = dk;
    curve.extend(uk);
    ([g, w05, w5], curve)
}

/// Bending test; returns (B gf·cm²/cm, 2HB gf·cm/cm) and the curve (1/cm, gf·cm/cm).
pub fn bending_test(b: &Bending) -> ([f64; 2], Vec<(f64, f64)>) {
    let mut j = Jenkins::default();
    let a = per_cm_to_per_m(2.5);
    let (down, up) = cycle(a, 5000, |k| b.moment(k, &mut j));
    let k = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
        p.iter()
            .map(|&(c, m)| (c / 100.0, m / gf_cm_per_cm_to_n_m_per_m(1.0)))
            .collect()
    };
    let (dk, uk) = (k(&down), k(&up));
    let (bb, w1, _) = read_loop(&dk, &uk, 0.5, 1.5, 1.0, 1.0);
    let mut curve = dk;
    curve.extend(uk);
    ([bb, w1], curve)
}

/// Compression test; returns (T0 mm, TM mm, LC, WC gf·cm/cm², RC %) and the curve (mm, gf/cm²).
pub fn compression_test(c: &Compression) -> ([f64; 5], Vec<(f64, f64)>) {
    let n = 4000;
    // Thickness from the pressure law: sweep t from T0 down to TM and back.
    let ts: Vec<f64> = (0..=n)
        .map(|i| c.t0 - (c.t0 - c.tm) * i as f64 / n as f64)
        .collect();
    let load: Vec<(f64, f64)> = ts.iter().map(|&t| (t, c.pressure(t, true))).collect();
    let unload: Vec<(f64, f64)> = ts
        .iter()
        .rev()
        .map(|&t| (t, c.pressure(t, false)))
        .collect();
    // Read T0 where P = 0.5 gf/cm² and TM where P = 50 gf/cm².
    let inv = |p: f64, br: &[(f64, f64)]| -> f64 {
        for w in br.windows(2) {
            if (w[0].1 - p) * (w[1].1 - p) <= 0.0 && w[0].1 != w[1].1 {
                return w[0].0 + (w[1].0 - w[0].0) * (p - w[0].1) / (w[1].1 - w[0].1);
            }
        }
        br.last().map_or(f64::NAN, |x| x.0)
    };
    let t0 = inv(c.p0, &load);
    let tm = inv(c.pm, &load);
    let wc = -trapz(&load);
    let wr = trapz(&unload);
    let lc = wc / (c.pm * (t0 - tm) / 2.0);
    let to_kes = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
        p.iter()
            .map(|&(t, pr)| (t * 1e3, pr / gf_per_cm2_to_pa(1.0)))
            .collect()
    };
    let mut curve = to_kes(&load);
    curve.extend(to_kes(&unload));
    (
        [
            t0 * 1e3,
            tm * 1e3,
            lc,
            wc / gf_cm_per_cm2_to_j_per_m2(1.0),
            100.0 * wr / wc,
        ],
        curve,
    )
}

/// Integrate the elastica from the clamp with root curvature `k0`: state (θ, κ, x, y),
/// `θ' = κ`, `κ' = −q (L − s) cos θ / B`, `x' = cos θ`, `y' = sin θ` (RK4). Returns the
/// tip curvature and the tip position.
fn shoot(k0: f64, l: f64, b: f64, q: f64, n: usize) -> (f64, f64, f64) {
    let h = l / n as f64;
    let f = |s: f64, st: [f64; 4]| -> [f64; 4] {
        [
            st[1],
            -q * (l - s) * st[0].cos() / b,
            st[0].cos(),
            st[0].sin(),
        ]
    };
    let mut st = [0.0, k0, 0.0, 0.0];
    for i in 0..n {
        let s0 = i as f64 * h;
        let a1 = f(s0, st);
        let add = |st: [f64; 4], k: [f64; 4], c: f64| {
            [
                st[0] + c * k[0],
                st[1] + c * k[1],
                st[2] + c * k[2],
                st[3] + c * k[3],
            ]
        };
        let a2 = f(s0 + 0.5 * h, add(st, a1, 0.5 * h));
        let a3 = f(s0 + 0.5 * h, add(st, a2, 0.5 * h));
        let a4 = f(s0 + h, add(st, a3, h));
        for j in 0..4 {
            st[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
        }
    }
    (st[1], st[2], st[3])
}

/// Tip droop (radians, below horizontal, of the chord from the clamp to the tip) of an
/// elastic strip of length `l` (m), rigidity `b` (N·m) and weight `q` (N/m² per width):
/// the large-deflection elastica solved by shooting on the root curvature so that the
/// free end carries no moment.
pub fn cantilever_droop(l: f64, b: f64, q: f64) -> f64 {
    let n = 400;
    // The root moment lies between 0 and the straight-strip value q L²/2.
    let (mut lo, mut hi) = (0.0, q * l * l / (2.0 * b));
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        let (k_tip, _, _) = shoot(mid, l, b, q, n);
        if k_tip > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (_, x, y) = shoot(0.5 * (lo + hi), l, b, q, n);
    y.atan2(x)
}

/// Peirce cantilever: the overhang whose tip line droops 41.5°, halved (m).
pub fn bending_length(b: f64, q: f64) -> f64 {
    let target = 41.5f64.to_radians();
    let c = (b / q).cbrt();
    // Droop grows monotonically with the overhang up to well past 41.5° (77° at 4c).
    let (mut lo, mut hi) = (0.2 * c, 4.0 * c);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if cantilever_droop(mid, b, q) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.25 * (lo + hi)
}

/// Run every test on a fabric.
pub fn run(f: &Fabric) -> KesReport {
    let mut params = BTreeMap::new();
    let mut curves = Vec::new();
    for (dir, sel) in [("warp", true), ("weft", false)] {
        let v = |k: KesKey| if sel { f.warp(k) } else { f.weft(k) };
        let t = Tensile::from_kes(v(KesKey::Lt), v(KesKey::Emt), v(KesKey::Rt));
        let ([emt, lt, wt, rt], c) = tensile_test(&t);
        params.insert(format!("EMT.{dir}"), rec(v(KesKey::Emt), emt));
        params.insert(format!("LT.{dir}"), rec(v(KesKey::Lt), lt));
        params.insert(format!("WT.{dir}"), rec(v(KesKey::Wt), wt));
        params.insert(format!("RT.{dir}"), rec(v(KesKey::Rt), rt));
        curves.push(Curve {
            name: format!("tensile {dir}"),
            x: "strain (%)".into(),
            y: "tension (gf/cm)".into(),
            points: c,
        });
        let s = Shear::from_kes(v(KesKey::G), v(KesKey::TwoHg), v(KesKey::TwoHg5));
        let ([g, hg, hg5], c) = shear_test(&s);
        params.insert(format!("G.{dir}"), rec(v(KesKey::G), g));
        params.insert(format!("2HG.{dir}"), rec(v(KesKey::TwoHg), hg));
        params.insert(format!("2HG5.{dir}"), rec(v(KesKey::TwoHg5), hg5));
        curves.push(Curve {
            name: format!("shear {dir}"),
            x: "shear angle (deg)".into(),
            y: "shear force (gf/cm)".into(),
            points: c,
        });
        let b = Bending::from_kes(v(KesKey::B), v(KesKey::TwoHb));
        let ([bb, hb], c) = bending_test(&b);
        params.insert(format!("B.{dir}"), rec(v(KesKey::B), bb));
        params.insert(format!("2HB.{dir}"), rec(v(KesKey::TwoHb), hb));
        curves.push(Curve {
            name: format!("bending {dir}"),
            x: "curvature (1/cm)".into(),
            y: "moment (gf cm/cm)".into(),
            points: c,
        });
        // Peirce cantilever on the elastic rigidity.
        let q = mg_per_cm2_to_kg_per_m2(f.value(KesKey::W)) * 9.80665;
        let c_m = bending_length(b.b, q);
        let c_kes = (v(KesKey::B) / (f.value(KesKey::W) * 1e-3)).cbrt();
        params.insert(format!("bending_length_cm.{dir}"), rec(c_kes, 100.0 * c_m));
    }
    let c = Compression::from_kes(
        f.value(KesKey::T0),
        f.value(KesKey::Tm),
        f.value(KesKey::Lc),
        f.value(KesKey::Rc),
    );
    let ([t0, tm, lc, wc, rc], cc) = compression_test(&c);
    params.insert("T0".into(), rec(f.value(KesKey::T0), t0));
    params.insert("TM".into(), rec(f.value(KesKey::Tm), tm));
    params.insert("LC".into(), rec(f.value(KesKey::Lc), lc));
    params.insert("WC".into(), rec(f.value(KesKey::Wc), wc));
    params.insert("RC".into(), rec(f.value(KesKey::Rc), rc));
    curves.push(Curve {
        name: "compression".into(),
        x: "thickness (mm)".into(),
        y: "pressure (gf/cm2)".into(),
        points: cc,
    });
    KesReport { params, curves }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_deflection_limit() {
        // For a light load the tip deflection is q L^4 / (8 B).
        let (b, q, l) = (1.0, 1e-3, 1.0);
        let d = cantilever_droop(l, b, q);
        let want = (q * l.powi(4) / (8.0 * b)).atan2(l);
        assert!((d - want).abs() < 1e-3 * want, "{d} vs {want}");
        // Peirce: at 41.5 degrees the overhang is about twice (B/q)^(1/3).
        let c = bending_length(b, q);
        let c0 = (b / q).cbrt();
        assert!((c / c0 - 1.0).abs() < 0.1, "{c} vs {c0}");
    }
}
