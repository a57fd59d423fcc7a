//! Identification on the simulated device: recovery of the truth, the smoothed ETFE
//! against the exact equations, the CSV round trip, and bad logs.

use haptex_device::sim::{Palm, SimConfig};
use haptex_device::users::population;
use haptex_device::{DeviceParams, Finger, HumanParams, Plant};
use haptex_sysid::log::{Experiment, Log, parse_csv, read_csv, write_csv};
use haptex_sysid::pipeline::{estimates, identify_logs, simulate_sets};
use num_complex::Complex64;

fn users() -> Vec<Finger> {
    population(&HumanParams::TABLE1, 5, 1)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The paper's experiment on the simulated Table 1 device with default sensors, one log
/// per user.
fn simulate(users: &[Finger], seed: u64, palm: Option<Palm>) -> Vec<Log> {
    let exp = Experiment::paper(1e-3);
    simulate_sets(
        DeviceParams::TABLE1,
        users,
        SimConfig::default(),
        &exp,
        seed,
        palm,
    )
    .expect("sim")
}

/// Checks every row (the parameter, its estimate, the truth, the relative tolerance);
/// fails once, naming every row out of tolerance.
fn check_recovered<S: AsRef<str>>(rows: &[(S, f64, f64, f64)]) {
    let failures: Vec<String> = rows
        .iter()
        .filter_map(|(what, got, truth, tol)| {
            let what = what.as_ref();
            let ok = rel(*got, *truth) < *tol;
            (!ok).then(|| format!("{what}: {got} vs {truth} (rel tol {tol})"))
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn recovers_device_and_five_users_with_sensor_noise() {
    let dev = DeviceParams::TABLE1;
    let us = users();
    let logs = simulate(&us, 3, None);
    let (id, _) = identify_logs(&logs, &dev, (2.0, 150.0)).expect("fit");
    let d = &id.device;
    let p = Plant::new(dev, us[0]).expect("plant");
    let tau = 2.0 * std::f64::consts::PI;
    let mut rows = vec![
        ("K_t".to_string(), d.k_t.estimate, dev.k_t, 0.05),
        ("C_m".into(), d.c_m.estimate, dev.c_m, 0.05),
        ("C_g".into(), d.c_g.estimate, dev.c_g, 0.05),
        ("s_g".into(), id.s_g_hz.estimate, p.s_g() / tau, 0.02),
        ("s_r".into(), id.s_r_hz.estimate, p.s_r() / tau, 0.02),
    ];
    for (i, (e, u)) in id.users.iter().zip(&us).enumerate() {
        rows.extend([
            (format!("user {i} K_u"), e.k_u.estimate, u.k_u, 0.05),
            (format!("user {i} C_u"), e.c_u.estimate, u.c_u, 0.10),
            (format!("user {i} M_u"), e.m_u.estimate, u.m_u, 0.10),
        ]);
        assert!(e.k_u.std_error > 0.0 && e.k_u.std_error.is_finite());
    }
    check_recovered(&rows);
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
    let logs = simulate(&users()[..2], 5, None);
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
    // Each bad log fails with a message naming all of `needles`.
    let fails_naming = |header: &str, rows: &[String], file: &str, needles: &[&str]| {
        let e = parse_csv(&csv(header, rows), file, band).expect_err(file);
        let e = e.to_string();
        assert!(needles.iter().all(|n| e.contains(n)), "{e}");
    };
    let with_row = |i: usize, row: &str| {
        let mut r = rows.clone();
        r[i] = row.into();
        r
    };
    fails_naming("t_s,f_m_n,x_m_m", &rows, "a.csv", &["f_u_n", "a.csv"]); // missing column
    // NaN on data row 11 (line 12 of the file), garbage text on row 21.
    let nan = with_row(10, "0.01,NaN,0.0,0.0");
    fails_naming(h, &nan, "b.csv", &["line 12", "f_m_n"]);
    let text = with_row(20, "0.02,abc,0.0,0.0");
    fails_naming(h, &text, "c.csv", &["line 22", "\"abc\""]);
    // Non-uniform sampling at data row 101.
    let mut r = rows.clone();
    for (k, row) in r.iter_mut().enumerate().skip(100) {
        let rest: Vec<&str> = row.splitn(2, ',').collect();
        *row = format!("{},{}", k as f64 * 1e-3 + 5e-4, rest[1]);
    }
    fails_naming(h, &r, "d.csv", &["line 102", "uniform"]);
    fails_naming(h, &rows[..1000], "e.csv", &["1000 samples"]); // too few samples
    // No excitation: constant force.
    let flat: Vec<String> = (0..5000)
        .map(|k| format!("{},4,0.04,4", k as f64 * 1e-3))
        .collect();
    fails_naming(h, &flat, "f.csv", &["constant"]);
    // No excitation in the band: a slow sine.
    let slow: Vec<String> = (0..8192)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let u = 4.0 + 4.0 * (2.0 * std::f64::consts::PI * 1.0 * t).sin();
            format!("{t},{u},{},{}", 1e-3 * u, 0.5 * u)
        })
        .collect();
    fails_naming(h, &slow, "g.csv", &["below its peak"]);
}

#[test]
fn palm_mode_with_a_restricted_band_still_finds_the_device() {
    let dev = DeviceParams::TABLE1;
    let us = &users()[..3];
    let logs = simulate(us, 2, Some(Palm::default()));
    let (id, _) = identify_logs(&logs, &dev, (12.0, 150.0)).expect("fit");
    let tau = 2.0 * std::f64::consts::PI;
    let p = Plant::new(dev, us[0]).expect("plant");
    check_recovered(&[
        ("K_t", id.device.k_t.estimate, dev.k_t, 0.05),
        ("s_g", id.s_g_hz.estimate, p.s_g() / tau, 0.02),
    ]);
}
