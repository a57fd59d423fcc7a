//! The large-scale cloth model (LSM): the whole cloth at 25 Hz.
//!
//! **Mesh.** A square of side `L` on an `N×N` grid of nodes, two triangles per cell; warp
//! along x, weft along y, in the rest plane z = 0. Lumped masses from the areal density.
//!
//! **Energies.** Per triangle of rest area `A`, with the (linear in the nodes) warp and
//! weft vectors `a = F e_u`, `b = F e_v` of the deformation gradient `F`:
//! tensile `A [W_u(|a|−1) + W_v(|b|−1)]` from the KES-F loading curves
//! ([`haptex_fabric::material::Tensile`]); shear by the two diagonal vectors
//! `d± = F (e_u ± e_v)/√2`, springs of stiffness `2G`, `A G (ε₊² + ε₋²)` (which is
//! `A G γ²/2` for a small shear angle γ, `ε± = ±γ/2`); bending by the quadratic bending
//! model (Bergou et al. 2006), an energy `½ xᵀ Q x` with a constant matrix `Q` built from
//! cotangent weights of each edge's two triangles; gravity. The hinges are weighted by the
//! direction of their rest edge (across edges along y: warp; along x: weft; diagonals: the
//! mean of the two), the two weights solved so that a cylinder of curvature κ along warp
//! stores `B_warp κ²/2` per area and one along weft `B_weft κ²/2`.
//!
//! **Integrator: implicit Euler, solved by L-BFGS on the projective-dynamics matrix.** Each
//! step minimises `Φ(x) = ‖x − y‖²_M/(2h²) + E(x)`, `y = xₙ + h vₙ + h² (g + f/m)`.
//! Projective dynamics (Bouaziz et al. 2014) writes every term as a weighted distance to a
//! projection, `w/2 |A x − p|²`, which makes `H₀ = M/h² + Σ w AᵀA` constant: factored once
//! (faer's sparse Cholesky, free nodes in nested-dissection order) and reused by every step.
//! The bending matrix `Q` is left out of `H₀`: on a wave of number k it adds `B k²` against
//! the tensile `k_t` that `H₀` counts in every direction (4 % of it for royal-target at the
//! shortest wave of a 128² mesh, 180 against 4 100 N/m, and far less on longer waves), while
//! its stencil, which couples nodes two lines apart, would triple the factor (128²: 1 798 554
//! against 526 823 entries; the accuracy per iteration count is the same to three digits).
//! Its local–global iteration `x ← H₀⁻¹ b(x)` is a gradient step preconditioned by `H₀`;
//! plain, it converges very slowly for a sagging cloth, because `H₀` counts the full tensile
//! stiffness in every direction while across the cloth the true stiffness is only the small
//! membrane tension. We therefore use `H₀` as the initial Hessian of L-BFGS (Liu, Bouaziz &
//! Kavan 2017): the first iteration is the projective-dynamics step, and the curvature pairs
//! correct `H₀` where it is wrong. The pairs are kept from step to step (differences of `∇Φ`
//! do not see `y`), an Armijo line search on `Φ` guards every step, and the iteration count
//! per step is fixed (a real-time step has a fixed budget). Why not the alternatives:
//! explicit integration cannot take 40 ms steps for fabrics (in-plane wave speed ~100 m/s);
//! Newton needs a new factorisation per iteration; XPBD and plain projective dynamics
//! converge too slowly on stiff, nearly inextensible fabrics. The tensile work is tabulated
//! (a cubic Hermite in `(ε/ε_m)^{1/4}`) so no `powf` runs per term.
//!
//! **Tensile unloading (RT).** Each tensile term keeps the largest strain it has reached,
//! `ε_r`, updated after every step ([`Cloth::commit_history`] for static protocols). Below
//! `ε_r` it follows the unloading branch `T_r (ε/ε_r)^m`, `m = (n+1)/RT − 1`, with its
//! potential offset by the dissipated work so the potential is continuous. Within one step
//! the history is frozen, so each step is still the minimisation of a fixed potential.
//!
//! **Shear and bending hysteresis (2HG, 2HG5, 2HB).** Jenkins elements (a spring `k_h` in
//! series with a slider of threshold `h`, [`haptex_fabric::material`]) on each triangle's shear angle
//! `γ = |d₊| − |d₋|` and on each hinge's vector `v`. Within a step the slider's slip is
//! implicit and its previous value frozen, which makes the element's contribution the
//! incremental potential `min_{s'} ½ k_h (u − s')² + h|s'|` of its elongation `u` past the
//! frozen slip: `½ k_h u²` while it sticks, `h|u| − h²/(2k_h)` once it slips. It is convex
//! and C¹, so each step stays the minimisation of a fixed potential (and implicit Euler stays
//! dissipative); after the step the slips follow the return map. The shear threshold `h(|γ|)`
//! (2HG/2 at 0.5° to 2HG5/2 at 5°) is frozen per step at the step's start. A hinge's element
//! acts on `|v − s|` with the stick ratio `ρ = k_h/B` and a threshold `r` calibrated like the
//! hinges (a cylinder along warp or weft bent past the stick range carries that direction's
//! 2HB/2 more moment); its slip vector is projected on the hinge's normal after each step, so
//! it turns with the cloth. `H₀` leaves the stick stiffness out: counting it (`2k_h` on the
//! diagonals, `1 + ρ` on the hinges) converged more slowly, because in motion most elements
//! slip (64², one step after five: 2.3 against 1.8 µm from the converged step after 6
//! iterations).
//!
//! **Damping.** The fabric's own is its hysteresis (above) and implicit Euler's numerical
//! dissipation; the air's is a mass-proportional term `α M v` ([`Cloth::set_damping`],
//! default 0), implicit like the rest: `α m |x − xₙ|²/(2h)` per node in `Φ`, and
//! `α M/h` in `H₀`.
//!
//! The static equilibrium of the same energy is solved by the same L-BFGS without the
//! inertia term, to a tight tolerance.
//!
//! **Interface for the small-scale models**: external forces on nodes, positional
//! constraints (refactoring the system), the state of a region, and a region's linearised
//! static stiffness `ΔF = K Δu` by finite differences of static solves.

// Loops over the three coordinates index several arrays at once; ranges read clearest.
#![allow(clippy::needless_range_loop)]

use haptex_fabric::material::Material;
use serde::Serialize;
use thiserror::Error;

/// What can go wrong building, changing or solving the cloth. Every message names the
/// value and what it is.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LsmError {
    /// The grid size is out of range.
    #[error("grid {n} is invalid: between 3 and 512 nodes per side")]
    Grid {
        /// Nodes per side asked for.
        n: usize,
    },
    /// The side is out of range.
    #[error("side {side} m is invalid: finite, > 0 and at most 10 m")]
    Side {
        /// Side asked for, m.
        side: f64,
    },
    /// The time step is out of range.
    #[error("step {h} s is invalid: finite, > 0 and at most 1 s")]
    Step {
        /// Step asked for, s.
        h: f64,
    },
    /// The damping is out of range.
    #[error("damping {alpha} 1/s is invalid: finite, between 0 and 1000")]
    Damping {
        /// α asked for, 1/s.
        alpha: f64,
    },
    /// Gravity is out of range.
    #[error("gravity {g} m/s² is invalid: finite, at most 1000")]
    Gravity {
        /// Gravity asked for, m/s².
        g: f64,
    },
    /// faer's symbolic factorisation failed.
    #[error("the symbolic factorisation failed: {detail}")]
    Symbolic {
        /// faer's error, as faer formats it for debugging.
        detail: String,
    },
    /// The numeric Cholesky factorisation failed.
    #[error("the system matrix is not positive definite (is the cloth held at all?)")]
    NotPositiveDefinite,
    /// A static solve stopped before its tolerance.
    #[error(
        "the static solve did not reach {tol} m in {max_iter} iterations (last change {change:.3e} m)"
    )]
    StaticNotConverged {
        /// Tolerance asked for, m.
        tol: f64,
        /// Iteration budget.
        max_iter: usize,
        /// Largest node motion of the last iteration, m.
        change: f64,
    },
    /// An external force on a node that does not exist, or with a non-finite component.
    #[error("force {force:?} on node {node} is invalid (nodes 0..{nodes}, finite components)")]
    Force {
        /// The node.
        node: usize,
        /// The force, N.
        force: [f64; 3],
        /// Nodes of the cloth.
        nodes: usize,
    },
    /// A constraint on a node that does not exist, or at a non-finite position.
    #[error("constraint of node {node} at {position:?} is invalid")]
    Constraint {
        /// The node.
        node: usize,
        /// The position, m.
        position: [f64; 3],
    },
    /// A held node moved to a node that does not exist, or to a non-finite position.
    #[error("held node {node} at {position:?} is invalid")]
    Held {
        /// The node.
        node: usize,
        /// The position, m.
        position: [f64; 3],
    },
    /// A node moved as held is not held.
    #[error("node {node} is not held; hold it with set_constraints first")]
    NotHeld {
        /// The node.
        node: usize,
    },
    /// A region for the stiffness is empty or holds a fixed or missing node.
    #[error("the region must be non-empty free nodes")]
    Region,
    /// The region's compliance cannot be inverted.
    #[error("the region's compliance is singular")]
    SingularCompliance,
}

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

/// Sentinel for a fixed node in a term's free-index list.
const FIXED: u32 = u32::MAX;

/// The constant system matrix, factored once by faer's sparse Cholesky. The free nodes are
/// numbered in a nested-dissection order of the grid (see [`nested_dissection`]), so the
/// factor is computed without a further fill-reducing permutation; solves run on one core
/// with a preallocated workspace (no allocation per solve).
struct Factor {
    n: usize,
    symbolic: faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl std::fmt::Debug for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Factor {{ n: {}, nnz(L): {} }}",
            self.n,
            self.values.len()
        )
    }
}

impl Factor {
    /// Factor the symmetric matrix given by its upper triangle in compressed columns (rows
    /// sorted within each column; faer reads the upper side as-is when no ordering is
    /// asked of it).
    fn new(
        n: usize,
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
        values: Vec<f64>,
    ) -> Result<Factor, LsmError> {
        use faer::sparse::linalg::cholesky::{
            CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky,
        };
        let pattern = faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let m = faer::sparse::SparseColMat::new(pattern, values);
        let symbolic = factorize_symbolic_cholesky(
            m.symbolic(),
            faer::Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| LsmError::Symbolic {
            detail: format!("{e:?}"),
        })?;
        let mut values = vec![0.0; symbolic.len_val()];
        let mut mem = faer::dyn_stack::MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(faer::Par::Seq, Default::default()),
        );
        symbolic
            .factorize_numeric_llt(
                &mut values,
                m.as_ref(),
                faer::Side::Upper,
                Default::default(),
                faer::Par::Seq,
                faer::dyn_stack::MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|_| LsmError::NotPositiveDefinite)?;
        Ok(Factor {
            n,
            symbolic,
            values,
        })
    }

    /// Workspace a three-column solve needs.
    fn scratch(&self) -> faer::dyn_stack::StackReq {
        self.symbolic
            .solve_in_place_scratch::<f64>(3, faer::Par::Seq)
    }

    /// Solve in place for the three coordinates, `x` interleaved (`[x₀ y₀ z₀ x₁ …]`).
    fn solve3(&self, x: &mut [f64], mem: &mut faer::dyn_stack::MemBuffer) {
        use faer::sparse::linalg::cholesky::LltRef;
        let rhs = faer::MatMut::from_row_major_slice_mut(x, self.n, 3);
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            faer::Conj::No,
            rhs,
            faer::Par::Seq,
            faer::dyn_stack::MemStack::new(mem),
        );
    }

    /// Bytes of the factor: its values and (an upper bound of) its row indices.
    fn bytes(&self) -> usize {
        self.values.len() * (std::mem::size_of::<f64>() + std::mem::size_of::<usize>())
            + self.n * 4 * std::mem::size_of::<usize>()
    }
}

/// Free nodes of an `n×n` grid in nested-dissection order: split the box across its longer
/// side by a separator one grid line wide (`H₀`'s stencil, the triangles', couples only nodes
/// of adjacent lines), order each half recursively, then the separator. For a 2-D grid this
/// keeps the Cholesky fill at O(N log N) (George 1973), well below minimum-degree orderings.
fn nested_dissection(n: usize, fixed: &[bool]) -> Vec<usize> {
    fn rec(n: usize, fixed: &[bool], i: (usize, usize), j: (usize, usize), out: &mut Vec<usize>) {
        let (wi, wj) = (i.1 - i.0, j.1 - j.0);
        let push = |out: &mut Vec<usize>, i: (usize, usize), j: (usize, usize)| {
            for jj in j.0..j.1 {
                for ii in i.0..i.1 {
                    let k = jj * n + ii;
                    if !fixed[k] {
                        out.push(k);
                    }
                }
            }
        };
        if wi * wj <= 48 || wi.max(wj) < 6 {
            push(out, i, j);
            return;
        }
        if wi >= wj {
            let m = i.0 + wi / 2;
            rec(n, fixed, (i.0, m), j, out);
            rec(n, fixed, (m + 1, i.1), j, out);
            push(out, (m, m + 1), j);
        } else {
            let m = j.0 + wj / 2;
            rec(n, fixed, i, (j.0, m), out);
            rec(n, fixed, i, (m + 1, j.1), out);
            push(out, i, (m, m + 1));
        }
    }
    let mut out = Vec::with_capacity(n * n);
    rec(n, fixed, (0, n), (0, n), &mut out);
    out
}

/// Solver iterations per step by default: at 64² the one-step and trajectory errors
/// against steps solved to convergence change little beyond it (`haptex cloth --bench`),
/// and it keeps a 128² step within the 40 ms of the LSM's period on one core.
pub const DEFAULT_ITERATIONS: usize = 6;

/// L-BFGS memory (curvature pairs kept).
const AA: usize = 5;

/// Preallocated buffers of the solver: nothing is allocated per step. Vectors over the free
/// nodes are interleaved, `[x₀ y₀ z₀ x₁ …]`.
struct Work {
    /// Gradient of the objective at `cur`, and at the previous iterate.
    grad: Vec<f64>,
    grad_old: Vec<f64>,
    /// Current and previous iterate.
    cur: Vec<f64>,
    x_old: Vec<f64>,
    /// Search direction (negated).
    dir: Vec<f64>,
    /// Curvature pairs (ring of `AA`), single precision.
    s: Vec<Vec<f32>>,
    y_hist: Vec<Vec<f32>>,
    /// Ring position, pairs in use, `1/sᵀy`, and whether the pairs are of a dynamic solve.
    head: usize,
    count: usize,
    rho: [f64; AA],
    lbfgs_dynamic: bool,
    /// Rounding floor of the last objective evaluated.
    floor: f64,
    /// The objective at the end of the last solve, the positions it was evaluated at, and
    /// whether that solve was dynamic; `start_ready` when `step` has carried the objective
    /// and `grad` over to the new inertia target.
    e_last: f64,
    x_eval: Vec<[f64; 3]>,
    eval_dynamic: bool,
    start_ready: bool,
    /// Inertia target and the previous positions (full node arrays).
    y: Vec<[f64; 3]>,
    prev: Vec<[f64; 3]>,
    mem: faer::dyn_stack::MemBuffer,
    req: faer::dyn_stack::StackReq,
}

impl Work {
    fn new(nodes: usize, nf: usize, req: faer::dyn_stack::StackReq) -> Work {
        let v = || vec![0.0; 3 * nf];
        Work {
            grad: v(),
            grad_old: v(),
            cur: v(),
            x_old: v(),
            dir: v(),
            s: (0..AA).map(|_| vec![0.0; 3 * nf]).collect(),
            y_hist: (0..AA).map(|_| vec![0.0; 3 * nf]).collect(),
            head: 0,
            count: 0,
            rho: [0.0; AA],
            lbfgs_dynamic: false,
            floor: 0.0,
            e_last: 0.0,
            x_eval: vec![[f64::NAN; 3]; nodes],
            eval_dynamic: false,
            start_ready: false,
            y: vec![[0.0; 3]; nodes],
            prev: vec![[0.0; 3]; nodes],
            mem: faer::dyn_stack::MemBuffer::new(req),
            req,
        }
    }
    fn bytes(&self) -> usize {
        let f = std::mem::size_of::<f64>();
        5 * self.grad.len() * f
            + 2 * AA * self.grad.len() * std::mem::size_of::<f32>()
            + 3 * self.y.len() * 3 * f
            + self.req.unaligned_bytes_required()
    }
}

impl Clone for Work {
    /// A copy with the same L-BFGS memory (a cloned cloth steps exactly as the original).
    fn clone(&self) -> Work {
        Work {
            grad: self.grad.clone(),
            grad_old: self.grad_old.clone(),
            cur: self.cur.clone(),
            x_old: self.x_old.clone(),
            dir: self.dir.clone(),
            s: self.s.clone(),
            y_hist: self.y_hist.clone(),
            head: self.head,
            count: self.count,
            rho: self.rho,
            lbfgs_dynamic: self.lbfgs_dynamic,
            floor: self.floor,
            e_last: self.e_last,
            x_eval: self.x_eval.clone(),
            eval_dynamic: self.eval_dynamic,
            start_ready: self.start_ready,
            y: self.y.clone(),
            prev: self.prev.clone(),
            mem: faer::dyn_stack::MemBuffer::new(self.req),
            req: self.req,
        }
    }
}

impl std::fmt::Debug for Work {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Work {{ free: {} }}", self.grad.len() / 3)
    }
}

/// The four linear terms of one triangle shape: warp `a = F e_u`, weft `b = F e_v` and the
/// two diagonals `d± = F (e_u ± e_v)/√2`, each `Σ c_k x_k` over the triangle's nodes, with
/// their weights `w` (system stiffness × rest area) and the rest area. On the regular grid
/// there are two shapes (the two triangles of a cell), so the per-triangle data is only the
/// node indices.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Shape {
    coef: [[f64; 3]; 4],
    w: [f64; 4],
    area: f64,
}

/// A triangle: its nodes, their free indices ([`FIXED`] for a held node) and its shape.
#[derive(Clone, Copy, Debug)]
struct Tri {
    nodes: [u32; 3],
    free: [u32; 3],
    shape: u32,
}

/// One bending hinge of the quadratic model: energy `½ |Σ c_k x_k|²` over the edge's two
/// nodes and the two opposite ones; the coefficients (which carry the stiffness) are in a
/// table shared by hinges of the same shape.
#[derive(Clone, Copy, Debug)]
struct Hinge {
    nodes: [u32; 4],
    /// Free indices of the nodes ([`FIXED`] for a held node).
    free: [u32; 4],
    shape: u32,
}

/// Index of `v` in `table` (appending it when new), matching within a relative 1e-9: the
/// grid's repeated shapes differ only by rounding.
fn intern<const K: usize>(table: &mut Vec<[f64; K]>, v: [f64; K]) -> u32 {
    let scale = v.iter().fold(0.0f64, |m, c| m.max(c.abs())).max(1e-300);
    if let Some(i) = table
        .iter()
        .position(|t| t.iter().zip(&v).all(|(a, b)| (a - b).abs() <= 1e-9 * scale))
    {
        return i as u32;
    }
    table.push(v);
    (table.len() - 1) as u32
}

/// Cells of the tensile law's table, in `u = (ε/ε_m)^{1/4}` from 0 to `U_MAX^{1/4}`.
const LAW_CELLS: usize = 1024;
/// Largest tabulated strain, in units of EMT.
const U_MAX: f64 = 1.5;

/// `xᵖ` and its integral `x^{p+1}/(p+1)` on `(0, x_max)`, tabulated as a piecewise cubic
/// Hermite of the integral in `u = x^{1/4}` (where it goes as `u^{4p+4}`: the cells crowd
/// towards small `x`, where the relative accuracy matters); `xᵖ` is the table's exact
/// derivative, so the two stay consistent and continuously differentiable, which the line
/// search relies on. Shared by the loading and the unloading branches.
#[derive(Clone, Debug)]
struct PowerTable {
    inv_du: f64,
    /// Per cell, the cubic's coefficients in the local coordinate `t ∈ [0, 1)`.
    cells: Vec<[f64; 4]>,
}

impl PowerTable {
    fn new(p: f64, x_max: f64) -> PowerTable {
        let du = x_max.sqrt().sqrt() / LAW_CELLS as f64;
        // The integral I(u) = u^{4p+4}/(p+1) and dI/du · du at the knots.
        let knot = |u: f64| {
            (
                u.powf(4.0 * p + 4.0) / (p + 1.0),
                4.0 * u.powf(4.0 * p + 3.0) * du,
            )
        };
        let cells = (0..LAW_CELLS)
            .map(|c| {
                let (w0, s0) = knot(c as f64 * du);
                let (w1, s1) = knot((c + 1) as f64 * du);
                [
                    w0,
                    s0,
                    3.0 * (w1 - w0) - 2.0 * s0 - s1,
                    2.0 * (w0 - w1) + s0 + s1,
                ]
            })
            .collect();
        PowerTable {
            inv_du: 1.0 / du,
            cells,
        }
    }

    /// `(xᵖ, x^{p+1}/(p+1))` for `x` in the table's range.
    #[inline(always)]
    fn eval(&self, x: f64) -> (f64, f64) {
        let u = x.sqrt().sqrt();
        let s = u * self.inv_du;
        let c = (s as usize).min(LAW_CELLS - 1);
        let t = s - c as f64;
        let k = &self.cells[c];
        let integral = k[0] + t * (k[1] + t * (k[2] + t * k[3]));
        let di_dt = k[1] + t * (2.0 * k[2] + t * 3.0 * k[3]);
        // dI/dx = (dI/dt)(dt/du)(du/dx), du/dx = 1/(4u³).
        (di_dt * self.inv_du / (4.0 * u * u * u), integral)
    }

    fn bytes(&self) -> usize {
        self.cells.len() * std::mem::size_of::<[f64; 4]>()
    }
}

/// The loading law of a tensile direction, `T = T_m [(1−α) rⁿ + α r]`, `r = ε/ε_m`, and its
/// work `W = ε_m ∫₀ʳ T dr`, as in [`haptex_fabric::material::Tensile`]. The local step evaluates
/// it for every tensile term on every iteration, so the power part comes from a
/// [`PowerTable`] (no `powf` per term); the linear part is exact. Compression (the small
/// linear part) and strains beyond 1.5 EMT use the formula.
#[derive(Clone, Debug)]
struct Law {
    inv_eps: f64,
    eps: f64,
    n: f64,
    /// `T_m (1 − α)`, `T_m α`.
    a: f64,
    b: f64,
    power: PowerTable,
}

impl Law {
    fn new(t: &haptex_fabric::material::Tensile) -> Law {
        Law {
            inv_eps: 1.0 / t.eps_m,
            eps: t.eps_m,
            n: t.n,
            a: t.t_m * (1.0 - haptex_fabric::material::ALPHA),
            b: t.t_m * haptex_fabric::material::ALPHA,
            power: PowerTable::new(t.n, U_MAX),
        }
    }

    /// Tension and work per area at strain `e`, from the formula.
    fn exact(&self, e: f64) -> (f64, f64) {
        let r = e * self.inv_eps;
        if r <= 0.0 {
            return (self.b * r, 0.5 * self.b * self.eps * r * r);
        }
        let rn = r.powf(self.n);
        (
            self.a * rn + self.b * r,
            self.eps * (self.a * rn * r / (self.n + 1.0) + 0.5 * self.b * r * r),
        )
    }

    /// Tension and work per area at strain `e`.
    #[inline(always)]
    fn eval(&self, e: f64) -> (f64, f64) {
        let r = e * self.inv_eps;
        if !(r > 0.0 && r < U_MAX) {
            return self.exact(e);
        }
        let (rn, rn1) = self.power.eval(r);
        (
            self.a * rn + self.b * r,
            self.eps * (self.a * rn1 + 0.5 * self.b * r * r),
        )
    }
}

/// The unloading branch of a tensile direction, normalised: from the largest strain
/// reached `ε_r` (tension `T_r`), `T_U = T_r xᵐ` with `x = ε/ε_r`, whose work below `ε_r` is
/// `T_r ε_r x^{m+1}/(m+1)`. `m = (n+1)/RT − 1` makes the recovered work RT of the loading
/// work for the power part of the law; [`haptex_fabric::material::Tensile::tension`] also counts
/// the 2 % linear share in `m`, which moves it by about 1 %. One [`PowerTable`] per
/// direction, shared by every term.
#[derive(Clone, Debug)]
struct Unload {
    m: f64,
    power: PowerTable,
}

impl Unload {
    fn new(t: &haptex_fabric::material::Tensile) -> Unload {
        let m = ((t.n + 1.0) / t.rt.max(1e-3) - 1.0).max(0.0);
        Unload {
            m,
            power: PowerTable::new(m, 1.0),
        }
    }

    /// `(xᵐ, x^{m+1}/(m+1))` for `x ∈ (0, 1)`.
    #[inline(always)]
    fn eval(&self, x: f64) -> (f64, f64) {
        self.power.eval(x)
    }
}

/// Loading history of one tensile term: the largest strain reached, the tension and the
/// work of loading there (zero: never loaded).
#[derive(Clone, Copy, Debug, Default)]
struct History {
    e_r: f64,
    t_r: f64,
    w_r: f64,
}

impl History {
    /// Work of loading dissipated on unloading to zero: the potential at zero strain.
    #[inline(always)]
    fn dissipated(&self, un: &Unload) -> f64 {
        self.w_r - self.t_r * self.e_r / (un.m + 1.0)
    }
}

/// Tension and potential per area of a tensile term at strain `e` with its history: the
/// loading law above `ε_r`, the unloading branch below it (and the small linear part in
/// compression), offset so the potential is continuous.
#[inline(always)]
fn tensile_eval(law: &Law, un: &Unload, h: &History, e: f64) -> (f64, f64) {
    if h.e_r <= 0.0 || e >= h.e_r {
        return law.eval(e);
    }
    let d = h.dissipated(un);
    if e <= 0.0 {
        let (t, w) = law.exact(e);
        return (t, d + w);
    }
    let (g, gi) = un.eval(e / h.e_r);
    (h.t_r * g, d + h.t_r * h.e_r * gi)
}

/// Slip state of a triangle's shear Jenkins element: the slider's slip `s` (in shear
/// angle) and the threshold `f` frozen for the current step (the material's `h(|γ|)` at
/// the step's start).
#[derive(Clone, Copy, Debug, Default)]
struct Slip {
    s: f64,
    f: f64,
}

/// Force and incremental potential of a Jenkins element (spring `k` in series with a
/// slider of threshold `f`) at elongation `u` past its frozen slip: `½ k u²` while it
/// sticks (`k|u| ≤ f`), `f|u| − f²/(2k)` once it slips. This is the potential
/// `min_{s'} ½ k (u − s')² + f |s'|` of implicit (backward-Euler) slip over the step, so a
/// step with frozen slips is still the minimisation of a convex, C¹ potential and the
/// force is exactly the element's return-mapped force.
#[inline(always)]
fn jenkins(u: f64, k: f64, f: f64) -> (f64, f64) {
    let t = k * u;
    if t.abs() <= f {
        (t, 0.5 * t * u)
    } else {
        (f.copysign(u), f * u.abs() - 0.5 * f * f / k)
    }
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
    tris: Vec<Tri>,
    shapes: Vec<Shape>,
    hinges: Vec<Hinge>,
    hinge_shapes: Vec<[f64; 4]>,
    laws: [Law; 2],
    unload: [Unload; 2],
    /// Tensile history per triangle, warp and weft (used when `hysteresis` is on).
    hist: Vec<[History; 2]>,
    /// Shear Jenkins element per triangle (2HG, 2HG5).
    slips: Vec<Slip>,
    shear: haptex_fabric::material::Shear,
    /// Stick stiffness `k_h` of the shear elements, N/m per radian.
    k_shear: f64,
    /// Bending Jenkins element per hinge (2HB): the slip vector in the hinge's `v` space,
    /// kept along the hinge's normal.
    bend_slip: Vec<[f64; 3]>,
    /// Per hinge shape, the threshold `r` of `|v − s|`.
    hinge_limits: Vec<f64>,
    /// Stick stiffness of the bending elements over the hinges' own, `ρ = k_h/B̄`.
    bend_ratio: f64,
    /// Hysteresis (RT, 2HG/2HG5, 2HB) in the dynamics.
    hysteresis: bool,
    clamp: Clamp,
    h: f64,
    gravity: f64,
    /// Mass-proportional (Rayleigh) damping α, 1/s: the drag of the air on the cloth.
    alpha: f64,
    /// Free-node numbering (−1 for fixed nodes, nested-dissection order) and its inverse.
    map: Vec<isize>,
    free: Vec<usize>,
    system: std::sync::Arc<Factor>,
    statics: Option<std::sync::Arc<Factor>>,
    work: Work,
    /// Solver iterations per step (default [`DEFAULT_ITERATIONS`]).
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

/// The directional derivative `−∇Φ·r` and the largest entry of `r`, in one pass.
fn slope_and_max(grad: &[f64], dir: &[f64]) -> (f64, f64) {
    let (mut gd, mut mx) = (0.0f64, 0.0f64);
    for (g, d) in grad.iter().zip(dir) {
        gd += g * d;
        mx = mx.max(d.abs());
    }
    (-gd, mx)
}

#[inline]
fn dot32(a: &[f32], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| *p as f64 * q).sum()
}

impl Cloth {
    /// A flat cloth of `n×n` nodes, side `side` m, step `h` s.
    pub fn new(
        mat: &Material,
        n: usize,
        side: f64,
        clamp: Clamp,
        h: f64,
    ) -> Result<Cloth, LsmError> {
        if !(3..=512).contains(&n) {
            return Err(LsmError::Grid { n });
        }
        if !(side.is_finite() && side > 0.0 && side <= 10.0) {
            return Err(LsmError::Side { side });
        }
        if !(h.is_finite() && h > 0.0 && h <= 1.0) {
            return Err(LsmError::Step { h });
        }
        let dx = side / (n - 1) as f64;
        let id = |i: usize, j: usize| j * n + i;
        let mut rest = vec![[0.0; 3]; n * n];
        for j in 0..n {
            for i in 0..n {
                rest[id(i, j)] = [i as f64 * dx, j as f64 * dx, 0.0];
            }
        }
        let mut corners = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                corners.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
                corners.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let mut mass = vec![0.0; n * n];
        let tw = &mat.tensile_warp;
        let tf = &mat.tensile_weft;
        // System stiffness of the tensile terms: the loading tangent at 1 % strain or at
        // EMT/10, whichever is larger (the settling strains lie far below EMT).
        let k_of = |t: &haptex_fabric::material::Tensile| {
            let e = (0.01f64).max(t.eps_m / 10.0).min(t.eps_m);
            let d = 1e-6 * t.eps_m;
            ((t.loading(e + d) - t.loading(e - d)) / (2.0 * d))
                .max(t.t_m * haptex_fabric::material::ALPHA / t.eps_m)
        };
        let (kw, kf) = (k_of(tw), k_of(tf));
        let kd = 2.0 * mat.shear.g;
        let mut shape_keys: Vec<[f64; 13]> = Vec::new();
        let mut tris = Vec::with_capacity(corners.len());
        for t in &corners {
            let p = [
                [rest[t[0]][0], rest[t[0]][1]],
                [rest[t[1]][0], rest[t[1]][1]],
                [rest[t[2]][0], rest[t[2]][1]],
            ];
            let (cu, cv, area) = tri_coefs(p);
            for &k in t {
                mass[k] += mat.density * area / 3.0;
            }
            let mut key = [0.0; 13];
            key[..3].copy_from_slice(&cu);
            key[3..6].copy_from_slice(&cv);
            key[12] = area;
            let s = std::f64::consts::FRAC_1_SQRT_2;
            for k in 0..3 {
                key[6 + k] = s * (cu[k] + cv[k]);
                key[9 + k] = s * (cu[k] - cv[k]);
            }
            // Coefficients scale as 1/dx and the area as dx²: intern on dimensionless keys.
            let mut unit = key;
            unit[..12].iter_mut().for_each(|c| *c *= dx);
            unit[12] /= dx * dx;
            let shape = intern(&mut shape_keys, unit);
            tris.push(Tri {
                nodes: t.map(|k| k as u32),
                free: [FIXED; 3],
                shape,
            });
        }
        let shapes: Vec<Shape> = shape_keys
            .iter()
            .map(|u| {
                let c = |k: usize| [u[k] / dx, u[k + 1] / dx, u[k + 2] / dx];
                let area = u[12] * dx * dx;
                Shape {
                    coef: [c(0), c(3), c(6), c(9)],
                    w: [area * kw, area * kf, area * kd, area * kd],
                    area,
                }
            })
            .collect();
        // Bending: quadratic model over interior edges.
        let mut edges: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
        for t in &corners {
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
            for hg in &hinges {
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
            for hg in &hinges {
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
        let n_hinges = hinges.len();
        let fixed: Vec<bool> = (0..n * n).map(|k| clamp.holds(n, k % n, k / n)).collect();
        let mut cloth = Cloth {
            n,
            side,
            x: rest.clone(),
            v: vec![[0.0; 3]; n * n],
            mass,
            fixed,
            rest,
            tris,
            shapes,
            hinges,
            hinge_shapes,
            laws: [Law::new(tw), Law::new(tf)],
            unload: [Unload::new(tw), Unload::new(tf)],
            hist: vec![[History::default(); 2]; corners.len()],
            slips: vec![
                Slip {
                    s: 0.0,
                    f: mat.shear.threshold(0.0),
                };
                corners.len()
            ],
            shear: mat.shear,
            k_shear: mat.shear.k_h,
            bend_slip: vec![[0.0; 3]; n_hinges],
            hinge_limits,
            bend_ratio,
            hysteresis: true,
            clamp,
            h,
            gravity: 9.80665,
            alpha: 0.0,
            map: Vec::new(),
            free: Vec::new(),
            system: std::sync::Arc::new(Factor::new(0, vec![0], Vec::new(), Vec::new())?),
            statics: None,
            work: Work::new(0, 0, faer::dyn_stack::StackReq::EMPTY),
            iterations: DEFAULT_ITERATIONS,
            f_ext: vec![[0.0; 3]; n * n],
        };
        cloth.renumber()?;
        Ok(cloth)
    }

    /// Number the free nodes (nested dissection), point the triangles at them, factor the
    /// dynamic system and size the workspace.
    fn renumber(&mut self) -> Result<(), LsmError> {
        self.number(nested_dissection(self.n, &self.fixed));
        self.system = std::sync::Arc::new(self.assemble(true)?);
        self.statics = None;
        self.work = Work::new(self.x.len(), self.free.len(), self.system.scratch());
        Ok(())
    }

    /// Number the free nodes in the order `free` and point the triangles and hinges at
    /// their free indices.
    fn number(&mut self, free: Vec<usize>) {
        self.free = free;
        self.map = vec![-1; self.x.len()];
        for (fi, &k) in self.free.iter().enumerate() {
            self.map[k] = fi as isize;
        }
        let map = &self.map;
        let f = |k: u32| {
            let m = map[k as usize];
            if m < 0 { FIXED } else { m as u32 }
        };
        for t in &mut self.tris {
            t.free = t.nodes.map(f);
        }
        for hg in &mut self.hinges {
            hg.free = hg.nodes.map(f);
        }
    }

    /// Assemble `H₀` (without the inertia term for a static solve) directly in compressed
    /// columns, upper triangle, and factor it. The pattern comes from the triangles, so no
    /// triplet list of all contributions is ever held.
    fn assemble(&self, inertia: bool) -> Result<Factor, LsmError> {
        let nf = self.free.len();
        // Each contribution is visited twice: once for the pattern, once for the values.
        let visit = |f: &mut dyn FnMut(u32, u32, f64)| {
            for t in &self.tris {
                let sh = &self.shapes[t.shape as usize];
                for term in 0..4 {
                    for r in 0..3 {
                        for c in 0..3 {
                            f(
                                t.free[r],
                                t.free[c],
                                sh.w[term] * sh.coef[term][r] * sh.coef[term][c],
                            );
                        }
                    }
                }
            }
        };
        let mut cols: Vec<Vec<u32>> = (0..nf as u32).map(|j| vec![j]).collect();
        visit(&mut |a, b, _| {
            if a != FIXED && b != FIXED && a < b {
                cols[b as usize].push(a);
            }
        });
        let mut col_ptr = Vec::with_capacity(nf + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        for c in &mut cols {
            c.sort_unstable();
            c.dedup();
            row_idx.extend(c.iter().map(|&r| r as usize));
            col_ptr.push(row_idx.len());
            *c = Vec::new();
        }
        drop(cols);
        let mut values = vec![0.0; row_idx.len()];
        let mut add = |a: u32, b: u32, v: f64| {
            if a != FIXED && b != FIXED && a <= b {
                let (lo, hi) = (col_ptr[b as usize], col_ptr[b as usize + 1]);
                if let Ok(p) = row_idx[lo..hi].binary_search(&(a as usize)) {
                    values[lo + p] += v;
                }
            }
        };
        if inertia {
            for (fi, &k) in self.free.iter().enumerate() {
                let m = self.mass[k];
                add(
                    fi as u32,
                    fi as u32,
                    m / (self.h * self.h) + self.alpha * m / self.h,
                );
            }
        }
        visit(&mut add);
        Factor::new(nf, col_ptr, row_idx, values)
    }

    /// The objective `Φ(x)` at the current positions and its gradient over the free nodes
    /// (into `work.grad`): elastic energy plus inertia `‖x − y‖²_M/(2h²)` when dynamic, or
    /// plus the potential of gravity and the loads when static. The tensile and diagonal
    /// terms contribute `A_tᵀ (area · T(|a|)/|a|) a`, which is `w A_tᵀ (a − p)` with the
    /// projective-dynamics projection `p`; the hinges `Σ c c_kᵀ x`.
    fn local(&mut self, dynamic: bool) -> f64 {
        let x = &self.x;
        let w = &mut self.work;
        let grad = &mut w.grad;
        let mut e = 0.0;
        // Magnitude of the signed (potential) part, for the rounding floor of `Φ`.
        let mut potential = 0.0;
        // Σ area·|T|: a term's strain |a| − 1 carries an absolute rounding error of about
        // ε, so its energy one of about area·|T|·ε.
        let mut tension_area = 0.0;
        let h2 = self.h * self.h;
        for (fi, &k) in self.free.iter().enumerate() {
            let p = x[k];
            let o = 3 * fi;
            if dynamic {
                // Inertia, and the mass-proportional damping α M (x − xₙ)/h.
                let (q, c) = (w.y[k], self.mass[k] / h2);
                let (s, cd) = (w.prev[k], self.alpha * self.mass[k] / self.h);
                let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                let dd = [p[0] - s[0], p[1] - s[1], p[2] - s[2]];
                grad[o..o + 3].copy_from_slice(&[
                    c * d[0] + cd * dd[0],
                    c * d[1] + cd * dd[1],
                    c * d[2] + cd * dd[2],
                ]);
                e += 0.5 * c * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
                    + 0.5 * cd * (dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
            } else {
                let f = self.f_ext[k];
                let g = self.mass[k] * self.gravity;
                grad[o..o + 3].copy_from_slice(&[-f[0], -f[1], g - f[2]]);
                let (pg, pf) = (g * p[2], f[0] * p[0] + f[1] * p[1] + f[2] * p[2]);
                e += pg - pf;
                potential += pg.abs() + pf.abs();
            }
        }
        let jenk = self.hysteresis;
        for ((t, hist), slip) in self.tris.iter().zip(&self.hist).zip(&self.slips) {
            let sh = &self.shapes[t.shape as usize];
            let p = t.nodes.map(|k| x[k as usize]);
            let shear = jenk.then_some((slip, self.k_shear));
            let (et, ta, acc) = tri_kernel(sh, p, &self.laws, &self.unload, hist, shear);
            e += et;
            tension_area += ta;
            for (&fi, a) in t.free.iter().zip(&acc) {
                if fi != FIXED {
                    let o = 3 * fi as usize;
                    if let Some(g) = grad.get_mut(o..o + 3) {
                        g[0] += a[0];
                        g[1] += a[1];
                        g[2] += a[2];
                    }
                }
            }
        }
        for (hg, slip) in self.hinges.iter().zip(&self.bend_slip) {
            let c = &self.hinge_shapes[hg.shape as usize];
            let p = hg.nodes.map(|k| x[k as usize]);
            let r = self.hinge_limits[hg.shape as usize];
            let bend = (jenk && r > 0.0).then_some((slip, r, self.bend_ratio));
            let (eh, v) = hinge_kernel(c, p, bend);
            e += eh;
            for (&m, &ck) in hg.free.iter().zip(c) {
                if m != FIXED {
                    let o = 3 * m as usize;
                    if let Some(g) = grad.get_mut(o..o + 3) {
                        g[0] += ck * v[0];
                        g[1] += ck * v[1];
                        g[2] += ck * v[2];
                    }
                }
            }
        }
        // Every other contribution is non-negative. Summing N of them in floating point
        // leaves an error of about √N ε of their total.
        let n_terms = (4 * self.tris.len() + self.hinges.len() + self.free.len()) as f64;
        w.floor = 4.0 * n_terms.sqrt() * f64::EPSILON * (e.abs() + 2.0 * potential)
            + 4.0 * f64::EPSILON * tension_area;
        e
    }

    /// Copy a flattened iterate into the free nodes' positions.
    fn scatter(x: &mut [[f64; 3]], free: &[usize], flat: &[f64]) {
        for (fi, &k) in free.iter().enumerate() {
            x[k] = [flat[3 * fi], flat[3 * fi + 1], flat[3 * fi + 2]];
        }
    }

    /// One time step (allocation-free).
    pub fn step(&mut self) {
        let h = self.h;
        let w = &mut self.work;
        // The last solve's objective and gradient stay valid if nothing moved since; only
        // the inertia and damping parts change with the new target and start:
        // Φ += Σ m/(2h²)(|x−y₊|² − |x−y|²) − α m/(2h) |x − xₙ|², and likewise ∇Φ (at the new
        // start the damping term vanishes).
        let carry = w.eval_dynamic && w.x_eval == self.x;
        let mut de = 0.0;
        for k in 0..self.x.len() {
            let mut p = self.x[k];
            if !self.fixed[k] {
                for d in 0..3 {
                    p[d] += h * self.v[k][d] + h * h * self.f_ext[k][d] / self.mass[k];
                }
                p[2] -= h * h * self.gravity;
                if carry {
                    let c = self.mass[k] / (h * h);
                    let cd = self.alpha * self.mass[k] / h;
                    let (x, y, q) = (self.x[k], w.y[k], w.prev[k]);
                    let o = 3 * self.map[k] as usize;
                    for d in 0..3 {
                        w.grad[o + d] += c * (y[d] - p[d]) - cd * (x[d] - q[d]);
                        de += 0.5 * c * ((x[d] - p[d]).powi(2) - (x[d] - y[d]).powi(2))
                            - 0.5 * cd * (x[d] - q[d]).powi(2);
                    }
                }
            }
            w.y[k] = p;
        }
        w.prev.copy_from_slice(&self.x);
        if carry {
            w.e_last += de;
            w.start_ready = true;
        }
        self.solve(true, self.iterations, 0.0);
        if self.hysteresis {
            self.update_history();
        }
        for k in 0..self.x.len() {
            for d in 0..3 {
                self.v[k][d] = (self.x[k][d] - self.work.prev[k][d]) / h;
            }
        }
    }

    /// After a step: record the largest tensile strain each term has reached, let the
    /// Jenkins elements slip (the return map of the step's incremental potential) and
    /// freeze the shear thresholds `h(|γ|)` for the next step; a bending slip is then
    /// projected on the hinge's current normal, so it turns with the cloth.
    fn update_history(&mut self) {
        let x = &self.x;
        let mut changed = false;
        for ((t, h), slip) in self
            .tris
            .iter()
            .zip(self.hist.iter_mut())
            .zip(&mut self.slips)
        {
            let sh = &self.shapes[t.shape as usize];
            // The same vectors and lengths as the step's objective saw.
            let len = tri_maps(sh, t.nodes.map(|k| x[k as usize])).map(norm3);
            for term in 0..2 {
                let strain = len[term] - 1.0;
                if strain > h[term].e_r {
                    let (t_r, w_r) = self.laws[term].exact(strain);
                    h[term] = History {
                        e_r: strain,
                        t_r,
                        w_r,
                    };
                }
            }
            let gamma = len[2] - len[3];
            let u = gamma - slip.s;
            if self.k_shear * u.abs() > slip.f {
                slip.s = gamma - (slip.f / self.k_shear).copysign(u);
                changed = true;
            }
            let f = self.shear.threshold(gamma);
            changed |= f != slip.f;
            slip.f = f;
        }
        for (hg, s) in self.hinges.iter().zip(&mut self.bend_slip) {
            let c = &self.hinge_shapes[hg.shape as usize];
            let r = self.hinge_limits[hg.shape as usize];
            if r == 0.0 {
                // No element on this hinge.
                continue;
            }
            let p = hg.nodes.map(|k| x[k as usize]);
            let mut v = [0.0; 3];
            for k in 0..4 {
                for d in 0..3 {
                    v[d] += c[k] * p[k][d];
                }
            }
            let u = [v[0] - s[0], v[1] - s[1], v[2] - s[2]];
            let q = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let before = *s;
            if q > r {
                for d in 0..3 {
                    s[d] = v[d] - r * u[d] / q;
                }
            }
            // The hinge's normal: its edge crossed with the line between the opposite nodes.
            let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            let (e, o) = (sub(p[1], p[0]), sub(p[2], p[3]));
            let nrm = [
                e[1] * o[2] - e[2] * o[1],
                e[2] * o[0] - e[0] * o[2],
                e[0] * o[1] - e[1] * o[0],
            ];
            // Turned onto the normal with its length kept, so a rigid rotation of the cloth
            // turns the slip with it exactly.
            let nn = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
            let along = s[0] * nrm[0] + s[1] * nrm[1] + s[2] * nrm[2];
            if nn > 0.0 && along != 0.0 {
                let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
                let scale = along.signum() * len / nn;
                *s = nrm.map(|c| scale * c);
            }
            let moved = (0..3).map(|d| (s[d] - before[d]).abs()).fold(0.0, f64::max);
            changed |= moved > 1e-12 * (r + before.iter().map(|c| c.abs()).sum::<f64>());
        }
        if changed {
            // The potential moved under the carried objective and gradient (a slip shifts
            // the element's potential; a new threshold or slip direction, its force).
            self.work.eval_dynamic = false;
        }
    }

    /// Switch hysteresis in the dynamics on (the default) or off: the tensile unloading
    /// loss RT, the shear Jenkins elements (2HG, 2HG5) and the bending ones (2HB). Off
    /// forgets the history: the cloth is then elastic, on the loading curves both ways.
    pub fn set_hysteresis(&mut self, on: bool) {
        self.hysteresis = on;
        if !on {
            self.hist.iter_mut().for_each(|h| *h = Default::default());
            let f = self.shear.threshold(0.0);
            self.slips.iter_mut().for_each(|s| *s = Slip { s: 0.0, f });
            self.bend_slip.iter_mut().for_each(|s| *s = [0.0; 3]);
        }
        // The carried objective was of the other potential.
        self.work.eval_dynamic = false;
    }

    /// Record the loading history at the current state (what `step` does after each step),
    /// for quasi-static protocols driven by static solves. No-op with hysteresis off.
    pub fn commit_history(&mut self) {
        if self.hysteresis {
            self.update_history();
        }
    }

    /// Put every node back at rest with zero velocity, keeping the loading history, the
    /// loads and the constraints' positions: the start of a separate static solve of the
    /// same model state.
    pub fn reset_to_rest(&mut self) {
        for k in 0..self.x.len() {
            if !self.fixed[k] {
                self.x[k] = self.rest[k];
            }
            self.v[k] = [0.0; 3];
        }
    }

    /// Largest tensile strain reached by any term (warp, weft) so far.
    pub fn max_strain_reached(&self) -> [f64; 2] {
        self.hist
            .iter()
            .fold([0.0f64; 2], |m, h| [m[0].max(h[0].e_r), m[1].max(h[1].e_r)])
    }

    /// The static equilibrium of the same energy (from the current state), to `tol` m.
    pub fn solve_static(&mut self, tol: f64, max_iter: usize) -> Result<usize, LsmError> {
        if self.statics.is_none() {
            self.statics = Some(std::sync::Arc::new(self.assemble(false)?));
        }
        let (it, change) = self.solve(false, max_iter, tol);
        if change < tol {
            Ok(it)
        } else {
            Err(LsmError::StaticNotConverged {
                tol,
                max_iter,
                change,
            })
        }
    }

    /// Largest downward deflection, m.
    pub fn max_sag(&self) -> f64 {
        self.x.iter().map(|p| -p[2]).fold(0.0, f64::max)
    }

    /// Elastic energy of a configuration, J.
    fn elastic(&self, x: &[[f64; 3]]) -> f64 {
        let mut e = 0.0;
        for (ti, t) in self.tris.iter().enumerate() {
            let sh = &self.shapes[t.shape as usize];
            let len = tri_maps(sh, t.nodes.map(|k| x[k as usize])).map(norm3);
            for (term, l) in len.iter().enumerate() {
                let strain = l - 1.0;
                e += sh.area
                    * if term < 2 {
                        // Stored energy: the potential less what unloading dissipates.
                        let (h, un) = (&self.hist[ti][term], &self.unload[term]);
                        let d = if h.e_r > 0.0 { h.dissipated(un) } else { 0.0 };
                        tensile_eval(&self.laws[term], un, h, strain).1 - d
                    } else {
                        0.5 * (sh.w[term] / sh.area) * strain * strain
                    };
            }
            if self.hysteresis {
                // The shear element's spring (its slider's work is dissipated).
                let slip = &self.slips[ti];
                let u = (len[2] - len[3] - slip.s).abs();
                let u = u.min(slip.f / self.k_shear);
                e += sh.area * 0.5 * self.k_shear * u * u;
            }
        }
        if self.hysteresis {
            for (hg, s) in self.hinges.iter().zip(&self.bend_slip) {
                let c = &self.hinge_shapes[hg.shape as usize];
                let mut u = [-s[0], -s[1], -s[2]];
                for k in 0..4 {
                    for d in 0..3 {
                        u[d] += c[k] * x[hg.nodes[k] as usize][d];
                    }
                }
                let q = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
                    .sqrt()
                    .min(self.hinge_limits[hg.shape as usize]);
                e += 0.5 * self.bend_ratio * q * q;
            }
        }
        e + self
            .hinges
            .iter()
            .map(|hg| hinge_energy(hg, &self.hinge_shapes, x))
            .sum::<f64>()
    }

    /// Minimise the objective by L-BFGS whose initial Hessian is the constant
    /// projective-dynamics matrix `H₀ = M/h² + Σ w AᵀA` (Liu, Bouaziz & Kavan 2017): the
    /// first iteration is exactly a projective-dynamics local–global step, and the curvature
    /// pairs of the last [`AA`] iterations correct `H₀` where it is wrong — above all across
    /// the cloth, where `H₀` counts the full tensile stiffness while a sagging cloth only
    /// resists by its small tension. Backtracking (Armijo) line search on the objective;
    /// a pair with `sᵀy ≤ 0` is skipped, and a non-descent direction restarts from `H₀`.
    /// Stops after `max_iter` iterations or when a step moves no node more than `tol` m.
    /// Allocation-free.
    fn solve(&mut self, dynamic: bool, max_iter: usize, tol: f64) -> (usize, f64) {
        let nf = self.free.len();
        if nf == 0 {
            return (0, 0.0);
        }
        let factor = if dynamic {
            self.system.clone()
        } else {
            self.statics.clone().unwrap_or_else(|| self.system.clone())
        };
        {
            let w = &mut self.work;
            for (fi, &k) in self.free.iter().enumerate() {
                w.cur[3 * fi..3 * fi + 3].copy_from_slice(&self.x[k]);
            }
        }
        // The objective at the start: carried over from the end of the last step when the
        // state is unchanged (`step` has moved it to the new inertia target).
        let mut e = if dynamic && self.work.start_ready {
            self.work.e_last
        } else {
            self.local(dynamic)
        };
        self.work.start_ready = false;
        // Curvature pairs carry over between time steps: differences of the objective's
        // gradient do not see the inertia target, and the elastic Hessian changes little in
        // one step. A static solve starts afresh (its H₀ has no inertia).
        if self.work.lbfgs_dynamic != dynamic {
            self.work.count = 0;
        }
        self.work.lbfgs_dynamic = dynamic;
        let (mut head, mut count) = (self.work.head, self.work.count);
        let mut rho = self.work.rho;
        let mut alpha = [0.0f64; AA];
        let mut slope_max: Option<(f64, f64)> = None;
        let mut change = f64::INFINITY;
        let mut it = 0;
        while it < max_iter {
            it += 1;
            let w = &mut self.work;
            // Two-loop recursion, r = H⁻¹ ∇Φ (the step is −r), each dot product fused into
            // the previous update's pass.
            let slot = |s: usize| (head + AA - 1 - s) % AA;
            if count > 0 {
                let i = slot(0);
                alpha[i] = rho[i] * dot32(&w.s[i], &w.grad);
            } else {
                w.dir.copy_from_slice(&w.grad);
            }
            for s in 0..count {
                let (i, a) = (slot(s), alpha[slot(s)]);
                let y = &w.y_hist[i];
                // The first update reads the gradient itself (no copy pass).
                if s == 0 {
                    for ((d, &g), &yk) in w.dir.iter_mut().zip(&w.grad).zip(y) {
                        *d = g - a * yk as f64;
                    }
                } else {
                    for (d, &yk) in w.dir.iter_mut().zip(y) {
                        *d -= a * yk as f64;
                    }
                }
                if s + 1 < count {
                    let j = slot(s + 1);
                    alpha[j] = rho[j] * dot32(&w.s[j], &w.dir);
                }
            }
            factor.solve3(&mut w.dir, &mut w.mem);
            if count > 0 {
                let oldest = slot(count - 1);
                let mut beta = rho[oldest] * dot32(&w.y_hist[oldest], &w.dir);
                for s in (0..count).rev() {
                    let i = slot(s);
                    let c = alpha[i] - beta;
                    let sv = &w.s[i];
                    for (d, &sk) in w.dir.iter_mut().zip(sv) {
                        *d += c * sk as f64;
                    }
                    if s > 0 {
                        let j = slot(s - 1);
                        beta = rho[j] * dot32(&w.y_hist[j], &w.dir);
                    } else {
                        slope_max = Some(slope_and_max(&w.grad, &w.dir));
                    }
                }
            }
            let (mut slope, mut step_max) = match slope_max.take() {
                Some(v) => v,
                None => slope_and_max(&w.grad, &w.dir),
            };
            if slope >= 0.0 && count > 0 {
                // Not a descent direction: restart from the projective-dynamics step.
                count = 0;
                w.dir.copy_from_slice(&w.grad);
                factor.solve3(&mut w.dir, &mut w.mem);
                (slope, step_max) = slope_and_max(&w.grad, &w.dir);
            }
            if !(slope.is_finite() && step_max.is_finite()) {
                // A non-finite state: report it as not converged.
                change = f64::INFINITY;
                break;
            }
            if slope >= 0.0 {
                // Even the projective-dynamics step does not descend: at the minimum to
                // rounding.
                change = 0.0;
                break;
            }
            std::mem::swap(&mut w.x_old, &mut w.cur);
            std::mem::swap(&mut w.grad_old, &mut w.grad);
            let e_old = e;
            let floor = w.floor;
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..12 {
                let w = &mut self.work;
                for (((&k, cur), old), dir) in self
                    .free
                    .iter()
                    .zip(w.cur.chunks_exact_mut(3))
                    .zip(w.x_old.chunks_exact(3))
                    .zip(w.dir.chunks_exact(3))
                {
                    for d in 0..3 {
                        cur[d] = old[d] - t * dir[d];
                    }
                    self.x[k].copy_from_slice(cur);
                }
                e = self.local(dynamic);
                // Armijo, with the objective's rounding as the floor.
                if e <= e_old + 1e-4 * t * slope + floor {
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            let w = &mut self.work;
            if !accepted {
                // Back to the last iterate; retry from H₀ alone, or stop if that was H₀.
                std::mem::swap(&mut w.x_old, &mut w.cur);
                std::mem::swap(&mut w.grad_old, &mut w.grad);
                Self::scatter(&mut self.x, &self.free, &self.work.cur);
                e = e_old;
                if count > 0 {
                    count = 0;
                    continue;
                }
                change = step_max;
                break;
            }
            change = t * step_max;
            // Curvature pair s = x₊ − x = −t r, y = ∇Φ₊ − ∇Φ (kept in single precision:
            // they only shape the Hessian estimate).
            let i = head;
            let mut sy = 0.0;
            for ((((sv, yv), &d), &g), &g0) in w.s[i]
                .iter_mut()
                .zip(w.y_hist[i].iter_mut())
                .zip(&w.dir)
                .zip(&w.grad)
                .zip(&w.grad_old)
            {
                let (sk, yk) = ((-t * d) as f32, (g - g0) as f32);
                *sv = sk;
                *yv = yk;
                sy += sk as f64 * yk as f64;
            }
            if sy > 0.0 && sy.is_finite() {
                rho[i] = 1.0 / sy;
                head = (head + 1) % AA;
                count = (count + 1).min(AA);
            }
            if change < tol {
                break;
            }
        }
        let w = &mut self.work;
        w.head = head;
        w.count = count;
        w.rho = rho;
        w.e_last = e;
        w.eval_dynamic = dynamic;
        w.x_eval.copy_from_slice(&self.x);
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
        self.tris
            .iter()
            .map(|t| t.nodes.map(|k| k as usize))
            .collect()
    }

    /// Node index of grid point `(i, j)` (i along warp/x, j along weft/y).
    pub fn node(&self, i: usize, j: usize) -> Option<usize> {
        (i < self.n && j < self.n).then_some(j * self.n + i)
    }

    /// Set the external force on a node (N); it acts from the next step (or static solve).
    pub fn set_force(&mut self, node: usize, f: [f64; 3]) -> Result<(), LsmError> {
        if node >= self.x.len() || f.iter().any(|v| !v.is_finite()) {
            return Err(LsmError::Force {
                node,
                force: f,
                nodes: self.x.len(),
            });
        }
        self.f_ext[node] = f;
        Ok(())
    }

    /// Set the mass-proportional damping α (1/s, default 0): a force `−α m v` on every
    /// node, implicit like the rest of the step (a term `α m |x − xₙ|²/(2h)` in the step's
    /// objective), so any α is stable. The fabric's own damping is its hysteresis (RT,
    /// 2HG/2HG5, 2HB) and implicit Euler's; α stands for the air. Refactors the system.
    pub fn set_damping(&mut self, alpha: f64) -> Result<(), LsmError> {
        if !(alpha.is_finite() && (0.0..=1000.0).contains(&alpha)) {
            return Err(LsmError::Damping { alpha });
        }
        let before = std::mem::replace(&mut self.alpha, alpha);
        match self.assemble(true) {
            Ok(f) => {
                self.system = std::sync::Arc::new(f);
                self.work.eval_dynamic = false;
                Ok(())
            }
            Err(e) => {
                self.alpha = before;
                Err(e)
            }
        }
    }

    /// Set gravity, m/s² (default 9.80665; 0 for in-plane tests).
    pub fn set_gravity(&mut self, g: f64) -> Result<(), LsmError> {
        if !(g.is_finite() && g.abs() <= 1000.0) {
            return Err(LsmError::Gravity { g });
        }
        self.gravity = g;
        Ok(())
    }

    /// Clear every external force.
    pub fn clear_forces(&mut self) {
        self.f_ext.iter_mut().for_each(|f| *f = [0.0; 3]);
    }

    /// Hold nodes at positions (positional constraints, e.g. a pinched region), on top of
    /// the stand's clamps; refactors the system. An empty list releases them.
    pub fn set_constraints(&mut self, held: &[(usize, [f64; 3])]) -> Result<(), LsmError> {
        let n = self.n;
        for &(k, p) in held {
            if k >= self.x.len() || p.iter().any(|v| !v.is_finite()) {
                return Err(LsmError::Constraint {
                    node: k,
                    position: p,
                });
            }
        }
        let stand = |k: usize| self.clamp.holds(n, k % n, k / n);
        let mut fixed: Vec<bool> = (0..self.x.len()).map(stand).collect();
        for &(k, p) in held {
            fixed[k] = true;
            self.x[k] = p;
            self.v[k] = [0.0; 3];
        }
        let before = std::mem::replace(&mut self.fixed, fixed);
        if let Err(e) = self.renumber() {
            self.fixed = before;
            self.renumber()?;
            return Err(e);
        }
        Ok(())
    }

    /// Move nodes that are already held (by the stand or by [`Cloth::set_constraints`]) to
    /// new positions, without refactoring: the way a pinched region follows the fingers
    /// from step to step. Nothing is moved when any entry is invalid.
    pub fn move_held(&mut self, held: &[(usize, [f64; 3])]) -> Result<(), LsmError> {
        for &(k, p) in held {
            if k >= self.x.len() || p.iter().any(|v| !v.is_finite()) {
                return Err(LsmError::Held {
                    node: k,
                    position: p,
                });
            }
            if !self.fixed[k] {
                return Err(LsmError::NotHeld { node: k });
            }
        }
        for &(k, p) in held {
            self.x[k] = p;
            self.v[k] = [0.0; 3];
        }
        Ok(())
    }

    /// The force the cloth exerts on each held node (stand clamps and constraints), N: minus
    /// the gradient of its elastic and hysteretic potential there, without gravity or
    /// external loads. In a static equilibrium these are the reactions that hold the cloth;
    /// their virtual work along a motion of the held nodes is the work of the test machine
    /// in the mesh KES-F tests, and at a pinched region the force on the fingers.
    pub fn held_forces(&self) -> Vec<(usize, [f64; 3])> {
        let x = &self.x;
        let mut f = vec![[0.0; 3]; x.len()];
        let jenk = self.hysteresis;
        for ((t, hist), slip) in self.tris.iter().zip(&self.hist).zip(&self.slips) {
            if t.free.iter().all(|&m| m != FIXED) {
                continue;
            }
            let sh = &self.shapes[t.shape as usize];
            let p = t.nodes.map(|k| x[k as usize]);
            let shear = jenk.then_some((slip, self.k_shear));
            let (_, _, acc) = tri_kernel(sh, p, &self.laws, &self.unload, hist, shear);
            for (&k, a) in t.nodes.iter().zip(&acc) {
                for d in 0..3 {
                    f[k as usize][d] -= a[d];
                }
            }
        }
        for (hg, slip) in self.hinges.iter().zip(&self.bend_slip) {
            if hg.free.iter().all(|&m| m != FIXED) {
                continue;
            }
            let c = &self.hinge_shapes[hg.shape as usize];
            let p = hg.nodes.map(|k| x[k as usize]);
            let r = self.hinge_limits[hg.shape as usize];
            let bend = (jenk && r > 0.0).then_some((slip, r, self.bend_ratio));
            let (_, g) = hinge_kernel(c, p, bend);
            for (&k, &ck) in hg.nodes.iter().zip(c) {
                for d in 0..3 {
                    f[k as usize][d] -= ck * g[d];
                }
            }
        }
        (0..x.len())
            .filter(|&k| self.fixed[k])
            .map(|k| (k, f[k]))
            .collect()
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
    pub fn region_stiffness(&self, nodes: &[usize], df: f64) -> Result<[[f64; 3]; 3], LsmError> {
        if nodes.is_empty() || nodes.iter().any(|&k| k >= self.x.len() || self.fixed[k]) {
            return Err(LsmError::Region);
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
        let k = c.try_inverse().ok_or(LsmError::SingularCompliance)?;
        Ok([
            [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
            [k[(1, 0)], k[(1, 1)], k[(1, 2)]],
            [k[(2, 0)], k[(2, 1)], k[(2, 2)]],
        ])
    }

    /// Bytes held by the model (node arrays, terms, hinges, factors, solver workspace).
    pub fn memory_bytes(&self) -> usize {
        let f = std::mem::size_of::<f64>();
        let nodes = self.x.len();
        nodes * (3 * f * 4 + f + 1 + std::mem::size_of::<isize>())
            + self.free.len() * std::mem::size_of::<usize>()
            + self.tris.len() * std::mem::size_of::<Tri>()
            + self.hinges.len() * std::mem::size_of::<Hinge>()
            + self.hist.len() * std::mem::size_of::<[History; 2]>()
            + self.slips.len() * std::mem::size_of::<Slip>()
            + self.bend_slip.len() * std::mem::size_of::<[f64; 3]>()
            + self.laws.iter().map(|l| l.power.bytes()).sum::<usize>()
            + self.unload.iter().map(|u| u.power.bytes()).sum::<usize>()
            + self.system.bytes()
            + self.statics.as_ref().map_or(0, |s| s.bytes())
            + self.work.bytes()
    }

    /// Stored entries of the Cholesky factor of the dynamic system (its fill).
    pub fn factor_nnz(&self) -> usize {
        self.system.values.len()
    }
}

/// A triangle's warp and weft vectors `a = F e_u`, `b = F e_v` and its diagonals
/// `d± = (a ± b)/√2` (their coefficients are `(c_a ± c_b)/√2`, so two linear maps serve
/// all four terms).
#[inline(always)]
fn tri_maps(sh: &Shape, p: [[f64; 3]; 3]) -> [[f64; 3]; 4] {
    let lin = |c: &[f64; 3]| {
        [
            c[0] * p[0][0] + c[1] * p[1][0] + c[2] * p[2][0],
            c[0] * p[0][1] + c[1] * p[1][1] + c[2] * p[2][1],
            c[0] * p[0][2] + c[1] * p[1][2] + c[2] * p[2][2],
        ]
    };
    let (a, b) = (lin(&sh.coef[0]), lin(&sh.coef[1]));
    let r2 = std::f64::consts::FRAC_1_SQRT_2;
    [
        a,
        b,
        [r2 * (a[0] + b[0]), r2 * (a[1] + b[1]), r2 * (a[2] + b[2])],
        [r2 * (a[0] - b[0]), r2 * (a[1] - b[1]), r2 * (a[2] - b[2])],
    ]
}

/// The length of a term's vector (floored away from zero for the divisions).
#[inline(always)]
fn norm3(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-12)
}

/// One triangle's energy, `area · Σ|T|` (for the rounding floor) and gradient with
/// respect to its three nodes. Warp and weft follow the tensile laws with their unloading
/// history; the two diagonals are linear springs of stiffness `k_d = 2G`; with `shear`
/// (the slip state and the stick stiffness `k_h`), the Jenkins element of 2HG/2HG5 acts on
/// the shear angle `γ = |d₊| − |d₋|` (`sin φ` to second order for a shear φ), whose force
/// `F_h` adds `± F_h/|d±|` to the diagonals' `T/|d|`. Each term contributes
/// `A_tᵀ (area · T(|a|)/|a|) a`, which is `w A_tᵀ (a − p)` with the projective-dynamics
/// projection `p`.
#[inline(always)]
fn tri_kernel(
    sh: &Shape,
    p: [[f64; 3]; 3],
    laws: &[Law; 2],
    unload: &[Unload; 2],
    hist: &[History; 2],
    shear: Option<(&Slip, f64)>,
) -> (f64, f64, [[f64; 3]; 3]) {
    let norm = norm3;
    let mut et = 0.0;
    let mut tsum = 0.0;
    let [a, b, ap, am] = tri_maps(sh, p);
    let ab = [a, b];
    // Per term, T/|a| · area: the gradient is Σ_terms c_term ⊗ (that · vector).
    let mut scale = [0.0; 2];
    for ((((sc, a), law), un), h) in scale.iter_mut().zip(&ab).zip(laws).zip(unload).zip(hist) {
        let len = norm(*a);
        let (tension, energy) = tensile_eval(law, un, h, len - 1.0);
        et += energy;
        tsum += tension.abs();
        *sc = sh.area * tension / len;
    }
    let r2 = std::f64::consts::FRAC_1_SQRT_2;
    let kd = sh.w[2] / sh.area;
    let (lp, lm) = (norm(ap), norm(am));
    let (sp, sm) = (lp - 1.0, lm - 1.0);
    et += 0.5 * kd * (sp * sp + sm * sm);
    tsum += kd * (sp.abs() + sm.abs());
    let fh = match shear {
        Some((slip, k)) => {
            let (f, ej) = jenkins(lp - lm - slip.s, k, slip.f);
            et += ej;
            tsum += f.abs();
            f
        }
        None => 0.0,
    };
    let (qp, qm) = (
        r2 * sh.area * (kd * sp + fh) / lp,
        r2 * sh.area * (kd * sm - fh) / lm,
    );
    // c₊ = (c_a + c_b)/√2, c₋ = (c_a − c_b)/√2: fold the diagonals onto warp and weft.
    let mut ga = [0.0; 3];
    let mut gb = [0.0; 3];
    for d in 0..3 {
        let (tp, tm) = (qp * ap[d], qm * am[d]);
        ga[d] = scale[0] * a[d] + tp + tm;
        gb[d] = scale[1] * b[d] + tp - tm;
    }
    let (cu, cv) = (&sh.coef[0], &sh.coef[1]);
    let acc = [0, 1, 2].map(|r| {
        [
            cu[r] * ga[0] + cv[r] * gb[0],
            cu[r] * ga[1] + cv[r] * gb[1],
            cu[r] * ga[2] + cv[r] * gb[2],
        ]
    });
    (sh.area * et, sh.area * tsum, acc)
}

/// One hinge's energy and its vector `g`, the gradient with respect to node `k` being
/// `c_k g`: the quadratic bending energy `½|v|²`, `v = Σ c_k x_k`, and with `bend` (the
/// slip vector `s`, the threshold `r` and the stick ratio `ρ = k_h/B`) the Jenkins element
/// of 2HB, `ρ·[½|v − s|²]` while `|v − s| ≤ r`, `ρ·[r|v − s| − r²/2]` beyond.
#[inline(always)]
fn hinge_kernel(
    c: &[f64; 4],
    p: [[f64; 3]; 4],
    bend: Option<(&[f64; 3], f64, f64)>,
) -> (f64, [f64; 3]) {
    let mut v = [0.0; 3];
    for k in 0..4 {
        for d in 0..3 {
            v[d] += c[k] * p[k][d];
        }
    }
    let mut e = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if let Some((s, r, rho)) = bend {
        let u = [v[0] - s[0], v[1] - s[1], v[2] - s[2]];
        let q = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let scale = if q <= r {
            e += 0.5 * rho * q * q;
            rho
        } else {
            e += rho * (r * q - 0.5 * r * r);
            rho * r / q
        };
        for d in 0..3 {
            v[d] += scale * u[d];
        }
    }
    (e, v)
}

/// Energy `½ |Σ c_k x_k|²` of one hinge.
#[inline]
fn hinge_energy(hg: &Hinge, shapes: &[[f64; 4]], x: &[[f64; 3]]) -> f64 {
    let c = &shapes[hg.shape as usize];
    let mut v = [0.0; 3];
    for k in 0..4 {
        let p = x[hg.nodes[k] as usize];
        for d in 0..3 {
            v[d] += c[k] * p[d];
        }
    }
    0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use haptex_fabric::{Library, Material};

    /// A hinge's vector `v` at the current positions and its bending threshold `r`.
    fn hinge_vector(c: &Cloth, hg: &Hinge) -> ([f64; 3], f64) {
        let sh = hg.shape as usize;
        let (_, v) = hinge_kernel(&c.hinge_shapes[sh], hg.nodes.map(|k| c.x[k as usize]), None);
        (v, c.hinge_limits[sh])
    }

    fn material() -> Material {
        let lib = Library::embedded().expect("library");
        Material::from_fabric(&lib.get("royal-target").expect("fabric"))
    }

    #[test]
    fn tabulated_law_matches_the_formula_and_its_derivative() {
        let m = material();
        for t in [&m.tensile_warp, &m.tensile_weft] {
            let law = Law::new(t);
            let mut worst = (0.0f64, 0.0f64);
            for i in 1..4000 {
                let e = t.eps_m * 1.6 * (i as f64 / 4000.0).powi(3);
                let (tension, work) = law.eval(e);
                if e > 1e-4 * t.eps_m {
                    worst.0 = worst.0.max((tension / t.loading(e) - 1.0).abs());
                    worst.1 = worst.1.max((work / t.loading_work(e) - 1.0).abs());
                }
                // T is the derivative of W, as the line search needs.
                let d = 1e-5 * e;
                let fd = (law.eval(e + d).1 - law.eval(e - d).1) / (2.0 * d);
                assert!(
                    (fd - tension).abs() <= 1e-6 * tension.abs() + 1e-9,
                    "dW/dε {fd} vs T {tension} at ε = {e}"
                );
            }
            eprintln!("table vs formula above 1e-4 EMT: {worst:?}");
            assert!(
                worst.0 < 1e-5 && worst.1 < 1e-5,
                "table vs formula: {worst:?}"
            );
            // Compression: the small linear part.
            let (tc, wc) = law.eval(-1e-3);
            assert!((tc - t.loading(-1e-3)).abs() < 1e-12 && wc > 0.0);
        }
    }

    #[test]
    fn unloading_branch_is_tabulated_and_continuous() {
        let m = material();
        for t in [&m.tensile_warp, &m.tensile_weft] {
            let (law, un) = (Law::new(t), Unload::new(t));
            let mut worst = 0.0f64;
            for i in 1..2000 {
                let x = (i as f64 / 2000.0).powi(2);
                let (g, gi) = un.eval(x);
                if x > 1e-3 {
                    worst = worst.max((g / x.powf(un.m) - 1.0).abs());
                    worst = worst.max((gi * (un.m + 1.0) / x.powf(un.m + 1.0) - 1.0).abs());
                }
            }
            assert!(worst < 1e-5, "unloading table vs formula: {worst}");
            // A term loaded to EMT/2: continuous tension and potential at ε_r and at 0, and
            // the recovered work is RT of the loading work (within the 2 % linear share).
            let e_r = 0.5 * t.eps_m;
            let (t_r, w_r) = law.exact(e_r);
            let h = History { e_r, t_r, w_r };
            let (a, b) = (
                tensile_eval(&law, &un, &h, e_r * (1.0 - 1e-9)),
                tensile_eval(&law, &un, &h, e_r * (1.0 + 1e-9)),
            );
            assert!((a.0 - b.0).abs() < 1e-6 * t_r && (a.1 - b.1).abs() < 1e-6 * w_r);
            let (c, d) = (
                tensile_eval(&law, &un, &h, 1e-12),
                tensile_eval(&law, &un, &h, -1e-12),
            );
            assert!((c.1 - d.1).abs() < 1e-9 * w_r && c.0.abs() < 1e-6 * t_r);
            let recovered = w_r - h.dissipated(&un);
            let rt = recovered / w_r;
            assert!((rt / t.rt - 1.0).abs() < 0.03, "RT {rt} vs {}", t.rt);
        }
    }

    #[test]
    fn gradient_is_the_derivative_of_the_objective() {
        let m = material();
        let mut c = Cloth::new(&m, 7, 0.2, Clamp::TwoEdges, 0.04).expect("cloth");
        // Half the terms carry a loading history, so the unloading branch is checked too.
        for (i, h) in c.hist.iter_mut().enumerate() {
            if i % 2 == 0 {
                for (d, t) in [m.tensile_warp, m.tensile_weft].iter().enumerate() {
                    let e_r = 0.004 + 0.001 * d as f64;
                    let law = Law::new(t);
                    let (t_r, w_r) = law.exact(e_r);
                    h[d] = History { e_r, t_r, w_r };
                }
            }
        }
        // A deformed state with stretch, shear, bending and compression in it.
        for (k, p) in c.x.iter_mut().enumerate() {
            let (u, v) = (p[0], p[1]);
            p[0] += 0.002 * (7.0 * v).sin();
            p[1] += 0.001 * (5.0 * u).cos() - 0.0005;
            p[2] = -0.01 * (15.0 * u).sin() * (11.0 * v).cos() + 1e-4 * k as f64 % 3.0;
        }
        c.set_force(20, [0.01, -0.02, 0.03]).expect("force");
        // Jenkins elements both sticking and slipping: slips that put some within their
        // stick range and most beyond it.
        let (k, mut stick) = (c.k_shear, [0usize; 2]);
        for (i, t) in c.tris.clone().iter().enumerate() {
            let len = tri_maps(
                &c.shapes[t.shape as usize],
                t.nodes.map(|k| c.x[k as usize]),
            )
            .map(norm3);
            let gamma = len[2] - len[3];
            let f = c.slips[i].f;
            let s = gamma - (f / k) * [0.3, 3.0, -2.0][i % 3];
            c.slips[i].s = s;
            stick[0] += usize::from(k * (gamma - s).abs() <= f);
        }
        for (i, hg) in c.hinges.clone().iter().enumerate() {
            let (v, r) = hinge_vector(&c, hg);
            let f = [0.5, 4.0, -3.0][i % 3];
            c.bend_slip[i] = [v[0] - 0.3 * r, v[1] + 0.2 * r, v[2] - f * r];
            stick[1] += usize::from(i % 3 == 0);
        }
        assert!(
            stick[0] > 0 && stick[1] > 0,
            "no sticking element: {stick:?}"
        );
        // With damping, whose term reads the step's start positions.
        c.alpha = 2.5;
        c.work.prev.iter_mut().zip(&c.x).for_each(|(q, p)| {
            *q = [p[0] - 5e-4, p[1] + 2e-4, p[2] + 1e-3];
        });
        // Central difference of the objective in one coordinate of a node, and the rounding
        // of the two objectives it differences. Small steps: some terms sit a few µstrain
        // from the kink at zero strain.
        let central = |c: &mut Cloth, k: usize, d: usize, dynamic: bool| {
            let h = 1e-10;
            let x0 = c.x[k][d];
            c.x[k][d] = x0 + h;
            let ep = c.local(dynamic);
            c.x[k][d] = x0 - h;
            let em = c.local(dynamic);
            c.x[k][d] = x0;
            ((ep - em) / (2.0 * h), 8.0 * f64::EPSILON * ep.abs() / h)
        };
        for dynamic in [false, true] {
            c.work.y.iter_mut().zip(&c.x).for_each(|(y, p)| {
                *y = [p[0] + 1e-3, p[1], p[2] - 2e-3];
            });
            c.local(dynamic);
            let grad = c.work.grad.clone();
            for (fi, &k) in c.free.clone().iter().enumerate().step_by(3) {
                for d in 0..3 {
                    let (fd, rounding) = central(&mut c, k, d, dynamic);
                    let g = grad[3 * fi + d];
                    let tol = 1e-5 * g.abs().max(1e-4) + rounding;
                    assert!(
                        (fd - g).abs() <= tol,
                        "node {k} dim {d} (dynamic {dynamic}): finite difference {fd} vs gradient {g}"
                    );
                }
            }
        }
        // The forces on the held nodes are minus the same potential's gradient there.
        let held = c.held_forces();
        assert!(!held.is_empty());
        for &(k, f) in held.iter().step_by(2) {
            for d in 0..3 {
                let (fd, rounding) = central(&mut c, k, d, false);
                let fd = -fd;
                let tol = 1e-5 * f[d].abs().max(1e-4) + rounding;
                assert!(
                    (fd - f[d]).abs() <= tol,
                    "held node {k} dim {d}: finite difference {fd} vs force {}",
                    f[d]
                );
            }
        }
    }

    #[test]
    fn carried_objective_equals_a_fresh_evaluation() {
        // `step` carries the last objective and gradient over to the new inertia target
        // instead of evaluating them again; the result must be the same step.
        let m = material();
        let mut c = Cloth::new(&m, 12, 0.2, Clamp::TwoEdges, 0.04).expect("cloth");
        c.set_damping(3.0).expect("damping");
        for _ in 0..3 {
            c.step();
        }
        // One step of `c` against one step of a copy whose carried objective is forgotten.
        let carried_vs_fresh = |c: &mut Cloth| {
            let mut fresh = c.clone();
            fresh
                .work
                .x_eval
                .iter_mut()
                .for_each(|p| *p = [f64::NAN; 3]);
            c.step();
            fresh.step();
            c.x.iter()
                .zip(&fresh.x)
                .flat_map(|(p, q)| (0..3).map(move |d| (p[d] - q[d]).abs()))
                .fold(0.0, f64::max)
        };
        let worst = carried_vs_fresh(&mut c);
        assert!(worst < 1e-12, "carried vs fresh start: {worst} m");
        // Moving a held node invalidates the carried objective.
        let k = c.node(0, 5).expect("node");
        let p = c.x[k];
        c.move_held(&[(k, [p[0], p[1], p[2] + 1e-3])])
            .expect("held");
        let worst = carried_vs_fresh(&mut c);
        assert!(worst < 1e-12, "after moving a held node: {worst} m");
    }

    #[test]
    fn bending_vanishes_when_flat_and_under_rigid_motion() {
        let m = material();
        let mut c = Cloth::new(&m, 9, 0.1, Clamp::OneEdge, 0.04).expect("cloth");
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

    #[test]
    fn bending_slips_turn_with_the_cloth() {
        // A bent cloth whose bending elements stick part-way into their range, turned
        // rigidly by 40° about x in steps, the history updated after each: the slips must
        // turn with it (no slip, the same stored energy), as they would not if they stayed
        // fixed in space.
        let m = material();
        let mut c = Cloth::new(&m, 9, 0.2, Clamp::TwoEdges, 0.04).expect("cloth");
        let kappa = 20.0;
        for p in c.x.iter_mut() {
            let th = kappa * (p[0] - 0.1);
            *p = [0.1 + th.sin() / kappa, p[1], (1.0 - th.cos()) / kappa];
        }
        for (i, hg) in c.hinges.clone().iter().enumerate() {
            let (v, r) = hinge_vector(&c, hg);
            let q = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            // (Hinges across edges along x do not bend on this cylinder.)
            if q > r {
                c.bend_slip[i] = v.map(|x| x * (1.0 - 0.5 * r / q));
            }
        }
        assert!(c.bend_slip.iter().filter(|s| s[2] != 0.0).count() > 20);
        c.update_history();
        let before = c.bend_slip.clone();
        let e0 = c.elastic(&c.x);
        let turns = 20;
        let (sn, cs) = (40f64.to_radians() / turns as f64).sin_cos();
        for _ in 0..turns {
            for p in c.x.iter_mut() {
                *p = [p[0], cs * p[1] - sn * p[2], sn * p[1] + cs * p[2]];
            }
            c.update_history();
        }
        let e1 = c.elastic(&c.x);
        assert!(
            (e1 / e0 - 1.0).abs() < 1e-9,
            "stored energy {e0} J before, {e1} J after the rotation"
        );
        let len = |s: &[f64; 3]| (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        for (a, b) in before.iter().zip(&c.bend_slip) {
            assert!((len(a) - len(b)).abs() <= 1e-9 * len(a), "{a:?} -> {b:?}");
        }
    }

    #[test]
    fn nested_dissection_orders_every_free_node_once() {
        for n in [3usize, 8, 17, 64] {
            let fixed: Vec<bool> = (0..n * n).map(|k| k % n == 0 || k % 7 == 3).collect();
            let order = nested_dissection(n, &fixed);
            let mut seen = vec![false; n * n];
            for &k in &order {
                assert!(!fixed[k] && !seen[k], "node {k} fixed or repeated");
                seen[k] = true;
            }
            assert_eq!(order.len(), fixed.iter().filter(|f| !**f).count());
        }
    }

    #[test]
    fn nested_dissection_keeps_the_factor_small() {
        // Against the natural (row-by-row) numbering, whose fill grows as N^1.5.
        let m = material();
        let c = Cloth::new(&m, 48, 0.2, Clamp::TwoEdges, 0.04).expect("cloth");
        let nd = c.factor_nnz();
        let mut natural = c.clone();
        natural.number((0..c.x.len()).filter(|&k| !c.fixed[k]).collect());
        let banded = natural.assemble(true).expect("factor").values.len();
        assert!(
            (nd as f64) < 0.8 * banded as f64,
            "nested dissection {nd} entries vs natural order {banded}"
        );
    }
}
