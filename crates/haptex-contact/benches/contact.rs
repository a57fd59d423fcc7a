//! One tick of one fingertip pressing and rubbing on the stand: criterion's estimate,
//! then the median and p99 of 200 000 individually timed ticks (criterion reports no
//! percentiles).

use criterion::{Criterion, criterion_group};
use haptex_contact::{ContactInput, Fingertip, FingertipParams};
use haptex_fabric::Library;
use std::hint::black_box;
use std::time::Instant;

fn fingertip() -> Fingertip {
    let lib = Library::embedded().unwrap_or_else(|e| panic!("{e}"));
    let fabric = lib
        .get("kumari2016-denim-a")
        .unwrap_or_else(|e| panic!("{e}"));
    Fingertip::new(FingertipParams::default(), &fabric).unwrap_or_else(|e| panic!("{e}"))
}

/// A 2 s press-and-rub cycle: bone 4.6–5.6 mm above the stand, rubbing ±10 mm.
fn input(k: u64) -> ContactInput {
    let t = (k % 2000) as f64 * 1e-3;
    let ph = std::f64::consts::TAU * t / 2.0;
    ContactInput {
        t_s: k as f64 * 1e-3,
        dt_s: 1e-3,
        bone: [0.01 * ph.sin(), 0.0, 5.1e-3 - 0.5e-3 * ph.cos()],
        normal: [0.0, 0.0, -1.0],
    }
}

fn bench(c: &mut Criterion) {
    let mut ft = fingertip();
    let mut k = 0u64;
    c.bench_function("fingertip_tick_press_rub", |b| {
        b.iter(|| {
            k += 1;
            if k.is_multiple_of(100_000) {
                ft.clear_events();
            }
            black_box(ft.tick(black_box(&input(k))))
        })
    });
}

fn percentiles() {
    let mut ft = fingertip();
    let n = 200_000u64;
    let mut ns = Vec::with_capacity(n as usize);
    for k in 0..n {
        let u = input(k);
        let t0 = Instant::now();
        let o = ft.tick(black_box(&u));
        ns.push(t0.elapsed().as_nanos() as f64);
        black_box(o).ok();
        if k.is_multiple_of(100_000) {
            ft.clear_events();
        }
    }
    let Some([med, p99, max]) = haptex_testkit::median_p99_max(&mut ns) else {
        return;
    };
    println!(
        "fingertip tick over {n} ticks: median {:.3} µs, p99 {:.3} µs, max {:.3} µs",
        med / 1e3,
        p99 / 1e3,
        max / 1e3
    );
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    percentiles();
}
