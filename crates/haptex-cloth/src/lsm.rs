//! The large-scale cloth model (LSM): the whole cloth at 25 Hz.
//!
//! **Mesh.** A square of side `L` on an `N×N` grid of nodes, two triangles per cell; warp
//! along x, weft along y, in the rest plane z = 0. Lumped masses from the areal density.
//!
//! **Energies.** Per triangle of rest area `A`, with the (linear in the nodes) warp and
//! weft vectors `a = F e_u`, `b = F e_v` of the deformation gradient `F`:
//! tensile `A [W_u(|a|−1) + W_v(|b|−1)]` from the KES-F loading curves
//! ([`crate::material::Tensile`]); shear by the two diagonal vectors
//! `d± = F (e_u ± e_v)/√2`, `A G (ε₊² + ε₋²)/2` (which is `A G γ²/4·2 = A G γ²/2` for a small
//! shear angle γ); bending by the quadratic bending model (Bergou et al. 2006), an energy
//! `½ xᵀ Q x` with a constant matrix `Q` built from cotangent weights of each edge's two
//! triangles and scaled so that a cylinder of curvature κ stores `B κ²/2` per area; gravity.
//!
//! **Integrator: projective dynamics** (Bouaziz et al. 2014) with implicit Euler. Each
//! step minimises `‖x − y‖²_M/(2h²) + E(x)`, `y = xₙ + h vₙ + h² g`, by alternating a
//! local step (each term's projection: tensile terms project `a` to the length at which a
//! spring of the system stiffness `w` carries the true tension, `p = â(|a| − T(ε)/w)`;
//! diagonal terms to unit length) and a global step with the constant matrix
//! `M/h² + Σ w AᵀA + Q`, factored once (faer's sparse Cholesky with a fill-reducing
//! ordering). Why: explicit integration cannot take 40 ms steps for fabrics (in-plane wave
//! speed ~100 m/s), implicit Euler with Newton needs a new factorisation every step,
//! while projective dynamics is unconditionally stable and factors once; the price is
//! linear convergence of the local–global iterations, which the warm start across steps
//! absorbs for a cloth settling under gravity. Hysteresis (RT, 2HG, 2HB) is not in the
//! LSM dynamics; it is part of the material laws and of the virtual tests.
//!
//! The static equilibrium of the same energy is solved by the same local–global
//! iterations without the inertia term, to a tight tolerance.
//!
//! **Interface for the small-scale models**: external forces on nodes, positional
//! constraints (refactoring the system), the state of a region, and a region's linearised
//! static stiffness `ΔF = K Δu` by finite differences of static solves.

// Loops over the three coordinates index several arrays at once; ranges read clearest.
#![allow(clippy::needless_range_loop)]

use crate::material::Material;
use serde::Serialize;

/// How the cloth is held on its stand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Clamp {
    /// Two opposite edges (x = 0 and x = L).
    TwoEdges,
    /// All four edges.
    FourEdges,
    /// One edge (x = 0): a cantilevered cloth.
    OneEdge,
}

impl Clamp {
    /// Whether the stand holds grid point `(i, j)` of an `n×n` cloth.
    fn holds(&self, n: usize, i: usize, j: usize) -> bool {
        match self {
            Clamp::TwoEdges => i == 0 || i == n - 1,
            Clamp::FourEdges => i == 0 || i == n - 1 || j == 0 || j == n - 1,
            Clamp::OneEdge => i == 0,
        }
    }
}

/// The system matrix as lower-triangle triplets, factored by faer's sparse Cholesky
/// (fill-reducing ordering), solved for the three coordinates at once.
struct Sparse {
    n: usize,
    entries: Vec<faer::sparse::Triplet<usize, usize, f64>>,
    llt: Option<faer::sparse::linalg::solvers::Llt<usize, f64>>,
}

impl std::fmt::Debug for Sparse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Sparse {{ n: {}, entries: {} }}",
            self.n,
            self.entries.len()
        )
    }
}

impl Clone for Sparse {
    fn clone(&self) -> Self {
        let mut s = Sparse {
            n: self.n,
            entries: self.entries.clone(),
            llt: None,
        };
        s.factor();
        s
    }
}

impl Sparse {
    fn new(n: usize) -> Self {
        Sparse {
            n,
            entries: Vec::new(),
            llt: None,
        }
    }
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        self.entries.push(faer::sparse::Triplet::new(i, j, v));
    }
    fn factor(&mut self) -> bool {
        // One core: the LSM thread shares the machine with the haptic thread.
        faer::set_global_parallelism(faer::Par::Seq);
        let Ok(m) = faer::sparse::SparseColMat::<usize, f64>::try_new_from_triplets(
            self.n,
            self.n,
            &self.entries,
        ) else {
            return false;
        };
        match m.sp_cholesky(faer::Side::Lower) {
            Ok(l) => {
                self.llt = Some(l);
                true
            }
            Err(_) => false,
        }
    }
    fn solve3(&self, x: &mut [[f64; 3]]) {
        use faer::linalg::solvers::SolveCore;
        let Some(l) = &self.llt else { return };
        let mut m = faer::Mat::<f64>::from_fn(self.n, 3, |i, j| x[i][j]);
        l.solve_in_place_with_conj(faer::Conj::No, m.as_mut());
        for (i, row) in x.iter_mut().enumerate() {
            *row = [m[(i, 0)], m[(i, 1)], m[(i, 2)]];
        }
    }
    fn bytes(&self) -> usize {
        // Triplets kept for cloning plus an estimate of the factor (the same order).
        self.entries.len() * std::mem::size_of::<faer::sparse::Triplet<usize, usize, f64>>() * 3
    }
}

/// A linear term `v = Σ c_k x_k` over up to four nodes with weight `w`.
#[derive(Clone, Copy, Debug)]
struct Term {
    nodes: [usize; 3],
    coef: [f64; 3],
    w: f64,
    kind: TermKind,
    area: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum TermKind {
    Warp,
    Weft,
    Diagonal,
}

/// The cloth.
#[derive(Clone, Debug)]
pub struct Cloth {
    /// Nodes per side.
    pub n: usize,
    /// Side, m.
    pub side: f64,
    /// Node positions, `[x, y, z]`.
    pub x: Vec<[f64; 3]>,
    /// Node velocities.
    pub v: Vec<[f64; 3]>,
    mass: Vec<f64>,
    fixed: Vec<bool>,
    rest: Vec<[f64; 3]>,
    terms: Vec<Term>,
    q: Vec<(usize, usize, f64)>,
    mat: Material,
    clamp: Clamp,
    h: f64,
    gravity: f64,
    damping: f64,
    /// Free-node numbering (−1 for fixed nodes) and its inverse.
    map: Vec<isize>,
    free: Vec<usize>,
    system: Sparse,
    statics: Option<Sparse>,
    /// Local–global iterations per step.
    pub iterations: usize,
    /// External force on each node (from the small-scale models at the contacts), N.
    f_ext: Vec<[f64; 3]>,
}

fn tri_coefs(p: [[f64; 2]; 3]) -> ([f64; 3], [f64; 3], f64) {
    // Dm = [p1 − p0, p2 − p0]; F = Ds Dm⁻¹; a = F e_u = Σ c_k x_k.
    let (e1, e2) = (
        [p[1][0] - p[0][0], p[1][1] - p[0][1]],
        [p[2][0] - p[0][0], p[2][1] - p[0][1]],
    );
    let det = e1[0] * e2[1] - e2[0] * e1[1];
    // Dm⁻¹ rows.
    let inv = [[e2[1] / det, -e2[0] / det], [-e1[1] / det, e1[0] / det]];
    // F e = Ds (Dm⁻¹ e): coefficients of (x1 − x0) and (x2 − x0).
    let cu = [inv[0][0], inv[1][0]];
    let cv = [inv[0][1], inv[1][1]];
    (
        [-(cu[0] + cu[1]), cu[0], cu[1]],
        [-(cv[0] + cv[1]), cv[0], cv[1]],
        0.5 * det.abs(),
    )
}

fn cot(a: [f64; 2], b: [f64; 2]) -> f64 {
    let dot = a[0] * b[0] + a[1] * b[1];
    let cross = (a[0] * b[1] - a[1] * b[0]).abs();
    dot / cross
}

impl Cloth {
    /// A flat cloth of `n×n` nodes, side `side` m, step `h` s.
    pub fn new(mat: &Material, n: usize, side: f64, clamp: Clamp, h: f64) -> Result<Cloth, String> {
        if !(3..=512).contains(&n) {
            return Err(format!(
                "grid {n} is invalid: between 3 and 512 nodes per side"
            ));
        }
        if !(side.is_finite() && side > 0.0 && side <= 10.0) {
            return Err(format!(
                "side {side} m is invalid: finite, > 0 and at most 10 m"
            ));
        }
        if !(h.is_finite() && h > 0.0 && h <= 1.0) {
            return Err(format!(
                "step {h} s is invalid: finite, > 0 and at most 1 s"
            ));
        }
        let dx = side / (n - 1) as f64;
        let id = |i: usize, j: usize| j * n + i;
        let mut rest = vec![[0.0; 3]; n * n];
        for j in 0..n {
            for i in 0..n {
                rest[id(i, j)] = [i as f64 * dx, j as f64 * dx, 0.0];
            }
        }
        let mut tris = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                tris.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
                tris.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let mut mass = vec![0.0; n * n];
        let mut terms = Vec::new();
        let tw = &mat.tensile_warp;
        let tf = &mat.tensile_weft;
        // System stiffness of the tensile terms: the loading tangent at 1 % strain or at
        // EMT/10, whichever is larger (the settling strains lie far below EMT).
        let k_of = |t: &crate::material::Tensile| {
            let e = (0.01f64).max(t.eps_m / 10.0).min(t.eps_m);
            let d = 1e-6 * t.eps_m;
            ((t.loading(e + d) - t.loading(e - d)) / (2.0 * d))
                .max(t.t_m * crate::material::ALPHA / t.eps_m)
        };
        let (kw, kf) = (k_of(tw), k_of(tf));
        let kd = 2.0 * mat.shear.g;
        for t in &tris {
            let p = [
                [rest[t[0]][0], rest[t[0]][1]],
                [rest[t[1]][0], rest[t[1]][1]],
                [rest[t[2]][0], rest[t[2]][1]],
            ];
            let (cu, cv, area) = tri_coefs(p);
            for &k in t {
                mass[k] += mat.density * area / 3.0;
            }
            terms.push(Term {
                nodes: *t,
                coef: cu,
                w: area * kw,
                kind: TermKind::Warp,
                area,
            });
            terms.push(Term {
                nodes: *t,
                coef: cv,
                w: area * kf,
                kind: TermKind::Weft,
                area,
            });
            let s = std::f64::consts::FRAC_1_SQRT_2;
            let dp = [
                s * (cu[0] + cv[0]),
                s * (cu[1] + cv[1]),
                s * (cu[2] + cv[2]),
            ];
            let dm = [
                s * (cu[0] - cv[0]),
                s * (cu[1] - cv[1]),
                s * (cu[2] - cv[2]),
            ];
            terms.push(Term {
                nodes: *t,
                coef: dp,
                w: area * kd,
                kind: TermKind::Diagonal,
                area,
            });
            terms.push(Term {
                nodes: *t,
                coef: dm,
                w: area * kd,
                kind: TermKind::Diagonal,
                area,
            });
        }
        // Bending: quadratic model over interior edges.
        let mut edges: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
        for t in &tris {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                let opp = t[(e + 2) % 3];
                edges.entry((a.min(b), a.max(b))).or_default().push(opp);
            }
        }
        let p2 = |k: usize| [rest[k][0], rest[k][1]];
        let mut qraw: Vec<(usize, usize, f64)> = Vec::new();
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
            let c01 = cot(e0, e1);
            let c02 = cot(e0, e2);
            let c03 = cot(e0, e3);
            let c04 = cot(e0, e4);
            let kv = [c03 + c04, c01 + c02, -c01 - c03, -c02 - c04];
            let area = |a: [f64; 2], b: [f64; 2]| 0.5 * (a[0] * b[1] - a[1] * b[0]).abs();
            let a_sum = area(e0, e1) + area(e0, e2);
            let scale = 3.0 / a_sum;
            let nodes = [x0, x1, x2, x3];
            for r in 0..4 {
                for c in 0..4 {
                    qraw.push((nodes[r], nodes[c], scale * kv[r] * kv[c]));
                }
            }
        }
        // Scale Q so a cylinder of curvature κ stores B κ²/2 per area (calibrated on this
        // mesh, warp and weft averaged).
        let mut cal = 0.0;
        for dir in 0..2 {
            let kappa = 1.0 / side;
            let pos: Vec<[f64; 3]> = rest
                .iter()
                .map(|p| {
                    let s = if dir == 0 { p[0] } else { p[1] };
                    let th = kappa * s;
                    let (u, z) = (th.sin() / kappa, (1.0 - th.cos()) / kappa);
                    if dir == 0 { [u, p[1], z] } else { [p[0], u, z] }
                })
                .collect();
            let mut e = 0.0;
            for &(r, c, v) in &qraw {
                e += 0.5
                    * v
                    * (pos[r][0] * pos[c][0] + pos[r][1] * pos[c][1] + pos[r][2] * pos[c][2]);
            }
            let b = if dir == 0 {
                mat.bending_warp.b
            } else {
                mat.bending_weft.b
            };
            // Interior area only: edges on the boundary carry no hinge.
            let inner = (side - 2.0 * dx) * side;
            cal += 0.5 * (0.5 * b * kappa * kappa * inner) / e.max(1e-300);
        }
        // Merge duplicates (each node pair appears once per shared hinge).
        qraw.sort_by_key(|a| (a.0, a.1));
        let mut q: Vec<(usize, usize, f64)> = Vec::with_capacity(qraw.len() / 3);
        for (r, c, v) in qraw {
            match q.last_mut() {
                Some(last) if last.0 == r && last.1 == c => last.2 += v * cal,
                _ => q.push((r, c, v * cal)),
            }
        }
        let fixed: Vec<bool> = (0..n * n).map(|k| clamp.holds(n, k % n, k / n)).collect();
        let mut map = vec![-1isize; n * n];
        let mut free = Vec::new();
        for k in 0..n * n {
            if !fixed[k] {
                map[k] = free.len() as isize;
                free.push(k);
            }
        }
        let mut cloth = Cloth {
            n,
            side,
            x: rest.clone(),
            v: vec![[0.0; 3]; n * n],
            mass,
            fixed,
            rest,
            terms,
            q,
            mat: mat.clone(),
            clamp,
            h,
            gravity: 9.80665,
            damping: 0.0,
            map,
            free,
            system: Sparse::new(0),
            statics: None,
            iterations: 10,
            f_ext: vec![[0.0; 3]; n * n],
        };
        cloth.system = cloth.assemble(true)?;
        Ok(cloth)
    }

    fn assemble(&self, inertia: bool) -> Result<Sparse, String> {
        let nf = self.free.len();
        let mut m = Sparse::new(nf);
        if inertia {
            for (fi, &k) in self.free.iter().enumerate() {
                m.add(fi, fi, self.mass[k] / (self.h * self.h));
            }
        }
        for t in &self.terms {
            for r in 0..3 {
                for c in 0..3 {
                    let (a, b) = (self.map[t.nodes[r]], self.map[t.nodes[c]]);
                    if a >= 0 && b >= 0 && a >= b {
                        m.add(a as usize, b as usize, t.w * t.coef[r] * t.coef[c]);
                    }
                }
            }
        }
        for &(r, c, v) in &self.q {
            let (a, b) = (self.map[r], self.map[c]);
            if a >= 0 && b >= 0 && a >= b {
                m.add(a as usize, b as usize, v);
            }
        }
        if m.factor() {
            Ok(m)
        } else {
            Err("the system matrix is not positive definite (is the cloth held at all?)".into())
        }
    }

    fn lin(&self, t: &Term, x: &[[f64; 3]]) -> [f64; 3] {
        let mut v = [0.0; 3];
        for k in 0..3 {
            for d in 0..3 {
                v[d] += t.coef[k] * x[t.nodes[k]][d];
            }
        }
        v
    }

    /// One local–global iteration towards the minimiser with inertia target `y`
    /// (`None`: static). Returns the largest node displacement.
    fn iterate(&mut self, y: Option<&[[f64; 3]]>) -> f64 {
        let nf = self.free.len();
        let mut rhs = vec![[0.0f64; 3]; nf];
        let h2 = self.h * self.h;
        if let Some(y) = y {
            for (fi, &k) in self.free.iter().enumerate() {
                for d in 0..3 {
                    rhs[fi][d] += self.mass[k] / h2 * y[k][d];
                }
            }
        } else {
            for (fi, &k) in self.free.iter().enumerate() {
                rhs[fi][2] -= self.mass[k] * self.gravity;
                for d in 0..3 {
                    rhs[fi][d] += self.f_ext[k][d];
                }
            }
        }
        for t in &self.terms {
            let a = self.lin(t, &self.x);
            let len = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-12);
            let target = match t.kind {
                TermKind::Warp | TermKind::Weft => {
                    let law = if t.kind == TermKind::Warp {
                        &self.mat.tensile_warp
                    } else {
                        &self.mat.tensile_weft
                    };
                    let k = t.w / t.area;
                    len - law.loading(len - 1.0) / k
                }
                TermKind::Diagonal => 1.0,
            };
            let p = [
                a[0] / len * target,
                a[1] / len * target,
                a[2] / len * target,
            ];
            for r in 0..3 {
                let node = t.nodes[r];
                let fi = self.map[node];
                if fi < 0 {
                    continue;
                }
                // w A_rᵀ (p − Σ_{fixed c} A_c x_c)
                let mut fixed_part = [0.0; 3];
                for c in 0..3 {
                    if self.map[t.nodes[c]] < 0 {
                        for d in 0..3 {
                            fixed_part[d] += t.coef[c] * self.x[t.nodes[c]][d];
                        }
                    }
                }
                for d in 0..3 {
                    rhs[fi as usize][d] += t.w * t.coef[r] * (p[d] - fixed_part[d]);
                }
            }
        }
        for &(r, c, v) in &self.q {
            let (a, b) = (self.map[r], self.map[c]);
            if a >= 0 && b < 0 {
                for d in 0..3 {
                    rhs[a as usize][d] -= v * self.x[c][d];
                }
            }
        }
        let mat = if y.is_some() {
            &self.system
        } else {
            self.statics.as_ref().unwrap_or(&self.system)
        };
        let mut change: f64 = 0.0;
        let mut sol = rhs;
        mat.solve3(&mut sol);
        for (fi, &k) in self.free.iter().enumerate() {
            for d in 0..3 {
                change = change.max((sol[fi][d] - self.x[k][d]).abs());
                self.x[k][d] = sol[fi][d];
            }
        }
        change
    }

    /// One time step.
    pub fn step(&mut self) {
        let h = self.h;
        let prev = self.x.clone();
        let y: Vec<[f64; 3]> = (0..self.x.len())
            .map(|k| {
                let mut p = self.x[k];
                if !self.fixed[k] {
                    for d in 0..3 {
                        p[d] += h * self.v[k][d];
                    }
                    p[2] -= h * h * self.gravity;
                    for d in 0..3 {
                        p[d] += h * h * self.f_ext[k][d] / self.mass[k];
                    }
                }
                p
            })
            .collect();
        self.solve(Some(&y), self.iterations, 0.0);
        for k in 0..self.x.len() {
            for d in 0..3 {
                self.v[k][d] = (1.0 - self.damping) * (self.x[k][d] - prev[k][d]) / h;
            }
        }
    }

    /// The static equilibrium of the same energy (from the current state), to `tol` m.
    pub fn solve_static(&mut self, tol: f64, max_iter: usize) -> Result<usize, String> {
        if self.statics.is_none() {
            self.statics = Some(self.assemble(false)?);
        }
        let (it, change) = self.solve(None, max_iter, tol);
        if change < tol {
            Ok(it)
        } else {
            Err(format!(
                "the static solve did not reach {tol} m in {max_iter} iterations (last change {change:.3e} m)"
            ))
        }
    }

    /// Largest downward deflection, m.
    pub fn max_sag(&self) -> f64 {
        self.x.iter().map(|p| -p[2]).fold(0.0, f64::max)
    }

    /// Elastic energy of a configuration, J.
    fn elastic(&self, x: &[[f64; 3]]) -> f64 {
        let mut e = 0.0;
        for t in &self.terms {
            let a = self.lin(t, x);
            let strain = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() - 1.0;
            let law = |l: &crate::material::Tensile| {
                if strain >= 0.0 {
                    l.loading_work(strain)
                } else {
                    0.5 * l.t_m * crate::material::ALPHA / l.eps_m * strain * strain
                }
            };
            e += t.area
                * match t.kind {
                    TermKind::Warp => law(&self.mat.tensile_warp),
                    TermKind::Weft => law(&self.mat.tensile_weft),
                    TermKind::Diagonal => 0.5 * (t.w / t.area) * strain * strain,
                };
        }
        for &(r, c, v) in &self.q {
            let (a, b) = (x[r], x[c]);
            e += 0.5 * v * (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
        }
        e
    }

    /// The objective the local–global iterations decrease: inertia (when `y` is given),
    /// gravity and elastic energy.
    fn objective(&self, x: &[[f64; 3]], y: Option<&[[f64; 3]]>) -> f64 {
        let mut e = self.elastic(x);
        match y {
            Some(y) => {
                let h2 = self.h * self.h;
                for k in 0..x.len() {
                    let d = [x[k][0] - y[k][0], x[k][1] - y[k][1], x[k][2] - y[k][2]];
                    e += 0.5 * self.mass[k] / h2 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                }
            }
            None => {
                for k in 0..x.len() {
                    e += self.mass[k] * self.gravity * x[k][2];
                    for d in 0..3 {
                        e -= self.f_ext[k][d] * x[k][d];
                    }
                }
            }
        }
        e
    }

    /// Run local–global iterations with Anderson acceleration (window 5, safeguarded: an
    /// accelerated iterate is taken only when it lowers the objective below the plain
    /// iterate's). Stops after `max_iter` iterations or when the plain step moves no node
    /// more than `tol` m.
    fn solve(&mut self, y: Option<&[[f64; 3]]>, max_iter: usize, tol: f64) -> (usize, f64) {
        const M: usize = 5;
        let nf = self.free.len();
        let flat = |x: &[[f64; 3]], free: &[usize]| -> Vec<f64> {
            let mut v = Vec::with_capacity(3 * free.len());
            for &k in free {
                v.extend_from_slice(&x[k]);
            }
            v
        };
        let mut xk = flat(&self.x, &self.free);
        let mut df: Vec<Vec<f64>> = Vec::new();
        let mut dg: Vec<Vec<f64>> = Vec::new();
        let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
        let mut change = f64::INFINITY;
        let mut it = 0;
        while it < max_iter {
            it += 1;
            self.iterate(y);
            let g = flat(&self.x, &self.free);
            let f: Vec<f64> = g.iter().zip(&xk).map(|(a, b)| a - b).collect();
            if let Some((fp, gp)) = &prev {
                df.push(f.iter().zip(fp).map(|(a, b)| a - b).collect());
                dg.push(g.iter().zip(gp).map(|(a, b)| a - b).collect());
                if df.len() > M {
                    df.remove(0);
                    dg.remove(0);
                }
            }
            let mut next = g.clone();
            if !df.is_empty() {
                // γ = argmin |f − ΔF γ| by the normal equations (small, regularised).
                let m = df.len();
                let mut a = nalgebra::DMatrix::<f64>::zeros(m, m);
                let mut b = nalgebra::DVector::<f64>::zeros(m);
                for i in 0..m {
                    for j in 0..m {
                        a[(i, j)] = df[i].iter().zip(&df[j]).map(|(p, q)| p * q).sum();
                    }
                    b[i] = df[i].iter().zip(&f).map(|(p, q)| p * q).sum();
                }
                let tr = (0..m).map(|i| a[(i, i)]).sum::<f64>().max(1e-300);
                for i in 0..m {
                    a[(i, i)] += 1e-10 * tr;
                }
                if let Some(gam) = a.lu().solve(&b) {
                    let mut acc = g.clone();
                    for i in 0..m {
                        for (v, d) in acc.iter_mut().zip(&dg[i]) {
                            *v -= gam[i] * d;
                        }
                    }
                    let mut xa = self.x.clone();
                    for (fi, &k) in self.free.iter().enumerate() {
                        xa[k] = [acc[3 * fi], acc[3 * fi + 1], acc[3 * fi + 2]];
                    }
                    if acc.iter().all(|v| v.is_finite())
                        && self.objective(&xa, y) < self.objective(&self.x, y)
                    {
                        next = acc;
                    } else {
                        df.clear();
                        dg.clear();
                    }
                }
            }
            // Converged when the plain local–global step no longer moves any node (the
            // fixed-point residual), not when the accelerated step happens to be small.
            change = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (fi, &k) in self.free.iter().enumerate() {
                self.x[k] = [next[3 * fi], next[3 * fi + 1], next[3 * fi + 2]];
            }
            prev = Some((f, g));
            xk = next;
            if change < tol {
                break;
            }
        }
        let _ = nf;
        (it, change)
    }

    /// Total energy: kinetic + gravitational + elastic, J.
    pub fn energy(&self) -> f64 {
        let mut e = self.elastic(&self.x);
        for k in 0..self.x.len() {
            let v = self.v[k];
            e += 0.5 * self.mass[k] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            e += self.mass[k] * self.gravity * (self.x[k][2] - self.rest[k][2]);
        }
        e
    }

    /// Largest node speed, m/s.
    pub fn max_speed(&self) -> f64 {
        self.v
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    }

    /// Nodes.
    pub fn nodes(&self) -> usize {
        self.x.len()
    }

    /// Triangles as node indices.
    pub fn triangles(&self) -> Vec<[usize; 3]> {
        self.terms
            .iter()
            .filter(|t| t.kind == TermKind::Warp)
            .map(|t| t.nodes)
            .collect()
    }

    /// Node index of grid point `(i, j)` (i along warp/x, j along weft/y).
    pub fn node(&self, i: usize, j: usize) -> Option<usize> {
        (i < self.n && j < self.n).then_some(j * self.n + i)
    }

    /// Set the external force on a node (N); it acts from the next step (or static solve).
    pub fn set_force(&mut self, node: usize, f: [f64; 3]) -> Result<(), String> {
        if node >= self.x.len() || f.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "force {f:?} on node {node} is invalid (nodes 0..{}, finite components)",
                self.x.len()
            ));
        }
        self.f_ext[node] = f;
        Ok(())
    }

    /// Clear every external force.
    pub fn clear_forces(&mut self) {
        self.f_ext.iter_mut().for_each(|f| *f = [0.0; 3]);
    }

    /// Hold nodes at positions (positional constraints, e.g. a pinched region), on top of
    /// the stand's clamps; refactors the system. An empty list releases them.
    pub fn set_constraints(&mut self, held: &[(usize, [f64; 3])]) -> Result<(), String> {
        let n = self.n;
        for &(k, p) in held {
            if k >= self.x.len() || p.iter().any(|v| !v.is_finite()) {
                return Err(format!("constraint of node {k} at {p:?} is invalid"));
            }
        }
        let stand = |k: usize| self.clamp.holds(n, k % n, k / n);
        let mut fixed: Vec<bool> = (0..self.x.len()).map(stand).collect();
        for &(k, p) in held {
            fixed[k] = true;
            self.x[k] = p;
            self.v[k] = [0.0; 3];
        }
        self.fixed = fixed;
        self.map = vec![-1; self.x.len()];
        self.free.clear();
        for k in 0..self.x.len() {
            if !self.fixed[k] {
                self.map[k] = self.free.len() as isize;
                self.free.push(k);
            }
        }
        self.system = self.assemble(true)?;
        self.statics = None;
        Ok(())
    }

    /// Positions and velocities of a region's nodes.
    pub fn region_state(&self, nodes: &[usize]) -> Vec<([f64; 3], [f64; 3])> {
        nodes
            .iter()
            .filter(|&&k| k < self.x.len())
            .map(|&k| (self.x[k], self.v[k]))
            .collect()
    }

    /// Linearised static stiffness of a region as seen from outside: the 3×3 matrix `K`
    /// with `ΔF = K Δu`, where a force `ΔF` spread evenly over the region's nodes moves
    /// their mean by `Δu` about the current static equilibrium (finite differences of
    /// static solves, force step `df` N). This is what the coupling to a small-scale model
    /// needs (the LSM's impedance at the boundary of the patch).
    pub fn region_stiffness(&self, nodes: &[usize], df: f64) -> Result<[[f64; 3]; 3], String> {
        if nodes.is_empty() || nodes.iter().any(|&k| k >= self.x.len() || self.fixed[k]) {
            return Err("the region must be non-empty free nodes".into());
        }
        let mean = |c: &Cloth| {
            let mut m = [0.0; 3];
            for &k in nodes {
                for d in 0..3 {
                    m[d] += c.x[k][d] / nodes.len() as f64;
                }
            }
            m
        };
        let mut base = self.clone();
        base.v.iter_mut().for_each(|v| *v = [0.0; 3]);
        base.solve_static(1e-12, 200_000)?;
        let u0 = mean(&base);
        // Compliance columns C[:, d] = Δu / ΔF_d, then K = C⁻¹.
        let mut c = nalgebra::Matrix3::<f64>::zeros();
        for d in 0..3 {
            let mut p = base.clone();
            for &k in nodes {
                let mut f = p.f_ext[k];
                f[d] += df / nodes.len() as f64;
                p.f_ext[k] = f;
            }
            p.solve_static(1e-12, 200_000)?;
            let u = mean(&p);
            for r in 0..3 {
                c[(r, d)] = (u[r] - u0[r]) / df;
            }
        }
        let k = c
            .try_inverse()
            .ok_or("the region's compliance is singular")?;
        Ok([
            [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
            [k[(1, 0)], k[(1, 1)], k[(1, 2)]],
            [k[(2, 0)], k[(2, 1)], k[(2, 2)]],
        ])
    }

    /// Bytes held by the model (positions, velocities, terms, bending matrix, factors).
    pub fn memory_bytes(&self) -> usize {
        let f = std::mem::size_of::<f64>();
        self.x.len() * 3 * f * 3
            + self.terms.len() * std::mem::size_of::<Term>()
            + self.q.len() * std::mem::size_of::<(usize, usize, f64)>()
            + self.system.bytes()
            + self.statics.as_ref().map_or(0, |s| s.bytes())
    }
}
