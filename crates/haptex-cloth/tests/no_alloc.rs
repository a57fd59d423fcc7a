//! One LSM step allocates nothing (checked with a counting global allocator): the LSM
//! thread runs next to the haptic threads and must not take the allocator's locks.
#![allow(unsafe_code)] // a GlobalAlloc needs it; the library crates deny unsafe code.

use haptex_cloth::lsm::{Clamp, Cloth};
use haptex_cloth::{Library, Material};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn a_step_does_not_allocate() {
    let lib = Library::embedded().expect("library");
    let m = Material::from_fabric(&lib.get("royal-target").expect("fabric"));
    let mut c = Cloth::new(&m, 24, 0.2, Clamp::TwoEdges, 0.04).expect("cloth");
    c.step();
    let node = c.node(12, 12).expect("node");
    c.set_force(node, [0.0, 0.0, -0.05]).expect("force");
    let before = ALLOCS.load(Ordering::SeqCst);
    for _ in 0..5 {
        c.step();
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "allocations during five steps");
    assert!(c.max_sag() > 1e-4);
}
