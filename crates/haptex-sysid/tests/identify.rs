//! Identification on the simulated device: recovery of the truth, the smoothed ETFE
//! against the exact equations, the CSV round trip, and bad logs.

use haptex_device::sim::{Palm, SimConfig};
use haptex_device::users::population;
use haptex_device::{DeviceParams, Finger, HumanParams, Plant};
use haptex_sysid::log::{Experiment, parse_csv, read_csv, write_csv};
use haptex_sysid::pipeline::{estimates, identify_logs, simulate_sets};
use num_complex::Complex64;

fn users() -> Vec<Finger> {
    population(&HumanParams::TABLE1, 5, 1)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn recovers_device_and_five_users_with_sensor_noise() {
    let dev = DeviceParams::TABLE1;
    let us = users();
    let exp = Experiment::paper(1e-3);
    let logs = simulate_sets(dev, &us, SimConfig::default(), &exp, 3, None).expect("sim");
    let (id, _) = identify_logs(&logs, &dev, (2.0, 150.0)).expect("fit");
    let d = &id.device;
    assert!(
        rel(d.k_t.estimate, dev.k_t) < 0.05,
        "K_t {}",
        d.k_t.estimate
    );
    assert!(
        rel(d.c_m.estimate, dev.c_m) < 0.05,
        "C_m {}",
        d.c_m.estimate
    );
    assert!(
        rel(d.c_g.estimate, dev.c_g) < 0.05,
        "C_g {}",
        d.c_g.estimate
    );
    for (e, u) in id.users.iter().zip(&us) {
        assert!(
            rel(e.k_u.estimate, u.k_u) < 0.05,
            "K_u {} vs {}",
            e.k_u.estimate,
            u.k_u
        );
        assert!(
            rel(e.c_u.estimate, u.c_u) < 0.10,
            "C_u {} vs {}",
            e.c_u.estimate,
            u.c_u
        );
        assert!(
            rel(e.m_u.estimate, u.m_u) < 0.10,
            "M_u {} vs {}",
            e.m_u.estimate,
            u.m_u
        );
        assert!(e.k_u.std_error > 0.0 && e.k_u.std_error.is_finite());
    }
    let p = Plant::new(dev, us[0]).expect("plant");
    let tau = 2.0 * std::f64::consts::PI;
    assert!(rel(id.s_g_hz.estimate, p.s_g() / tau) < 0.02);
    assert!(rel(id.s_r_hz.estimate, p.s_r() / tau) < 0.02);
}

#[test]
fn noise_free_smoothed_etfe_matches_the_exact_equations() {
    let dev = DeviceParams::TABLE1;
    let us = users();
    let sim = SimConfig {
        force_noise_n: 0.0,
        encoder_m_per_count: 1e-13,
        adc_bits: 31,
        force_range_n: 50.0,
        ..SimConfig::default()
    };
    let exp = Experiment::paper(1e-3);
    for u in [us[0], us[2]] {
        let logs = simulate_sets(dev, &[u], sim, &exp, 1, None).expect("sim");
        let e = estimates(&logs[0]);
        let p = Plant::new(dev, u).expect("plant");
        let eq1 = p.xm_over_fm().expect("tf");
        let eq2 = p.fu_over_xm().expect("tf");
        for (est, model, name) in [
            (&e.xm_fm_smoothed, &eq1, "Eq. 1"),
            (&e.fu_xm_smoothed, &eq2, "Eq. 2"),
        ] {
            let b = est.band(2.0, 150.0);
            assert!(b.f_hz.len() > 100);
            for (f, g) in b.f_hz.iter().zip(&b.g) {
                let m = model.freq(2.0 * std::f64::consts::PI * f);
                let r: Complex64 = g / m;
                let db = 20.0 * r.norm().log10();
                let deg = r.arg().to_degrees();
                assert!(
                    db.abs() < 1.0 && deg.abs() < 5.0,
                    "{name} at {f:.2} Hz: {db:.3} dB, {deg:.2} deg"
                );
            }
        }
    }
}

#[test]
fn csv_round_trip_gives_the_same_identification() {
    let dev = DeviceParams::TABLE1;
    let us = &users()[..2];
    let exp = Experiment::paper(1e-3);
    let logs = simulate_sets(dev, us, SimConfig::default(), &exp, 5, None).expect("sim");
    let (a, _) = identify_logs(&logs, &dev, (2.0, 150.0)).expect("fit");
    let dir = std::env::temp_dir().join(format!("haptex-sysid-rt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let mut back = Vec::new();
    for (i, l) in logs.iter().enumerate() {
        let p = dir.join(format!("log{i}.csv"));
        write_csv(l, &p).expect("write");
        let r = read_csv(&p, (2.0, 150.0)).expect("read");
        assert_eq!(
            r.period_samples, l.period_samples,
            "the PRBS period is recognised"
        );
        back.push(r);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (b, _) = identify_logs(&back, &dev, (2.0, 150.0)).expect("fit");
    for (x, y) in [
        (a.device.k_t.estimate, b.device.k_t.estimate),
        (a.device.c_m.estimate, b.device.c_m.estimate),
        (a.device.c_g.estimate, b.device.c_g.estimate),
        (a.users[1].k_u.estimate, b.users[1].k_u.estimate),
        (a.users[1].m_u.estimate, b.users[1].m_u.estimate),
    ] {
        assert!(rel(x, y) < 1e-9, "{x} vs {y}");
    }
}

fn good_rows(n: usize) -> Vec<String> {
    let p = haptex_sysid::Prbs {
        order: 10,
        divider: 2,
        low: 0.0,
        high: 8.0,
    };
    let u = p.signal(n / p.period_samples() + 1);
    (0..n)
        .map(|k| {
            format!(
                "{},{},{},{}",
                k as f64 * 1e-3,
                u[k],
                1e-3 * u[k],
                0.5 * u[k]
            )
        })
        .collect()
}

fn csv(header: &str, rows: &[String]) -> String {
    let mut s = String::from(header);
    s.push('\n');
    for r in rows {
        s.push_str(r);
        s.push('\n');
    }
    s
}

#[test]
fn bad_logs_fail_with_a_named_reason() {
    let band = (2.0, 150.0);
    let h = "t_s,f_m_n,x_m_m,f_u_n";
    let rows = good_rows(5000);
    assert!(parse_csv(&csv(h, &rows), "ok.csv", band).is_ok());
    // Missing column.
    let e = parse_csv(&csv("t_s,f_m_n,x_m_m", &rows), "a.csv", band).expect_err("missing");
    assert!(
        e.to_string().contains("f_u_n") && e.to_string().contains("a.csv"),
        "{e}"
    );
    // NaN on data row 11 (line 12 of the file).
    let mut r = rows.clone();
    r[10] = "0.01,NaN,0.0,0.0".into();
    let e = parse_csv(&csv(h, &r), "b.csv", band).expect_err("nan");
    assert!(
        e.to_string().contains("line 12") && e.to_string().contains("f_m_n"),
        "{e}"
    );
    // Garbage text.
    let mut r = rows.clone();
    r[20] = "0.02,abc,0.0,0.0".into();
    let e = parse_csv(&csv(h, &r), "c.csv", band).expect_err("text");
    assert!(
        e.to_string().contains("line 22") && e.to_string().contains("\"abc\""),
        "{e}"
    );
    // Non-uniform sampling at data row 101.
    let mut r = rows.clone();
    for (k, row) in r.iter_mut().enumerate().skip(100) {
        let rest: Vec<&str> = row.splitn(2, ',').collect();
        *row = format!("{},{}", k as f64 * 1e-3 + 5e-4, rest[1]);
    }
    let e = parse_csv(&csv(h, &r), "d.csv", band).expect_err("jitter");
    assert!(
        e.to_string().contains("line 102") && e.to_string().contains("uniform"),
        "{e}"
    );
    // Too few samples.
    let e = parse_csv(&csv(h, &rows[..1000]), "e.csv", band).expect_err("short");
    assert!(e.to_string().contains("1000 samples"), "{e}");
    // No excitation: constant force.
    let flat: Vec<String> = (0..5000)
        .map(|k| format!("{},4,0.04,4", k as f64 * 1e-3))
        .collect();
    let e = parse_csv(&csv(h, &flat), "f.csv", band).expect_err("flat");
    assert!(e.to_string().contains("constant"), "{e}");
    // No excitation in the band: a slow sine.
    let slow: Vec<String> = (0..8192)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let u = 4.0 + 4.0 * (2.0 * std::f64::consts::PI * 1.0 * t).sin();
            format!("{t},{u},{},{}", 1e-3 * u, 0.5 * u)
        })
        .collect();
    let e = parse_csv(&csv(h, &slow), "g.csv", band).expect_err("slow");
    assert!(e.to_string().contains("below its peak"), "{e}");
}

#[test]
fn palm_mode_with_a_restricted_band_still_finds_the_device() {
    let dev = DeviceParams::TABLE1;
    let us = &users()[..3];
    let exp = Experiment::paper(1e-3);
    let logs = simulate_sets(
        dev,
        us,
        SimConfig::default(),
        &exp,
        2,
        Some(Palm::default()),
    )
    .expect("sim");
    let (id, _) = identify_logs(&logs, &dev, (12.0, 150.0)).expect("fit");
    assert!(
        rel(id.device.k_t.estimate, dev.k_t) < 0.05,
        "K_t {}",
        id.device.k_t.estimate
    );
    let tau = 2.0 * std::f64::consts::PI;
    let p = Plant::new(dev, us[0]).expect("plant");
    assert!(rel(id.s_g_hz.estimate, p.s_g() / tau) < 0.02);
}
