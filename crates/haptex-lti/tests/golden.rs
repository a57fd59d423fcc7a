//! Golden tests against scipy / python-control (fixtures made by
//! `scripts/gen_lti_fixtures.py`; see the `generator` key of each file for versions).

use haptex_lti::filters::{self, BesselNorm, Family};
use haptex_lti::freq::{bandwidth, bode, margins};
use haptex_lti::{Complex64, Method, Poly, SosFilter, Tf, c2d, step_response};
use serde_json::Value;

fn load(text: &str) -> Vec<Value> {
    let v: Value = serde_json::from_str(text).expect("fixture parses");
    v["cases"].as_array().expect("cases").clone()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("expected an array, got {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

fn opt(v: &Value) -> Option<f64> {
    v.as_f64()
}

fn complex(re: &Value, im: &Value) -> Vec<Complex64> {
    nums(re)
        .into_iter()
        .zip(nums(im))
        .map(|(a, b)| Complex64::new(a, b))
        .collect()
}

/// Match two multisets of complex numbers greedily and return the worst relative error.
fn root_error(got: &[Complex64], want: &[Complex64]) -> f64 {
    assert_eq!(got.len(), want.len(), "root count: {got:?} vs {want:?}");
    let mut used = vec![false; got.len()];
    let mut worst: f64 = 0.0;
    for w in want {
        let (j, d) = got
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, g)| (j, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a partner");
        used[j] = true;
        worst = worst.max(d / w.norm().max(1.0));
    }
    worst
}

fn close(what: &str, got: f64, want: f64, rtol: f64, atol: f64) {
    assert!(
        (got - want).abs() <= atol + rtol * want.abs(),
        "{what}: got {got}, reference {want}"
    );
}

fn coeffs_close(what: &str, got: &[f64], want: &[f64], rtol: f64) {
    // Compare right-aligned (leading zeros may be trimmed on our side).
    let scale = want.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let off = want.len() as isize - got.len() as isize;
    for (i, w) in want.iter().enumerate() {
        let gi = i as isize - off;
        let g = if gi >= 0 { got[gi as usize] } else { 0.0 };
        assert!(
            (g - w).abs() <= rtol * scale,
            "{what}[{i}]: got {g}, reference {w} (got {got:?}, want {want:?})"
        );
    }
}

fn family_of(c: &Value) -> Family {
    let rp = c["rp_db"].as_f64();
    let rs = c["rs_db"].as_f64();
    match c["family"].as_str().expect("family") {
        "butter" => Family::Butterworth,
        "cheby1" => Family::Chebyshev1 {
            ripple_db: rp.expect("rp"),
        },
        "cheby2" => Family::Chebyshev2 {
            stop_db: rs.expect("rs"),
        },
        "bessel" => Family::Bessel {
            norm: match c["bessel_norm"].as_str().expect("norm") {
                "phase" => BesselNorm::Phase,
                "mag" => BesselNorm::Mag,
                _ => BesselNorm::Delay,
            },
        },
        "ellip" => Family::Elliptic {
            ripple_db: rp.expect("rp"),
            stop_db: rs.expect("rs"),
        },
        other => panic!("unknown family {other}"),
    }
}

#[test]
fn filter_designs_match_scipy() {
    let cases = load(include_str!("fixtures/filters.json"));
    assert!(cases.len() >= 100);
    for c in &cases {
        let fam = family_of(c);
        let n = c["order"].as_u64().expect("order") as usize;
        let wn = c["wn"].as_f64().expect("wn");
        let label = format!("{fam:?} N={n} wn={wn}");
        let z = filters::lowpass(fam, n, wn).expect("design");
        let pe = root_error(&z.poles, &complex(&c["p_re"], &c["p_im"]));
        assert!(pe < 1e-9, "{label}: poles off by {pe}");
        let ze = root_error(&z.zeros, &complex(&c["z_re"], &c["z_im"]));
        assert!(ze < 1e-9, "{label}: zeros off by {ze}");
        close(
            &format!("{label} gain"),
            z.gain,
            c["k"].as_f64().expect("k"),
            1e-9,
            0.0,
        );
        let tf = z.to_tf().expect("tf");
        coeffs_close(
            &format!("{label} b"),
            tf.num().coeffs(),
            &nums(&c["b"]),
            1e-9,
        );
        coeffs_close(
            &format!("{label} a"),
            tf.den().coeffs(),
            &nums(&c["a"]),
            1e-9,
        );
        // Frequency response, with our continuous phase against the factor-wise reference
        // where numpy's unwrap is known to skip a turn.
        let w = nums(&c["w"]);
        let b = bode(&z, &w);
        let mag = nums(&c["mag_db"]);
        let phase = if c["unwrap_matches_factor_phase"].as_bool() == Some(false) {
            nums(&c["phase_factor_deg"])
        } else {
            nums(&c["phase_deg"])
        };
        for i in 0..w.len() {
            if mag[i] > -250.0 {
                close(
                    &format!("{label} |H| at {}", w[i]),
                    b.mag_db[i],
                    mag[i],
                    1e-7,
                    1e-7,
                );
            }
            close(
                &format!("{label} phase at {}", w[i]),
                b.phase_deg[i],
                phase[i],
                1e-7,
                1e-6,
            );
        }
    }
}

#[test]
fn polynomial_roots_match_numpy() {
    for c in load(include_str!("fixtures/roots.json")) {
        let p = Poly::new(nums(&c["coeffs"]));
        let got = p.roots().expect("roots");
        let want = complex(&c["roots_re"], &c["roots_im"]);
        let name = c["name"].as_str().unwrap_or("?");
        // Multiple roots are ill-conditioned (error ~ eps^(1/m)) in every implementation.
        let tol = if name.contains("triple") {
            1e-4
        } else if name.contains("double") {
            1e-6
        } else {
            1e-8
        };
        let e = root_error(&got, &want);
        assert!(e < tol, "{name}: roots off by {e}");
    }
}

fn tf_from(v: &Value) -> Tf {
    Tf::new(nums(&v["num"]), nums(&v["den"])).expect("tf")
}

#[test]
fn transfer_function_algebra_matches_python_control() {
    for c in load(include_str!("fixtures/tf_ops.json")) {
        let name = c["name"].as_str().unwrap_or("?").to_string();
        let g1 = tf_from(&c["g1"]);
        let g2 = tf_from(&c["g2"]);
        let check = |what: &str, got: Tf, want: &Value| {
            coeffs_close(
                &format!("{name} {what} num"),
                got.num().coeffs(),
                &nums(&want["num"]),
                1e-12,
            );
            coeffs_close(
                &format!("{name} {what} den"),
                got.den().coeffs(),
                &nums(&want["den"]),
                1e-12,
            );
        };
        check("series", g1.series(&g2).expect("series"), &c["series"]);
        check(
            "parallel",
            g1.parallel(&g2).expect("parallel"),
            &c["parallel"],
        );
        check(
            "feedback-",
            g1.feedback(&g2, -1.0).expect("fb"),
            &c["feedback_neg"],
        );
        check(
            "feedback+",
            g1.feedback(&g2, 1.0).expect("fb"),
            &c["feedback_pos"],
        );
        let pe = root_error(
            &g1.poles().expect("poles"),
            &complex(&c["g1_poles_re"], &c["g1_poles_im"]),
        );
        assert!(pe < 1e-9, "{name} poles {pe}");
        let ze = root_error(
            &g1.zeros().expect("zeros"),
            &complex(&c["g1_zeros_re"], &c["g1_zeros_im"]),
        );
        assert!(ze < 1e-9, "{name} zeros {ze}");
        match opt(&c["g1_dcgain"]) {
            Some(k) => close(&format!("{name} dc"), g1.dc_gain(), k, 1e-12, 1e-15),
            None => assert!(
                g1.dc_gain().is_infinite(),
                "{name}: DC gain should be infinite"
            ),
        }
        let w = nums(&c["w"]);
        let want = complex(&c["g1_resp_re"], &c["g1_resp_im"]);
        for (wi, r) in w.iter().zip(&want) {
            let g = g1.freq(*wi);
            assert!(
                (g - r).norm() <= 1e-10 * r.norm().max(1e-12),
                "{name} G(j{wi}) = {g} vs {r}"
            );
        }
    }
}

#[test]
fn margins_match_python_control() {
    for c in load(include_str!("fixtures/margins.json")) {
        let name = c["name"].as_str().unwrap_or("?").to_string();
        let l = match c["dt"].as_f64() {
            None => Tf::new(nums(&c["num"]), nums(&c["den"])).expect("tf"),
            Some(dt) => Tf::discrete(nums(&c["num"]), nums(&c["den"]), dt).expect("tf"),
        };
        let m = margins(&l).expect("margins");
        // The gain margin at the phase crossover, the phase margin at the gain crossover.
        for (q, key, got, w_name, w_key, got_w) in [
            (
                "GM",
                "gm_db",
                m.gain_margin_db,
                "w_pc",
                "wcg",
                m.phase_crossover_rad_s,
            ),
            (
                "PM",
                "pm_deg",
                m.phase_margin_deg,
                "w_gc",
                "wcp",
                m.gain_crossover_rad_s,
            ),
        ] {
            match opt(&c[key]) {
                Some(want) => {
                    close(&format!("{name} {q}"), got.expect(q), want, 1e-7, 1e-7);
                    let want_w = c[w_key].as_f64().expect(w_key);
                    close(
                        &format!("{name} {w_name}"),
                        got_w.expect("w"),
                        want_w,
                        1e-7,
                        0.0,
                    );
                }
                None => assert!(got.is_none(), "{name}: {q} should be infinite, got {got:?}"),
            }
        }
        // Every finite crossing python-control lists is found.
        let pcs = nums(&c["all_phase_crossings"]);
        let gms = c["all_gm_db"].as_array().expect("all_gm_db").clone();
        for (w, g) in pcs.iter().zip(&gms) {
            if g.is_null() || *w == 0.0 {
                continue;
            }
            assert!(
                m.phase_crossings
                    .iter()
                    .any(|x| (x.w - w).abs() <= 1e-6 * w),
                "{name}: phase crossing at {w} missing from {:?}",
                m.phase_crossings
            );
        }
        let gcs = nums(&c["all_gain_crossings"]);
        for w in gcs {
            assert!(
                m.gain_crossings.iter().any(|x| (x.w - w).abs() <= 1e-6 * w),
                "{name}: gain crossing at {w} missing from {:?}",
                m.gain_crossings
            );
        }
    }
}

#[test]
fn bandwidth_matches_python_control() {
    for c in load(include_str!("fixtures/bandwidth.json")) {
        let name = c["name"].as_str().unwrap_or("?").to_string();
        let t = Tf::new(nums(&c["num"]), nums(&c["den"])).expect("tf");
        let bw = bandwidth(&t).expect("bandwidth").expect("a bandwidth");
        close(&name, bw, c["bandwidth"].as_f64().expect("bw"), 1e-8, 0.0);
    }
}

#[test]
fn discretisation_matches_python_control() {
    for c in load(include_str!("fixtures/c2d.json")) {
        if c["degenerate_prewarp_at_nyquist"].as_bool() == Some(true) {
            // Prewarping at Nyquist is undefined: we refuse it.
            let g = Tf::new(nums(&c["num"]), nums(&c["den"])).expect("tf");
            let r = c2d(
                &g,
                c["dt"].as_f64().expect("dt"),
                Method::Tustin {
                    prewarp_rad_s: c["prewarp_rad_s"].as_f64(),
                },
            );
            assert!(r.is_err(), "prewarp at Nyquist must be an error");
            continue;
        }
        let g = Tf::new(nums(&c["num"]), nums(&c["den"])).expect("tf");
        let dt = c["dt"].as_f64().expect("dt");
        let method = match c["method"].as_str().expect("method") {
            "zoh" => Method::Zoh,
            "tustin" => Method::Tustin {
                prewarp_rad_s: None,
            },
            _ => Method::Tustin {
                prewarp_rad_s: c["prewarp_rad_s"].as_f64(),
            },
        };
        let d = c2d(&g, dt, method).expect("c2d");
        let label = format!("{:?} {method:?} dt={dt}", nums(&c["den"]));
        coeffs_close(
            &format!("{label} num"),
            d.num().coeffs(),
            &nums(&c["numd"]),
            1e-9,
        );
        coeffs_close(
            &format!("{label} den"),
            d.den().coeffs(),
            &nums(&c["dend"]),
            1e-9,
        );
    }
}

#[test]
fn step_responses_match_python_control() {
    for c in load(include_str!("fixtures/step.json")) {
        let name = c["name"].as_str().unwrap_or("?").to_string();
        let tf = match c["dt"].as_f64() {
            None => Tf::new(nums(&c["num"]), nums(&c["den"])).expect("tf"),
            Some(dt) => Tf::discrete(nums(&c["num"]), nums(&c["den"]), dt).expect("tf"),
        };
        let t = nums(&c["t"]);
        let y = step_response(&tf, &t).expect("step");
        let want = nums(&c["y"]);
        let scale = want.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for i in 0..t.len() {
            assert!(
                (y[i] - want[i]).abs() <= 1e-8 * scale,
                "{name} y({}) = {} vs {}",
                t[i],
                y[i],
                want[i]
            );
        }
    }
}

#[test]
fn runtime_filter_matches_lfilter() {
    for c in load(include_str!("fixtures/lfilter.json")) {
        let name = c["name"].as_str().unwrap_or("?").to_string();
        let b = nums(&c["b"]);
        let a = nums(&c["a"]);
        let x = nums(&c["x"]);
        let want = nums(&c["y"]);
        let tf = Tf::discrete(b, a, 1.0).expect("tf");
        let mut ours = SosFilter::from_tf(&tf).expect("sos");
        let rows: Vec<[f64; 6]> = c["sos"]
            .as_array()
            .expect("sos")
            .iter()
            .map(|r| {
                let v = nums(r);
                [v[0], v[1], v[2], v[3], v[4], v[5]]
            })
            .collect();
        let mut theirs = SosFilter::from_rows(&rows).expect("rows");
        let scale = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..x.len() {
            let y1 = ours.process(x[i]);
            let y2 = theirs.process(x[i]);
            assert!(
                (y1 - want[i]).abs() <= 1e-9 * scale,
                "{name} ours y[{i}] = {y1} vs {}",
                want[i]
            );
            assert!(
                (y2 - want[i]).abs() <= 1e-9 * scale,
                "{name} scipy-sos y[{i}] = {y2} vs {}",
                want[i]
            );
        }
        ours.reset();
        let y0 = ours.process(x[0]);
        assert!(
            (y0 - want[0]).abs() <= 1e-12 * scale.max(1.0),
            "{name}: reset restores the initial state"
        );
    }
}
