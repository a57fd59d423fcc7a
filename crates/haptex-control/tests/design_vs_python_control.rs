//! The paper design against an independent python-control computation
//! (`scripts/gen_lti_fixtures.py` → `tests/fixtures/design_pc.json`).

use haptex_control::{DesignKind, DesignOptions, design};
use haptex_device::{DeviceParams, HumanParams};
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

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-12),
        "{what}: got {got}, python-control {want} (rel tol {tol})"
    );
}

fn paper_design() -> haptex_control::Design {
    design(
        &DeviceParams::TABLE1,
        &HumanParams::TABLE1,
        &DesignOptions::default(),
        DesignKind::Paper,
    )
    .expect("design")
}

#[test]
fn plant_frequencies_match() {
    let d = paper_design();
    let pc = fixture();
    close("s_u", d.plant.s_u_hz, f(&pc, "plant.s_u_hz"), 1e-12);
    close("s_g", d.plant.s_g_hz, f(&pc, "plant.s_g_hz"), 1e-12);
    close("s_r", d.plant.s_r_hz, f(&pc, "plant.s_r_hz"), 1e-12);
    close(
        "s_u'",
        d.plant.s_u_prime_hz,
        f(&pc, "plant.s_u_prime_hz"),
        1e-12,
    );
}

#[test]
fn velocity_loop_matches() {
    let d = paper_design();
    let pc = fixture();
    let v = &d.velocity_loop;
    close("s_p", v.s_p_hz, f(&pc, "velocity_loop.s_p_hz"), 1e-9);
    close("K_v", v.k_v, f(&pc, "velocity_loop.k_v"), 1e-9);
    close(
        "PM_v",
        v.phase_margin_deg.expect("pm"),
        f(&pc, "velocity_loop.pm_deg"),
        1e-7,
    );
    close(
        "GM_v",
        v.gain_margin_db.expect("gm"),
        f(&pc, "velocity_loop.gm_db"),
        1e-7,
    );
    close(
        "crossover_v",
        v.crossover_hz.expect("wc"),
        f(&pc, "velocity_loop.crossover_hz"),
        1e-7,
    );
    close(
        "s_V",
        v.bandwidth_hz.expect("bw"),
        f(&pc, "velocity_loop.bandwidth_free_hz"),
        1e-6,
    );
    close(
        "|F_V1(s_r)|",
        -v.attenuation_at_s_r_db,
        f(&pc, "velocity_loop.fv1_attenuation_at_s_r_db"),
        1e-9,
    );
}

#[test]
fn force_loop_matches() {
    let d = paper_design();
    let pc = fixture();
    let fl = &d.force_loop;
    close(
        "PM_f",
        fl.phase_margin_deg.expect("pm"),
        f(&pc, "force_loop.pm_deg"),
        1e-7,
    );
    close(
        "GM_f",
        fl.gain_margin_db.expect("gm"),
        f(&pc, "force_loop.gm_db"),
        1e-7,
    );
    close(
        "crossover_f",
        fl.crossover_hz.expect("wc"),
        f(&pc, "force_loop.crossover_hz"),
        1e-7,
    );
    close(
        "BW_f",
        fl.bandwidth_hz.expect("bw"),
        f(&pc, "force_loop.bandwidth_hz"),
        1e-6,
    );
    close(
        "static error",
        d.static_error_exact_pct,
        f(&pc, "force_loop.static_error_pct"),
        1e-9,
    );
}

#[test]
fn discrete_loops_match() {
    let d = paper_design();
    let pc = fixture();
    // F_V2 sits at Nyquist, so it is discretised by plain Tustin (the fixture's variant).
    let var = "discrete.variant_f_v2d_tustin_no_prewarp";
    let dv = &d.discrete.velocity_loop;
    let df = &d.discrete.force_loop;
    close(
        "PM_vd",
        dv.phase_margin_deg.expect("pm"),
        f(&pc, &format!("{var}.velocity_loop.refined.pm_deg")),
        1e-6,
    );
    close(
        "GM_vd",
        dv.gain_margin_db.expect("gm"),
        f(&pc, &format!("{var}.velocity_loop.refined.gm_db")),
        1e-6,
    );
    close(
        "PM_fd",
        df.phase_margin_deg.expect("pm"),
        f(&pc, &format!("{var}.force_loop.refined.pm_deg")),
        1e-6,
    );
    close(
        "GM_fd",
        df.gain_margin_db.expect("gm"),
        f(&pc, &format!("{var}.force_loop.refined.gm_db")),
        1e-6,
    );
}

#[test]
fn robustness_matches_at_fixture_users() {
    let pc = fixture();
    let dev = DeviceParams::TABLE1;
    for p in pc["robustness"].as_array().expect("array") {
        let k_u = p["k_u"].as_f64().expect("k_u");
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
        close("k_u", r.k_u, k_u, 1e-12);
        close(
            "PM",
            r.phase_margin_deg.expect("pm"),
            p["pm_deg"].as_f64().expect("pm"),
            1e-6,
        );
        close(
            "GM",
            r.gain_margin_db.expect("gm"),
            p["gm_db"].as_f64().expect("gm"),
            1e-6,
        );
        close(
            "BW",
            r.bandwidth_hz.expect("bw"),
            p["bandwidth_hz"].as_f64().expect("bw"),
            1e-5,
        );
    }
}

#[test]
fn discrete_building_blocks_match() {
    use haptex_lti::{Method, c2d, hz_to_rad};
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
    let _ = hz_to_rad(1.0);
}
