//! One 40 ms LSM step per grid size (a settling cloth, the default solver iterations).
use criterion::{Criterion, criterion_group, criterion_main};
use haptex_cloth::lsm::{Clamp, Cloth, LsmParams};
use haptex_fabric::{Library, Material};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let lib = Library::embedded().expect("library");
    let m = Material::from_fabric(&lib.get("royal-target").expect("fabric"));
    let mut g = c.benchmark_group("lsm_step");
    g.sample_size(10);
    for n in [32usize, 64, 128] {
        let mut cloth =
            Cloth::new(&m, n, 0.2, Clamp::TwoEdges, LsmParams::default()).expect("cloth");
        for _ in 0..5 {
            cloth.step();
        }
        g.bench_function(format!("{n}x{n}"), |b| {
            b.iter(|| {
                cloth.step();
                black_box(cloth.max_sag())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
