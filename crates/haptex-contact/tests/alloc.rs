//! The fingertip tick allocates nothing (events included, within the buffer's capacity).
#![allow(clippy::unwrap_used)]

mod common;

use haptex_contact::FingertipParams;
use haptex_testkit::{CountingAlloc, allocations_in};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn tick_allocates_nothing() {
    let mut ft = common::fingertip("kumari2016-denim-a", FingertipParams::default());
    let inputs: Vec<_> = (0..2000).map(common::press_rub).collect();
    let (slips, n) = allocations_in(|| {
        let mut slips = 0usize;
        for u in &inputs {
            let o = ft.tick(u).unwrap();
            slips += usize::from(o.slipping);
        }
        slips
    });
    assert_eq!(n, 0, "{n} allocations in 2000 ticks");
    // The run did exercise contact, slip and events.
    assert!(slips > 100);
    assert!(ft.events().events().len() >= 3);
}
