//! The paper design against an independent python-control computation
//! (`scripts/gen_lti_fixtures.py` → `tests/fixtures/design_pc.json`).

use haptex_control::{DesignKind, DesignOptions, design};
use haptex_device::{DeviceParams, HumanParams};
use haptex_testkit::paper_design;
use serde_json::Value;

fn fixture() -> Value {
    serde_json::from_str(include_str!("fixtures/design_pc.json")).expect("fixture parses")
}

fn f(v: &Value, path: &str) -> f64 {
    let mut cur = v;
    for k in path.split('.') {
        cur = &cur[k];
    }
    cur.as_f64()
        .unwrap_or_else(|| panic!("fixture key {path} missing"))
}

/// Checks every row (the quantity, our value or `None` where we found none,
/// python-control's value, the relative tolerance); fails once, naming every row out of
/// tolerance.
fn check_all<S: AsRef<str>>(rows: &[(S, Option<f64>, f64, f64)]) {
    let failures: Vec<String> = rows
        .iter()
        .filter_map(|(what, got, want, tol)| {
            let what = what.as_ref();
            match *got {
                Some(g) if (g - want).abs() <= tol * want.abs().max(1e-12) => None,
                Some(g) => Some(format!(
                    "{what}: got {g}, python-control {want} (rel tol {tol})"
                )),
                None => Some(format!("{what}: got none, python-control {want}")),
            }
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn plant_frequencies_match() {
    let d = paper_design();
    let pc = fixture();
    let p = &d.plant;
    check_all(&[
        ("s_u", Some(p.s_u_hz), f(&pc, "plant.s_u_hz"), 1e-12),
        ("s_g", Some(p.s_g_hz), f(&pc, "plant.s_g_hz"), 1e-12),
        ("s_r", Some(p.s_r_hz), f(&pc, "plant.s_r_hz"), 1e-12),
        (
            "s_u'",
            Some(p.s_u_prime_hz),
            f(&pc, "plant.s_u_prime_hz"),
            1e-12,
        ),
    ]);
}

#[test]
fn velocity_loop_matches() {
    let d = paper_design();
    let pc = fixture();
    let v = &d.velocity_loop;
    let want = |k: &str| f(&pc, &format!("velocity_loop.{k}"));
    check_all(&[
        ("s_p", Some(v.s_p_hz), want("s_p_hz"), 1e-9),
        ("K_v", Some(v.k_v), want("k_v"), 1e-9),
        ("PM_v", v.phase_margin_deg, want("pm_deg"), 1e-7),
        ("GM_v", v.gain_margin_db, want("gm_db"), 1e-7),
        ("crossover_v", v.crossover_hz, want("crossover_hz"), 1e-7),
        ("s_V", v.bandwidth_hz, want("bandwidth_free_hz"), 1e-6),
        (
            "|F_V1(s_r)|",
            Some(-v.attenuation_at_s_r_db),
            want("fv1_attenuation_at_s_r_db"),
            1e-9,
        ),
    ]);
}

#[test]
fn force_loop_matches() {
    let d = paper_design();
    let pc = fixture();
    let fl = &d.force_loop;
    let want = |k: &str| f(&pc, &format!("force_loop.{k}"));
    check_all(&[
        ("PM_f", fl.phase_margin_deg, want("pm_deg"), 1e-7),
        ("GM_f", fl.gain_margin_db, want("gm_db"), 1e-7),
        ("crossover_f", fl.crossover_hz, want("crossover_hz"), 1e-7),
        ("BW_f", fl.bandwidth_hz, want("bandwidth_hz"), 1e-6),
        (
            "static error",
            Some(d.static_error_exact_pct),
            want("static_error_pct"),
            1e-9,
        ),
    ]);
}

#[test]
fn discrete_loops_match() {
    let d = paper_design();
    let pc = fixture();
    // F_V2 sits at Nyquist, so it is discretised by plain Tustin (the fixture's variant).
    let want = |k: &str| {
        f(
            &pc,
            &format!("discrete.variant_f_v2d_tustin_no_prewarp.{k}"),
        )
    };
    let (dv, df) = (&d.discrete.velocity_loop, &d.discrete.force_loop);
    check_all(&[
        (
            "PM_vd",
            dv.phase_margin_deg,
            want("velocity_loop.refined.pm_deg"),
            1e-6,
        ),
        (
            "GM_vd",
            dv.gain_margin_db,
            want("velocity_loop.refined.gm_db"),
            1e-6,
        ),
        (
            "PM_fd",
            df.phase_margin_deg,
            want("force_loop.refined.pm_deg"),
            1e-6,
        ),
        (
            "GM_fd",
            df.gain_margin_db,
            want("force_loop.refined.gm_db"),
            1e-6,
        ),
    ]);
}

#[test]
fn robustness_matches_at_fixture_users() {
    let pc = fixture();
    let dev = DeviceParams::TABLE1;
    let mut rows = Vec::new();
    for p in pc["robustness"].as_array().expect("array") {
        let num = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("fixture key {k}"));
        let k_u = num("k_u");
        // One-user sweep at exactly this K_u (the filters stay at the K_u,max design).
        let mut human = HumanParams::TABLE1;
        human.k_u_min = k_u.min(human.k_u_max);
        let opts = DesignOptions {
            sweep_points: 2,
            sweep_beyond_max: k_u.max(human.k_u_max) / human.k_u_max,
            ..DesignOptions::default()
        };
        let d = design(&dev, &human, &opts, DesignKind::Paper).expect("design");
        let r = if k_u <= human.k_u_max {
            &d.robustness[0]
        } else {
            &d.robustness[1]
        };
        let at = |q: &str| format!("{q} at K_u = {k_u}");
        rows.extend([
            (at("k_u"), Some(r.k_u), k_u, 1e-12),
            (at("PM"), r.phase_margin_deg, num("pm_deg"), 1e-6),
            (at("GM"), r.gain_margin_db, num("gm_db"), 1e-6),
            (at("BW"), r.bandwidth_hz, num("bandwidth_hz"), 1e-5),
        ]);
    }
    check_all(&rows);
}

#[test]
fn discrete_building_blocks_match() {
    use haptex_lti::{Method, c2d};
    let pc = fixture();
    let plant = haptex_device::Plant::new(DeviceParams::TABLE1, HumanParams::TABLE1.stiffest())
        .expect("plant");
    let cmp = |name: &str, got: &[f64], key: &str| {
        let want: Vec<f64> = pc["discrete"][key]
            .as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("num"))
            .collect();
        let off = want.len() - got.len();
        let scale = want.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for (i, g) in got.iter().enumerate() {
            assert!(
                (g - want[i + off]).abs() <= 1e-9 * scale,
                "{name}[{i}]: {g} vs {}",
                want[i + off]
            );
        }
    };
    let p_fd = c2d(&plant.fu_over_fm().expect("tf"), 1e-3, Method::Zoh).expect("zoh");
    cmp("p_fd num", p_fd.num().coeffs(), "p_fd_num");
    cmp("p_fd den", p_fd.den().coeffs(), "p_fd_den");
    let p_xd = c2d(&plant.xm_over_fm().expect("tf"), 1e-3, Method::Zoh).expect("zoh");
    cmp("p_xd num", p_xd.num().coeffs(), "p_xd_num");
    let ff = haptex_lti::filters::lowpass(haptex_lti::Family::Butterworth, 2, plant.s_u_prime())
        .expect("ff")
        .to_tf()
        .expect("tf");
    let ffd = c2d(
        &ff,
        1e-3,
        Method::Tustin {
            prewarp_rad_s: Some(plant.s_u_prime()),
        },
    )
    .expect("c2d");
    cmp("f_fd num", ffd.num().coeffs(), "f_fd_num");
    cmp("f_fd den", ffd.den().coeffs(), "f_fd_den");
}
