//! One controller tick allocates nothing (checked with a counting global allocator).
#![allow(unsafe_code)] // a GlobalAlloc needs it; the library crates deny unsafe code.

use haptex_control::design::{DesignKind, DesignOptions, design};
use haptex_control::runtime::{ForceController, SafetyConfig};
use haptex_device::sim::{Device, SimConfig, SimulatedDevice};
use haptex_device::{DeviceParams, HumanParams};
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
fn tick_and_device_step_do_not_allocate() {
    let d = design(
        &DeviceParams::TABLE1,
        &HumanParams::TABLE1,
        &DesignOptions::default(),
        DesignKind::Paper,
    )
    .expect("design");
    let mut dev = SimulatedDevice::new(
        DeviceParams::TABLE1,
        HumanParams::TABLE1.stiffest(),
        SimConfig::default(),
        1,
    )
    .expect("device");
    let mut c =
        ForceController::from_design(&d, None, dev.scale(), SafetyConfig::default()).expect("ctl");
    // Warm up (the event log is preallocated; engage/ramp events are pushed in place).
    for _ in 0..10 {
        let r = dev.read().expect("read");
        let u = c.tick(&r, 1.0);
        dev.write(u).expect("write");
        dev.advance(|_| 0.0);
    }
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..2000 {
        let r = dev.read().expect("read");
        let u = c.tick(&r, 1.0);
        dev.write(u).expect("write");
        let v = if k > 500 { 0.1 } else { 0.0 };
        dev.advance(|_| v);
    }
    assert_eq!(
        ALLOCS.load(Ordering::SeqCst) - before,
        0,
        "the loop allocated"
    );
}
