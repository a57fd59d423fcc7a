//! The counting allocator sees an allocation (so the no-allocation tests can fail) and
//! counts only the current thread's.

use haptex_testkit::{CountingAlloc, allocations_in};

#[global_allocator]
static A: CountingAlloc = CountingAlloc;

#[test]
fn an_allocation_is_counted_and_another_threads_is_not() {
    let (v, n) = allocations_in(|| std::hint::black_box(vec![1u8; 64]));
    assert_eq!(v.len(), 64);
    assert_eq!(n, 1);
    let ((), n) = allocations_in(|| {
        std::thread::scope(|s| {
            s.spawn(|| std::hint::black_box(vec![0u64; 1000]));
        });
    });
    // Spawning a thread allocates on this thread; the spawned thread's vector does not count.
    let (_, spawn_only) = allocations_in(|| {
        std::thread::scope(|s| {
            s.spawn(|| ());
        })
    });
    assert_eq!(n, spawn_only);
}
