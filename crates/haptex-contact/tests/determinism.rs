//! The same 2 s press and rub twice gives bit-identical outputs.
#![allow(clippy::unwrap_used)]

mod common;

use haptex_contact::FingertipParams;

fn run() -> (Vec<u64>, Vec<u64>) {
    let mut ft = common::fingertip("kumari2016-denim-a", FingertipParams::default());
    let mut bits = Vec::new();
    for k in 0..2000 {
        let o = ft.tick(&common::press_rub(k)).unwrap();
        for v in [
            o.force_n[0],
            o.force_n[1],
            o.force_n[2],
            o.indentation_m,
            o.thickness_m,
            o.area_m2,
            o.mean_pressure_pa,
            o.mu,
            o.residual_m,
        ] {
            bits.push(v.to_bits());
        }
        bits.push(u64::from(o.slipping) | u64::from(o.iterations) << 1);
        if k == 1000 {
            bits.extend(ft.stand().pressure_map().iter().map(|v| v.to_bits()));
        }
    }
    let ev = ft
        .events()
        .events()
        .iter()
        .map(|e| e.t_s.to_bits() ^ e.kind as u64)
        .collect();
    (bits, ev)
}

#[test]
fn press_and_rub_is_bit_deterministic() {
    let (a, ea) = run();
    let (b, eb) = run();
    assert_eq!(a.len(), b.len());
    let first = a.iter().zip(&b).position(|(x, y)| x != y);
    assert_eq!(first, None, "first difference at {first:?}");
    assert_eq!(ea, eb);
    assert!(ea.len() >= 3, "the run has touch and stick/slip events");
}
