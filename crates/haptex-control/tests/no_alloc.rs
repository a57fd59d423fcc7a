//! One controller tick allocates nothing (checked with a counting global allocator).

use haptex_control::runtime::{ForceController, SafetyConfig};
use haptex_device::sim::{Device, SimConfig, SimulatedDevice};
use haptex_device::{DeviceParams, HumanParams};
use haptex_testkit::{CountingAlloc, allocations_in, paper_design};

#[global_allocator]
static A: CountingAlloc = CountingAlloc;

#[test]
fn tick_and_device_step_do_not_allocate() {
    let d = paper_design();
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
    let ((), n) = allocations_in(|| {
        for k in 0..2000 {
            let r = dev.read().expect("read");
            let u = c.tick(&r, 1.0);
            dev.write(u).expect("write");
            let v = if k > 500 { 0.1 } else { 0.0 };
            dev.advance(|_| v);
        }
    });
    assert_eq!(n, 0, "the loop allocated");
}
