//! `haptex fieldtest`: the paper's Sec. 6 experiment on the simulated device.

use crate::output::{MdTable, Staged};
use crate::plot::{Series, xy_svg};
use anyhow::{Context, Result, bail};
use haptex_control::campaign::{Campaign, Claim, TransparentCheck, campaign};
use haptex_control::design::{DesignKind, design};
use haptex_control::fieldtest::{Profile, ProfileField, Run, RunMetrics, RunSpec, Sample};
use haptex_device::users::population;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of `haptex fieldtest`.
#[derive(Debug, clap::Args)]
pub struct FieldtestArgs {
    /// Desired force, N (default: both 0 N and 1 N, as Fig. 14a and 14b).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub reference: Option<f64>,
    /// Cruise speed of the finger, m/s.
    #[arg(
        long,
        value_name = "M_PER_S",
        allow_negative_numbers = true,
        default_value_t = 0.1
    )]
    pub velocity: f64,
    /// Stroke length, m.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.08,
        allow_negative_numbers = true
    )]
    pub amplitude: f64,
    /// Rest at each reversal, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub rest: f64,
    /// Back-and-forth cycles.
    #[arg(long, default_value_t = 2)]
    pub cycles: usize,
    /// Number of virtual users (user 1 is the stiffest user of Table 1).
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub users: usize,
    /// Force gain K_f, m/(s N), overriding the design's.
    #[arg(long = "k-f", value_name = "K_F", allow_negative_numbers = true)]
    pub k_f: Option<f64>,
    /// Use the auto design (search winner, margin-based K_f) instead of the paper's.
    #[arg(long)]
    pub auto: bool,
    /// Parameter file (TOML): [device], [human], [design], [sim], [safety].
    #[arg(long, value_name = "FILE.toml")]
    pub params: Option<PathBuf>,
    /// Seed of the user population and the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write time series (CSV) and plots like Fig. 14 (SVG) into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Serialize)]
struct Output<'a> {
    design: &'static str,
    k_v: f64,
    k_f: f64,
    profile: Profile,
    sim: haptex_device::sim::SimConfig,
    runs: Vec<&'a RunMetrics>,
    transparent_device: TransparentCheck,
    claims: Vec<Claim>,
    parameters_source: String,
}

fn write_csv(path: &Path, r: &Run) -> Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut w =
            csv::Writer::from_path(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        w.write_record([
            "t_s",
            "x_h_m",
            "v_h_mps",
            "x_m_m",
            "f_des_n",
            "f_u_n",
            "f_u_true_n",
            "f_m_cmd_n",
            "phase",
        ])?;
        for s in &r.samples {
            w.write_record([
                format!("{:.6}", s.t_s),
                format!("{:.9}", s.x_h_m),
                format!("{:.6}", s.v_h_mps),
                format!("{:.9}", s.x_m_m),
                format!("{}", s.f_des_n),
                format!("{:.6}", s.f_u_n),
                format!("{:.6}", s.f_u_true_n),
                format!("{:.6}", s.f_m_cmd_n),
                format!("{:?}", s.phase).to_lowercase(),
            ])?;
        }
        w.flush()?;
    }
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn fig14(path: &Path, r: &Run, title: &str) -> Result<()> {
    // Every fifth sample of one signal against time.
    let signal = |y: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        r.samples.iter().step_by(5).map(|s| (s.t_s, y(s))).collect()
    };
    xy_svg(
        path,
        title,
        "time (s)",
        "force (N) / finger speed (m/s)",
        &[
            Series {
                label: "measured force on the finger (N)".into(),
                points: signal(|s| s.f_u_n),
            },
            Series {
                label: "desired force (N)".into(),
                points: signal(|s| s.f_des_n),
            },
            Series {
                label: "finger speed (m/s)".into(),
                points: signal(|s| s.v_h_mps),
            },
        ],
        false,
    )
}

/// Run `haptex fieldtest`.
pub fn run_cmd(a: &FieldtestArgs) -> Result<()> {
    let (params, source) = crate::cmd::design::load_params(a.params.as_deref())?;
    if a.users == 0 || a.users > 100 {
        bail!(
            "--users {} is invalid: it must be between 1 and 100",
            a.users
        );
    }
    if let Some(r) = a.reference
        && !(r.is_finite() && r.abs() <= 0.8 * params.sim.force_range_n)
    {
        bail!(
            "--reference {r} N is invalid: it must be finite and within 80 % of the force sensor range (±{} N)",
            params.sim.force_range_n
        );
    }
    if let Some(k) = a.k_f
        && !(0.0..100.0).contains(&k)
    {
        bail!("--k-f {k} is invalid: it must be finite, >= 0 and < 100 m/(s N)");
    }
    let profile = Profile {
        velocity_mps: a.velocity,
        amplitude_m: a.amplitude,
        rest_s: a.rest,
        cycles: a.cycles,
        ..Profile::default()
    };
    profile
        .validate()
        .map_err(|e| anyhow::Error::msg(e.describe(profile_flag(e.field()))))?;
    let kind = if a.auto {
        DesignKind::Auto
    } else {
        DesignKind::Paper
    };
    let d = design(&params.device, &params.human, &params.design, kind)
        .context("dimensioning the controller")?;
    let spec = RunSpec {
        design: &d,
        k_f: a.k_f,
        device: params.device,
        sim: params.sim,
        safety: params.safety,
        profile,
        seed: a.seed,
        fault: None,
        tick_gap: None,
    };
    let users = population(&params.human, a.users, a.seed);
    let refs: Vec<f64> = match a.reference {
        Some(r) => vec![r],
        None => vec![0.0, 1.0],
    };
    let Campaign {
        runs,
        transparent,
        claims,
        k_f,
    } = campaign(&spec, &users, &refs, params.human.stiffest())?;
    let kv = d.velocity_loop.k_v;
    let metrics: Vec<&RunMetrics> = runs.iter().map(|(_, r)| &r.metrics).collect();
    let out = Output {
        design: if a.auto { "auto" } else { "paper" },
        k_v: kv,
        k_f,
        profile,
        sim: params.sim,
        runs: metrics,
        transparent_device: transparent,
        claims,
        parameters_source: source.clone(),
    };
    let json = serde_json::to_string_pretty(&out)?;
    if let Some(target) = &a.out {
        let stage = Staged::new(target)?;
        let dir = stage.dir();
        for (i, r) in &runs {
            let name = format!("user{}_ref{}N.csv", i + 1, r.metrics.reference_n);
            write_csv(&dir.join(name), r)?;
        }
        for (i, r) in runs.iter().filter(|(i, _)| *i == 0) {
            let tag = if r.metrics.reference_n == 0.0 {
                "a"
            } else {
                "b"
            };
            fig14(
                &dir.join(format!(
                    "fig14{tag}_user{}_ref{}N.svg",
                    i + 1,
                    r.metrics.reference_n
                )),
                r,
                &format!(
                    "Field test (Fig. 14{tag}): user {}, reference {} N, {} m/s",
                    i + 1,
                    r.metrics.reference_n,
                    a.velocity
                ),
            )?;
        }
        stage.write("fieldtest.json", &json)?;
        stage.commit()?;
    }
    if a.json {
        crate::output::emit(&format!("{json}\n"))
    } else {
        crate::output::emit(&text(&out, &source))
    }
}

/// How the command names a profile field in its messages.
fn profile_flag(f: ProfileField) -> &'static str {
    match f {
        ProfileField::Velocity => "--velocity",
        ProfileField::Amplitude => "--amplitude",
        ProfileField::Rest => "--rest",
        ProfileField::Ramp => "ramp time",
        _ => "cycles",
    }
}

fn opt(v: Option<f64>, p: usize) -> String {
    v.map(|x| format!("{x:.p$}")).unwrap_or_else(|| "-".into())
}

fn text(o: &Output<'_>, source: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# HAPTEX field test (paper Sec. 6) on the simulated device\n"
    );
    let _ = writeln!(
        s,
        "Design: {} (K_v = {:.2} N s/m, K_f = {:.4} m/(s N)); parameters: {source}.",
        o.design, o.k_v, o.k_f
    );
    let _ = writeln!(
        s,
        "Motion: {} m strokes at {} m/s, {} s rest at each reversal, {} cycles; control at {} Hz, plant at {} Hz, force sensor noise {} N rms.\n",
        o.profile.amplitude_m,
        o.profile.velocity_mps,
        o.profile.rest_s,
        o.profile.cycles,
        1.0 / o.sim.dt_s,
        o.sim.substeps as f64 / o.sim.dt_s,
        o.sim.force_noise_n
    );
    let mut t = MdTable::new(&[
        "user",
        "K_u (N/m)",
        "C_u (N s/m)",
        "M_u (kg)",
        "F_des (N)",
        "static error (%)",
        "static error (N)",
        "predicted (%)",
        "moving mean error (N)",
        "moving peak error (N)",
        "resistive (N/(m/s))",
        "predicted",
        "stable",
    ]);
    let mut last_user = None;
    let mut idx = 0;
    for m in &o.runs {
        if last_user != Some(m.user) {
            idx += 1;
            last_user = Some(m.user);
        }
        t.row([
            idx.to_string(),
            format!("{:.1}", m.user.k_u),
            format!("{:.3}", m.user.c_u),
            format!("{:.4}", m.user.m_u),
            m.reference_n.to_string(),
            opt(m.static_error_pct, 3),
            format!("{:.5}", m.static_error_n),
            format!("{:.3}", m.static_error_predicted_pct),
            format!("{:.4}", m.moving_mean_error_n),
            format!("{:.4}", m.moving_peak_error_n),
            format!("{:.4}", m.resistive_n_per_mps),
            format!("{:.4}", m.resistive_predicted_n_per_mps),
            m.stable.to_string(),
        ]);
    }
    s.push_str(t.render());
    let _ = writeln!(s, "\n## The paper's claims\n");
    let mut t = MdTable::new(&["claim", "paper", "measured here", "holds"]);
    for c in &o.claims {
        let holds = if c.holds { "yes" } else { "no" };
        t.row([c.claim, c.paper, c.measured.as_str(), holds]);
    }
    s.push_str(t.render());
    let _ = writeln!(
        s,
        "\nPredicted values are the model's steady state: static error 1/(1 + K_v K_f), resistive force (K_v + C_m + C_g)/(1 + K_v K_f) per unit speed ({:.3} for a transparent device). The dynamic error grows in proportion to speed, so the paper's 10 g / 5 % figures hold only below the speed they imply.",
        o.transparent_device.predicted_n_per_mps
    );
    s
}
