//! Benchmarks of the runtime filter and of a margin computation.
use criterion::{Criterion, criterion_group, criterion_main};
use haptex_lti::{Family, Method, SosFilter, c2d, filters, hz_to_rad, margins};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let f = filters::lowpass(Family::Chebyshev1 { ripple_db: 1.0 }, 3, hz_to_rad(59.6))
        .and_then(|z| z.to_tf())
        .and_then(|t| {
            c2d(
                &t,
                1e-3,
                Method::Tustin {
                    prewarp_rad_s: Some(hz_to_rad(59.6)),
                },
            )
        })
        .expect("filter design");
    let mut sos = SosFilter::from_tf(&f).expect("sos");
    let mut x = 0.0_f64;
    c.bench_function("sos_process_cheby1_order3", |b| {
        b.iter(|| {
            x += 1e-3;
            black_box(sos.process(black_box(x.sin())))
        })
    });
    let l = haptex_lti::Tf::new(vec![1.0], vec![1.0, 2.0, 1.0, 0.0]).expect("tf");
    c.bench_function("margins_third_order", |b| b.iter(|| margins(black_box(&l))));
}

criterion_group!(benches, bench);
criterion_main!(benches);
