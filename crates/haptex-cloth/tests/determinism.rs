//! The LSM is deterministic: the same scene, run twice, gives the same bits.

use haptex_cloth::lsm::{Clamp, Cloth, HeldNode, LsmParams};
use haptex_fabric::{Library, Material};

/// A scene with every path of a step in it: hysteresis on, a held node moved, an
/// external force; the positions after each step, as bits.
fn run() -> Vec<Vec<[u64; 3]>> {
    let lib = Library::embedded().expect("library");
    let m = Material::from_fabric(&lib.get("royal-target").expect("fabric"));
    let params = LsmParams {
        damping: 1.5,
        ..LsmParams::default()
    };
    let mut c = Cloth::new(&m, 12, 0.2, Clamp::TwoEdges, params).expect("cloth");
    let pinch = c.node(6, 6).expect("node");
    let pushed = c.node(3, 8).expect("node");
    let start = c.positions()[pinch.index()];
    c.set_constraints(&[HeldNode {
        node: pinch,
        position: start,
    }])
    .expect("pin");
    c.set_force(pushed, [0.001, 0.0, -0.02]).expect("force");
    let mut out = Vec::new();
    for k in 0..30 {
        let z = start[2] - 1e-3 * k as f64;
        c.move_held(&[HeldNode {
            node: pinch,
            position: [start[0], start[1], z],
        }])
        .expect("move");
        c.step();
        out.push(c.positions().iter().map(|p| p.map(f64::to_bits)).collect());
    }
    out
}

#[test]
fn same_scene_gives_bit_identical_steps() {
    let (a, b) = (run(), run());
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(x == y, "step {k}: the two runs differ");
    }
}
