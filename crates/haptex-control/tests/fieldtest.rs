//! The time-domain loop against the model's predictions, the frequency-domain margins, the
//! safety layer, and determinism.

use haptex_control::design::Design;
use haptex_control::fieldtest::{Phase, Profile, Run, RunSpec, run};
use haptex_control::runtime::{EventKind, SafetyConfig};
use haptex_device::sim::{InjectedFault, SimConfig};
use haptex_device::users::population;
use haptex_device::{DeviceParams, HumanParams};
use haptex_testkit::paper_design;

fn spec(d: &Design) -> RunSpec<'_> {
    RunSpec {
        design: d,
        k_f: None,
        device: DeviceParams::TABLE1,
        sim: SimConfig::default(),
        safety: SafetyConfig::default(),
        profile: Profile {
            rest_s: 2.0,
            ..Profile::default()
        },
        seed: 3,
        fault: None,
        tick_gap: None,
    }
}

/// A run of `s` with the stiffest user of Table 1 holding `f_des_n`.
fn run_stiffest(s: &RunSpec<'_>, f_des_n: f64) -> Run {
    run(s, HumanParams::TABLE1.stiffest(), f_des_n).expect("run")
}

/// Whether every motor command after `t_s` is zero.
fn zero_command_after(r: &Run, t_s: f64) -> bool {
    r.samples
        .iter()
        .filter(|x| x.t_s > t_s)
        .all(|x| x.f_m_cmd_n == 0.0)
}

/// The paper design's run with the stiffest user at 1 N and `fault` injected.
fn faulty_run(fault: InjectedFault) -> Run {
    let d = paper_design();
    let s = RunSpec {
        fault: Some(fault),
        ..spec(&d)
    };
    run_stiffest(&s, 1.0)
}

#[test]
fn static_error_equals_the_prediction() {
    let d = paper_design();
    let r = run_stiffest(&spec(&d), 1.0);
    let m = &r.metrics;
    let got = m.static_error_pct.expect("static error");
    // Exact steady state 1/(1 + K_v K_f): ADC quantisation (0.6 mN) and noise allow ~0.01 %.
    assert!(
        (got - m.static_error_predicted_pct).abs() < 0.01,
        "static error {got} % vs predicted {} %",
        m.static_error_predicted_pct
    );
    // The paper's approximation 1/(K_v K_f) is 0.04 % higher.
    let paper_form = 100.0 / (d.velocity_loop.k_v * d.force_loop.k_f);
    assert!((got - paper_form).abs() < 0.06, "{got} vs {paper_form}");
    assert!(got < 2.0);
}

#[test]
fn resistive_force_equals_the_steady_state() {
    let d = paper_design();
    let s = spec(&d);
    let r = run_stiffest(&s, 0.0);
    let m = &r.metrics;
    let kvkf = d.velocity_loop.k_v * d.force_loop.k_f;
    let with_visc = (d.velocity_loop.k_v + 4.713 + 38.915) / (1.0 + kvkf);
    assert!(
        (m.resistive_n_per_mps - with_visc).abs() < 0.01 * with_visc,
        "{} vs {with_visc}",
        m.resistive_n_per_mps
    );
    // A transparent device (no viscosity) resists by K_v/(1 + K_v K_f).
    let mut dev = DeviceParams::TABLE1;
    dev.c_m = 0.0;
    dev.c_g = 0.0;
    let t = run_stiffest(
        &RunSpec {
            device: dev,
            ..s.clone()
        },
        0.0,
    );
    let transparent = d.velocity_loop.k_v / (1.0 + kvkf);
    assert!(
        (t.metrics.resistive_n_per_mps - transparent).abs() < 0.01 * transparent,
        "{} vs {transparent}",
        t.metrics.resistive_n_per_mps
    );
    // The paper's figure: 0.2 N at 0.1 m/s.
    assert!((t.metrics.resistive_n_per_mps * 0.1 - 0.2).abs() < 0.02);
}

fn stable_at(d: &Design, k_f: f64) -> bool {
    let s = RunSpec {
        k_f: Some(k_f),
        profile: Profile {
            rest_s: 1.5,
            cycles: 1,
            ..Profile::default()
        },
        ..spec(d)
    };
    run_stiffest(&s, 1.0).metrics.stable
}

#[test]
fn time_domain_instability_matches_the_discrete_gain_margin() {
    let d = paper_design();
    let k_crit = d.discrete.k_f_critical.expect("a critical K_f");
    // Bisection for the K_f where the simulated loop stops being stable.
    let (mut lo, mut hi) = (0.5 * k_crit, 2.0 * k_crit);
    assert!(stable_at(&d, lo), "stable at half the critical gain");
    assert!(!stable_at(&d, hi), "unstable at twice the critical gain");
    for _ in 0..8 {
        let mid = 0.5 * (lo + hi);
        if stable_at(&d, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let k_sim = 0.5 * (lo + hi);
    assert!(
        (k_sim - k_crit).abs() < 0.15 * k_crit,
        "simulation goes unstable at K_f = {k_sim}, the discrete GM reaches 0 dB at {k_crit}"
    );
    // Below it all five users stay stable.
    let k = 0.85 * k_crit;
    for (i, u) in population(&HumanParams::TABLE1, 5, 11)
        .into_iter()
        .enumerate()
    {
        let s = RunSpec {
            k_f: Some(k),
            ..spec(&d)
        };
        let r = run(&s, u, 1.0).expect("run");
        assert!(r.metrics.stable, "user {i} unstable at K_f = {k}");
    }
}

fn max_true_force(r: &Run, from_s: f64) -> f64 {
    r.samples
        .iter()
        .filter(|s| s.t_s >= from_s)
        .map(|s| s.f_u_true_n.abs())
        .fold(0.0, f64::max)
}

/// What the finger can feel from a device that pushes with at most `f_cmd`: the command,
/// the device's viscosity at the profile's speed and its inertia during the ramps.
fn passive_bound(f_cmd: f64) -> f64 {
    let p = Profile::default();
    let d = DeviceParams::TABLE1;
    let m_tot = d.m_m + d.m_g + HumanParams::TABLE1.m_u;
    f_cmd + (d.c_m + d.c_g) * p.velocity_mps + m_tot * p.velocity_mps / p.ramp_s + 0.2
}

fn has(r: &Run, k: EventKind) -> Option<f64> {
    r.metrics.events.iter().find(|e| e.kind == k).map(|e| e.t_s)
}

#[test]
fn nan_force_latches_a_fault_with_zero_output() {
    let r = faulty_run(InjectedFault::NanForce { from_s: 2.5 });
    let t = has(&r, EventKind::FaultNanForce).expect("fault logged");
    assert!((t - 2.5).abs() < 2e-3, "logged at {t}");
    assert!(zero_command_after(&r, 2.5));
    assert!(!r.metrics.stable);
}

#[test]
fn frozen_sensor_while_moving_latches_a_fault() {
    // Freeze during the first stroke (it starts at 2 s).
    let r = faulty_run(InjectedFault::FrozenAdc { from_s: 2.2 });
    let t = has(&r, EventKind::FaultFrozenSensor).expect("fault logged");
    assert!(t > 2.2 && t < 2.2 + 0.2, "logged at {t}");
    assert!(zero_command_after(&r, t + 1e-9));
    let f = max_true_force(&r, t);
    assert!(f < passive_bound(0.0), "no runaway after the fault: {f} N");
}

#[test]
fn sensor_at_rail_latches_a_fault() {
    let r = faulty_run(InjectedFault::AdcAtRail { from_s: 1.0 });
    assert!(has(&r, EventKind::FaultOutOfRange).is_some());
    assert!(zero_command_after(&r, 1.001));
}

#[test]
fn missing_ticks_trip_the_watchdog_and_the_loop_ramps_back() {
    let d = paper_design();
    let s = RunSpec {
        tick_gap: Some((3.0, 3.1)),
        ..spec(&d)
    };
    let r = run_stiffest(&s, 1.0);
    let t = has(&r, EventKind::TickGap).expect("tick gap logged");
    assert!((t - 3.1).abs() < 2e-3);
    assert_eq!(
        r.metrics.watchdog_trips, 1,
        "the device watchdog tripped once"
    );
    // During the gap the device's watchdog zeroes the applied force: the finger force
    // decays instead of running away.
    assert!(max_true_force(&r, 3.0) < 1.5);
    // And after the ramp the loop holds the force again (the finger rests until 4.85 s).
    let late: Vec<f64> = r
        .samples
        .iter()
        .filter(|x| x.t_s > 4.0 && x.t_s < 4.8 && x.phase == Phase::Rest)
        .map(|x| x.f_u_true_n)
        .collect();
    let want = 1.0 - r.metrics.static_error_predicted_pct / 100.0;
    assert!(
        !late.is_empty() && late.iter().all(|f| (f - want).abs() < 0.02),
        "{late:?}"
    );
}

#[test]
fn saturating_command_is_clamped() {
    let d = paper_design();
    let s = RunSpec {
        safety: SafetyConfig {
            force_limit_n: 0.5,
            ..SafetyConfig::default()
        },
        ..spec(&d)
    };
    let r = run_stiffest(&s, 5.0);
    assert!(has(&r, EventKind::Clamped).is_some());
    assert!(
        r.samples
            .iter()
            .all(|x| x.f_m_cmd_n.abs() <= 0.5 + 1e-12 || x.f_m_cmd_n.is_nan())
    );
    let f = max_true_force(&r, 0.0);
    assert!(f < passive_bound(0.5), "no runaway: {f} N");
}

#[test]
fn same_seed_gives_bit_identical_runs() {
    let d = paper_design();
    let s = spec(&d);
    let u = population(&HumanParams::TABLE1, 5, 9)[3];
    let a = run(&s, u, 1.0).expect("run");
    let b = run(&s, u, 1.0).expect("run");
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(x.f_u_n.to_bits(), y.f_u_n.to_bits());
        assert_eq!(x.f_m_cmd_n.to_bits(), y.f_m_cmd_n.to_bits());
        assert_eq!(x.x_m_m.to_bits(), y.x_m_m.to_bits());
    }
    let c = run(
        &RunSpec {
            seed: 4,
            ..s.clone()
        },
        u,
        1.0,
    )
    .expect("run");
    assert!(
        a.samples
            .iter()
            .zip(&c.samples)
            .any(|(x, y)| x.f_u_n != y.f_u_n)
    );
}
