//! The whole `haptex design` computation: filter search with feasibility, the paper and
//! auto designs (margins, discrete loops, K_f searches, robustness sweep).
use criterion::{Criterion, criterion_group, criterion_main};
use haptex_control::design::{DesignKind, DesignOptions, design_with_search, ranked_filter_search};
use haptex_device::{DeviceParams, HumanParams};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (d, h, o) = (
        DeviceParams::TABLE1,
        HumanParams::TABLE1,
        DesignOptions::default(),
    );
    let mut g = c.benchmark_group("design");
    g.sample_size(20);
    g.bench_function("paper_and_auto_designs", |b| {
        b.iter(|| {
            let s = ranked_filter_search(&d, &h, &o).expect("search");
            let p = design_with_search(&d, &h, &o, DesignKind::Paper, s.clone()).expect("paper");
            let a = design_with_search(&d, &h, &o, DesignKind::Auto, s).expect("auto");
            black_box((p, a))
        })
    });
    g.bench_function("filter_search_ranked", |b| {
        b.iter(|| black_box(ranked_filter_search(&d, &h, &o).expect("search")))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
