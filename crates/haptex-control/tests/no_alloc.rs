//! One controller tick allocates nothing (checked with a counting global allocator).

use haptex_testkit::{
    CountingAlloc, allocations_in, closed_loop_step, controller, paper_design, table1_device,
};

#[global_allocator]
static A: CountingAlloc = CountingAlloc;

#[test]
fn tick_and_device_step_do_not_allocate() {
    let d = paper_design();
    let mut dev = table1_device(1);
    let mut c = controller(&d, &dev);
    // Warm up (the event log is preallocated; engage/ramp events are pushed in place).
    for _ in 0..10 {
        closed_loop_step(&mut dev, &mut c, 1.0, 0.0);
    }
    let ((), n) = allocations_in(|| {
        for k in 0..2000 {
            let v = if k > 500 { 0.1 } else { 0.0 };
            closed_loop_step(&mut dev, &mut c, 1.0, v);
        }
    });
    assert_eq!(n, 0, "the loop allocated");
}
