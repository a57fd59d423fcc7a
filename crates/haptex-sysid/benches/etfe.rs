//! Smoothed ETFE on 2^20 samples; the whole default identification (five simulated users).
use criterion::{Criterion, criterion_group, criterion_main};
use haptex_device::sim::SimConfig;
use haptex_device::users::population;
use haptex_device::{DeviceParams, HumanParams};
use haptex_sysid::log::Experiment;
use haptex_sysid::pipeline::{identify_logs, simulate_sets};
use haptex_sysid::spectral::etfe_smoothed;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let n = 1 << 20;
    let p = haptex_sysid::Prbs {
        order: 10,
        divider: 2,
        low: 0.0,
        high: 8.0,
    };
    let mut u = p.signal(n / p.period_samples() + 1);
    u.truncate(n);
    // A two-pole response as output.
    let mut y = vec![0.0; n];
    for k in 2..n {
        y[k] = 1.6 * y[k - 1] - 0.68 * y[k - 2] + 0.05 * u[k - 1];
    }
    let mut g = c.benchmark_group("sysid");
    g.sample_size(10);
    g.bench_function("etfe_smoothed_2e20_samples_hamming_65_bins", |b| {
        b.iter(|| black_box(etfe_smoothed(black_box(&u), black_box(&y), 1e-3, 32)))
    });
    g.bench_function("identify_default_five_users", |b| {
        b.iter(|| {
            let users = population(&HumanParams::TABLE1, 5, 1);
            let exp = Experiment::paper(1e-3);
            let logs = simulate_sets(
                DeviceParams::TABLE1,
                &users,
                SimConfig::default(),
                &exp,
                1,
                None,
            )
            .expect("sim");
            black_box(identify_logs(&logs, &DeviceParams::TABLE1, (2.0, 150.0)).expect("fit"))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
