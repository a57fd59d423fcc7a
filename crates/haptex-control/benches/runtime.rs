//! One controller tick, and one simulated second (1 kHz control, 10 kHz plant).
use criterion::{Criterion, criterion_group, criterion_main};
use haptex_device::sim::SensorReading;
use haptex_testkit::{closed_loop_step, controller, paper_design, table1_device};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let d = paper_design();
    let mut ctl = controller(&d, &table1_device(1));
    let mut k: i64 = 0;
    c.bench_function("controller_tick", |b| {
        b.iter(|| {
            k += 1;
            let r = SensorReading {
                t_s: k as f64 * 1e-3,
                encoder_counts: (k % 97) * 3,
                force_adc: 1600 + (k % 13) as i32,
                force_n: 0.98 + (k % 13) as f64 * 6e-4,
            };
            black_box(ctl.tick(black_box(&r), 1.0))
        })
    });
    c.bench_function("simulated_second_with_controller", |b| {
        b.iter(|| {
            let mut dev = table1_device(1);
            let mut ctl = controller(&d, &dev);
            for i in 0..1000 {
                let v = if i > 300 { 0.1 } else { 0.0 };
                closed_loop_step(&mut dev, &mut ctl, 1.0, v);
            }
            black_box(dev.state())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
