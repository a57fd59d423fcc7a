//! One tick of one fingertip pressing and rubbing on the stand.

use criterion::{Criterion, criterion_group, criterion_main};
use haptex_contact::{ContactInput, Fingertip, FingertipParams};
use haptex_fabric::Library;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let lib = Library::embedded().unwrap_or_else(|e| panic!("{e}"));
    let fabric = lib
        .get("kumari2016-denim-a")
        .unwrap_or_else(|e| panic!("{e}"));
    let mut ft =
        Fingertip::new(FingertipParams::default(), &fabric).unwrap_or_else(|e| panic!("{e}"));
    let mut k = 0u64;
    c.bench_function("fingertip_tick_press_rub", |b| {
        b.iter(|| {
            // A 2 s press-and-rub cycle: bone 4.6–5.6 mm above the stand, rubbing ±10 mm.
            let t = (k % 2000) as f64 * 1e-3;
            k += 1;
            let ph = std::f64::consts::TAU * t / 2.0;
            let u = ContactInput {
                t_s: t,
                dt_s: 1e-3,
                bone: [0.01 * ph.sin(), 0.0, 5.1e-3 - 0.5e-3 * ph.cos()],
                normal: [0.0, 0.0, -1.0],
            };
            black_box(ft.tick(black_box(&u)))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
