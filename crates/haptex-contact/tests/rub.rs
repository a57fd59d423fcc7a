//! Rubbing on the stand: tangential over normal force equals µ = s·MIU (the documented
//! skin scaling applied to the file's MIU) within 2 %.
#![allow(clippy::unwrap_used)]

mod common;

use haptex_contact::{ContactInput, FingertipParams, FrictionParams};
use haptex_fabric::KesKey;

fn rub(name: &str, mmd_on: bool) -> (f64, f64) {
    let p = FingertipParams {
        friction: FrictionParams {
            mmd_on,
            ..FrictionParams::default()
        },
        ..FingertipParams::default()
    };
    let mut ft = common::fingertip(name, p);
    let mu_file = p.friction.skin_scale * common::fabric(name).value(KesKey::Miu);
    let period = ft.friction().profile().period();
    let v = 0.02; // 20 mm/s
    let depth = ft.pad().params().depth_m;
    let press = 300; // ticks pressing before the rub
    let skip = 200; // ticks of the stick → slip transient
    let ticks = press + skip + (2.0 * period / v / 1e-3).round() as usize;
    let (mut sum, mut cnt, mut nsum) = (0.0, 0usize, 0.0);
    for k in 0..ticks {
        let x = if k < press {
            0.0
        } else {
            v * (k - press) as f64 * 1e-3
        };
        let o = ft
            .tick(&ContactInput {
                t_s: k as f64 * 1e-3,
                dt_s: 1e-3,
                bone: [x, 0.0, depth - 0.8e-3],
                normal: common::DOWN,
            })
            .unwrap();
        if k >= press + skip {
            assert!(o.slipping, "{name}: tick {k} sticks");
            sum += o.tangential_n / o.normal_n;
            nsum += o.normal_n;
            cnt += 1;
        }
    }
    assert!(nsum / cnt as f64 > 0.2, "{name}: the press is too light");
    (sum / cnt as f64, mu_file)
}

#[test]
fn steady_rub_ratio_is_mu_within_2_percent() {
    for name in ["kumari2016-denim-a", "royal-target"] {
        for mmd_on in [false, true] {
            let (ratio, mu) = rub(name, mmd_on);
            let e = (ratio / mu - 1.0).abs();
            println!(
                "{name} mmd {mmd_on}: f_t/N = {ratio:.6}, µ = {mu:.6}, error {:.4} %",
                100.0 * e
            );
            assert!(e < 0.02, "{name} mmd {mmd_on}: {ratio} vs {mu}");
        }
    }
}
