//! One controller tick, and one simulated second (1 kHz control, 10 kHz plant).
use criterion::{Criterion, criterion_group, criterion_main};
use haptex_control::design::{DesignKind, DesignOptions, design};
use haptex_control::runtime::{ForceController, SafetyConfig};
use haptex_device::sim::{Device, SensorReading, SimConfig, SimulatedDevice};
use haptex_device::{DeviceParams, HumanParams};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let d = design(
        &DeviceParams::TABLE1,
        &HumanParams::TABLE1,
        &DesignOptions::default(),
        DesignKind::Paper,
    )
    .expect("design");
    let dev = SimulatedDevice::new(
        DeviceParams::TABLE1,
        HumanParams::TABLE1.stiffest(),
        SimConfig::default(),
        1,
    )
    .expect("device");
    let mut ctl =
        ForceController::from_design(&d, None, dev.scale(), SafetyConfig::default()).expect("ctl");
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
            let mut dev = SimulatedDevice::new(
                DeviceParams::TABLE1,
                HumanParams::TABLE1.stiffest(),
                SimConfig::default(),
                1,
            )
            .expect("device");
            let mut ctl =
                ForceController::from_design(&d, None, dev.scale(), SafetyConfig::default())
                    .expect("ctl");
            for i in 0..1000 {
                let r = dev.read().expect("read");
                let u = ctl.tick(&r, 1.0);
                dev.write(u).expect("write");
                let v = if i > 300 { 0.1 } else { 0.0 };
                dev.advance(|_| v);
            }
            black_box(dev.state())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
