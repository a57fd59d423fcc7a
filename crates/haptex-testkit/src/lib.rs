//! Test helpers shared by the HAPTEX crates; a dev-dependency only, never linked into the
//! binary.
//!
//! - [`CountingAlloc`]: a global allocator that counts the allocations made by the
//!   current thread, so a test can prove that a real-time step allocates nothing
//!   ([`allocations_in`]), whatever the test harness's other threads do meanwhile.
//! - [`paper_design`]: the paper's design (Table 1, the paper's F_V1 and K_f = 0.52), the
//!   starting point of the controller, runtime and field-test tests.
//! - [`table1_device`], [`controller`] and [`closed_loop_step`]: the simulated device of
//!   Table 1 pressed by the stiffest user, the design's controller on it, and one tick of
//!   the closed loop (what the runtime tests and benchmarks drive).
#![warn(missing_docs)]
#![allow(unsafe_code)] // a GlobalAlloc needs it; the library crates deny unsafe code.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting every allocation and reallocation per thread.
///
/// Install it in a test binary with
/// `#[global_allocator] static A: haptex_testkit::CountingAlloc = haptex_testkit::CountingAlloc;`
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAlloc;

fn count() {
    // `try_with`: the thread-local may already be gone while a thread exits.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a
// thread-local `Cell` with a const initialiser, so touching it never allocates.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `alloc` is passed on unchanged.
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        count();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as for `alloc`; `p` and `l` come from this allocator.
        unsafe { System.realloc(p, l, new_size) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: `p` and `l` come from this allocator.
        unsafe { System.dealloc(p, l) }
    }
}

/// Allocations made so far by the current thread (only counted where [`CountingAlloc`]
/// is the global allocator).
pub fn thread_allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Runs `f` and returns its result with the number of allocations the current thread
/// made meanwhile.
pub fn allocations_in<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = thread_allocations();
    let r = f();
    (r, thread_allocations() - before)
}

/// The paper's design: Table 1, the paper's filters and K_f = 0.52 (`haptex design`).
///
/// # Panics
/// If the default design fails, which the control crate's own tests rule out.
pub fn paper_design() -> haptex_control::design::Design {
    use haptex_control::design::{DesignKind, DesignOptions, design};
    use haptex_device::{DeviceParams, HumanParams};
    #[allow(clippy::expect_used)]
    design(
        &DeviceParams::TABLE1,
        &HumanParams::TABLE1,
        &DesignOptions::default(),
        DesignKind::Paper,
    )
    .expect("the paper's design is feasible")
}

/// The simulated device of Table 1 pressed by the stiffest user of Table 1, with the
/// default sensors and its noise seeded by `seed`.
///
/// # Panics
/// If the simulator rejects Table 1, which the device crate's own tests rule out.
pub fn table1_device(seed: u64) -> haptex_device::sim::SimulatedDevice {
    use haptex_device::sim::{SimConfig, SimulatedDevice};
    use haptex_device::{DeviceParams, HumanParams};
    #[allow(clippy::expect_used)]
    SimulatedDevice::new(
        DeviceParams::TABLE1,
        HumanParams::TABLE1.stiffest(),
        SimConfig::default(),
        seed,
    )
    .expect("Table 1 is a valid device")
}

/// The controller of design `d` (its own K_f, the default safety layer) for the sensors of
/// `dev`.
///
/// # Panics
/// If the controller cannot be built from the design.
pub fn controller(
    d: &haptex_control::design::Design,
    dev: &haptex_device::sim::SimulatedDevice,
) -> haptex_control::runtime::ForceController {
    use haptex_control::runtime::{ForceController, SafetyConfig};
    #[allow(clippy::expect_used)]
    ForceController::from_design(d, None, dev.scale(), SafetyConfig::default())
        .expect("the design gives a controller")
}

/// One tick of the closed loop: read the sensors, run the controller towards `f_des_n`,
/// command the motor, and advance the device while the finger's bone moves at `v_mps`.
/// Allocates nothing itself.
///
/// # Panics
/// If the device refuses the read or the write (a disabled or stopped device).
#[allow(clippy::expect_used)]
pub fn closed_loop_step(
    dev: &mut haptex_device::sim::SimulatedDevice,
    ctl: &mut haptex_control::runtime::ForceController,
    f_des_n: f64,
    v_mps: f64,
) {
    let r = dev.read().expect("read");
    let u = ctl.tick(&r, f_des_n);
    dev.write(u).expect("write");
    dev.advance(|_| v_mps);
}

/// The median, p99 and largest of timing samples (any unit), as benches report them
/// beside criterion's mean: nearest rank on the sorted samples, `None` when empty.
pub fn median_p99_max(samples: &mut [f64]) -> Option<[f64; 3]> {
    if samples.is_empty() {
        return None;
    }
    samples.sort_by(f64::total_cmp);
    let at = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize];
    Some([at(0.5), at(0.99), at(1.0)])
}
