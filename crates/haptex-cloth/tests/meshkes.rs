//! Virtual KES-F tests on the large-scale model's mesh recover the fabric's parameters.

use haptex_fabric::{Direction, KesKey, Library, Material};

#[test]
fn mesh_kes_tests_recover_the_input() {
    // The LSM's mesh against the KES-F values: tensile within 5 %, shear (G, 2HG, 2HG5)
    // and pure bending (B, 2HB) within 10 %; the Peirce bending
    // length on the mesh approaches (B̄/W)^(1/3) under refinement and is within 10 % at
    // 21² (the material-level test above holds the elastica within 10 % too).
    let lib = Library::embedded().expect("lib");
    // pink-ribbon-brown bends 3.6 times more stiffly along weft than along warp.
    for name in ["royal-target", "kumari2016-denim-a", "pink-ribbon-brown"] {
        let f = lib.get(name).expect("fabric");
        let (params, _) = haptex_cloth::meshkes::run(&f, 9).expect("mesh tests");
        for (k, r) in &params {
            if k.contains("bending_length") {
                continue;
            }
            // The tolerances: tensile 5 %, shear and bending 10 %.
            let tol = if k.contains("mesh.G") || k.contains("mesh.2H") || k.contains("mesh.B") {
                0.10
            } else {
                0.05
            };
            assert!(
                r.rel_err.abs() < tol,
                "{name} {k}: measured {} recovered {} ({:+.2} %)",
                r.measured,
                r.recovered,
                100.0 * r.rel_err
            );
        }
    }
    let f = lib.get("royal-target").expect("fabric");
    let m = Material::from_fabric(&f);
    let c_kes = (f.warp(KesKey::B) / (f.value(KesKey::W) * 1e-3)).cbrt() / 100.0;
    let err = |n: usize| {
        (haptex_cloth::meshkes::bending_length(&m, Direction::Warp, n).expect("cantilever") / c_kes
            - 1.0)
            .abs()
    };
    let (coarse, fine) = (err(11), err(21));
    assert!(
        fine < coarse && fine < 0.10,
        "mesh bending length error {coarse} at 11², {fine} at 21²"
    );
}
