//! One LSM step allocates nothing (checked with a counting global allocator): the LSM
//! thread runs next to the haptic threads and must not take the allocator's locks.

use haptex_cloth::lsm::{Clamp, Cloth, LsmParams};
use haptex_fabric::{Library, Material};
use haptex_testkit::{CountingAlloc, allocations_in};

#[global_allocator]
static A: CountingAlloc = CountingAlloc;

#[test]
fn a_step_does_not_allocate() {
    let lib = Library::embedded().expect("library");
    let m = Material::from_fabric(&lib.get("royal-target").expect("fabric"));
    let mut c = Cloth::new(&m, 24, 0.2, Clamp::TwoEdges, LsmParams::default()).expect("cloth");
    c.step();
    let node = c.node(12, 12).expect("node");
    c.set_force(node, [0.0, 0.0, -0.05]).expect("force");
    let ((), n) = allocations_in(|| {
        for _ in 0..5 {
            c.step();
        }
    });
    assert_eq!(n, 0, "allocations during five steps");
    assert!(c.max_sag() > 1e-4);
}
