//! `haptex fabric`: the fabric library and the virtual KES-F tests.

use crate::output::{MdTable, Staged};
use crate::plot::{Series, xy_svg};
use anyhow::{Context, Result, bail};
use haptex_fabric::fabric::{Fabric, KesKey, Library, import_csv, user_dir};
use haptex_fabric::{Material, kes};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `haptex fabric` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum FabricCmd {
    /// List the fabrics (shipped, and those in the user folder).
    List {
        /// JSON array of {name, kind, weight_g_m2, source}.
        #[arg(long)]
        json: bool,
    },
    /// Show a fabric's KES-F parameters (with provenance) and the SI simulation parameters.
    Show {
        /// Fabric name, or a path to a fabric file.
        name: String,
        /// As JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run the virtual KES-F tests and the Peirce cantilever on the simulated material.
    Test {
        /// Fabric name, or a path to a fabric file.
        name: String,
        /// As JSON: {param: {measured, recovered, rel_err}}.
        #[arg(long)]
        json: bool,
        /// Write the simulated test curves as SVG into this directory.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Also run the tensile, shear, bending and Peirce tests on the large-scale model's mesh (`mesh.*`
        /// rows; slower).
        #[arg(long)]
        mesh: bool,
        /// Nodes per side of the mesh tests.
        #[arg(long, default_value_t = haptex_cloth::meshkes::GRID)]
        mesh_grid: usize,
    },
    /// Import a plain CSV of KES-F values (layout in fabrics/FORMAT.md) as fabric files.
    Import {
        /// The CSV file.
        csv: PathBuf,
        /// Directory for the new files (default: the user fabric folder).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Citation for rows without a citation column.
        #[arg(long)]
        citation: Option<String>,
        /// Licence for rows without a license column.
        #[arg(long)]
        license: Option<String>,
        /// Overwrite existing files.
        #[arg(long)]
        force: bool,
        /// Fill empty cells by the estimation rules of fabrics/FORMAT.md (identities as
        /// converted, ratio and class rules as estimated, each with its rule).
        #[arg(long)]
        estimate: bool,
    },
}

/// Options of `haptex fabric`.
#[derive(Debug, clap::Args)]
pub struct FabricArgs {
    #[command(subcommand)]
    cmd: FabricCmd,
}

fn library() -> Result<Library> {
    let dir = user_dir();
    Ok(Library::with_dir(dir.as_deref())?)
}

/// Resolve a fabric by name or path.
pub fn resolve(name: &str) -> Result<Fabric> {
    Ok(library()?.get(name)?)
}

#[derive(Serialize)]
struct Listed {
    name: String,
    kind: &'static str,
    weight_g_m2: f64,
    source: String,
}

/// Run `haptex fabric`.
pub fn run_cmd(a: &FabricArgs) -> Result<()> {
    match &a.cmd {
        FabricCmd::List { json } => list(*json),
        FabricCmd::Show { name, json } => show(name, *json),
        FabricCmd::Test {
            name,
            json,
            out,
            mesh,
            mesh_grid,
        } => test(name, *json, out.as_ref(), *mesh, *mesh_grid),
        FabricCmd::Import {
            csv,
            out,
            citation,
            license,
            force,
            estimate,
        } => import(
            csv,
            out.as_ref(),
            citation.as_deref(),
            license.as_deref(),
            *force,
            *estimate,
        ),
    }
}

/// `haptex fabric list`.
fn list(json: bool) -> Result<()> {
    let lib = library()?;
    let v: Vec<Listed> = lib
        .fabrics
        .values()
        .map(|f| Listed {
            name: f.name.clone(),
            kind: f.kind.as_str(),
            weight_g_m2: f.weight_g_m2(),
            source: f.short_source(),
        })
        .collect();
    if json {
        return crate::output::emit(&format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    let mut t = MdTable::new(&["name", "kind", "weight (g/m²)", "source"]);
    for l in &v {
        t.row([
            l.name.clone(),
            l.kind.to_string(),
            format!("{:.0}", l.weight_g_m2),
            l.source.clone(),
        ]);
    }
    let mut s = t.render().to_string();
    let _ = writeln!(
        s,
        "\n{} fabrics ({} shipped; user folder: {}).",
        v.len(),
        haptex_fabric::fabric::EMBEDDED.len(),
        user_dir()
            .map(|d| d.display().to_string())
            .unwrap_or_else(|| "none".into())
    );
    crate::output::emit(&s)
}

/// `haptex fabric show`.
fn show(name: &str, json: bool) -> Result<()> {
    let f = resolve(name)?;
    let m = Material::from_fabric(&f);
    if json {
        #[derive(Serialize)]
        struct Show<'a> {
            fabric: &'a Fabric,
            simulation_si: &'a Material,
        }
        return crate::output::emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&Show {
                fabric: &f,
                simulation_si: &m
            })?
        ));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {} ({})\n\n{}\n\nSource: {}\nLicence: {}\nLoaded from: {}\n",
        f.name,
        f.kind.as_str(),
        f.description,
        f.citation,
        f.license,
        f.origin
    );
    let _ = writeln!(
        s,
        "## KES-F parameters\n\n| parameter | warp | weft | unit | provenance | rule / source |\n|---|---|---|---|---|---|"
    );
    for k in KesKey::ALL {
        let v = f.get(k);
        let how = v.rule.clone().or(v.source.clone()).unwrap_or_default();
        let how: String = how.chars().take(110).collect();
        if v.directional {
            let _ = writeln!(
                s,
                "| {k} | {} | {} | {} | {:?} | {how} |",
                v.warp,
                v.weft,
                k.unit(),
                v.provenance
            );
        } else {
            let _ = writeln!(
                s,
                "| {k} | {} | | {} | {:?} | {how} |",
                v.warp,
                k.unit(),
                v.provenance
            );
        }
    }
    let _ = writeln!(s, "\n## Simulation parameters (SI)\n");
    let _ = writeln!(s, "- areal density: {:.4} kg/m²", m.density);
    for (d, t) in [("warp", m.tensile_warp), ("weft", m.tensile_weft)] {
        let _ = writeln!(
            s,
            "- tensile {d}: T(ε) = {:.1} N/m · [0.98 (ε/{:.4})^{:.3} + 0.02 ε/{:.4}], unloading energy ratio RT = {:.3}",
            t.t_m, t.eps_m, t.n, t.eps_m, t.rt
        );
    }
    let _ = writeln!(
        s,
        "- shear: G = {:.4} N/m per rad, hysteresis half-width {:.4} N/m at 0.5°, {:.4} N/m at 5°",
        m.shear.g, m.shear.h_05, m.shear.h_5
    );
    for (d, b) in [("warp", m.bending_warp), ("weft", m.bending_weft)] {
        let _ = writeln!(
            s,
            "- bending {d}: B = {:.4e} N·m, hysteresis half-width {:.4e} N·m/m",
            b.b, b.h
        );
    }
    let c = m.compression;
    let _ = writeln!(
        s,
        "- compression: T0 = {:.3} mm, TM = {:.3} mm, loading exponent {:.3}, unloading exponent {:.3}",
        c.t0 * 1e3,
        c.tm * 1e3,
        c.n,
        c.m
    );
    let _ = writeln!(
        s,
        "- surface: MIU = {:.3} (piano-wire probe), SMD = {:.2} µm",
        m.miu,
        m.smd_m * 1e6
    );
    crate::output::emit(&s)
}

/// `haptex fabric test`.
fn test(name: &str, json: bool, out: Option<&PathBuf>, mesh: bool, mesh_grid: usize) -> Result<()> {
    let f = resolve(name)?;
    let mut r = kes::run(&f);
    if mesh {
        if !(5..=65).contains(&mesh_grid) {
            bail!("--mesh-grid {mesh_grid} is invalid: between 5 and 65");
        }
        let (params, curves) = haptex_cloth::meshkes::run(&f, mesh_grid)
            .with_context(|| format!("mesh tests of {}", f.name))?;
        r.params.extend(params);
        r.curves.extend(curves);
    }
    if let Some(target) = out {
        let stage = Staged::new(target)?;
        let dir = stage.dir();
        for c in &r.curves {
            let file = format!("{}.svg", c.name.replace(' ', "_"));
            xy_svg(
                &dir.join(&file),
                &format!("{}: virtual KES-F {}", f.name, c.name),
                &c.x,
                &c.y,
                &[Series {
                    label: "simulated".into(),
                    // At most about 800 points: enough for the corners of a
                    // loop, whatever the test's resolution.
                    points: c
                        .points
                        .iter()
                        .step_by((c.points.len() / 800).max(1))
                        .copied()
                        .collect(),
                }],
                false,
            )?;
        }
        stage.write("kes.json", serde_json::to_string_pretty(&r)?)?;
        stage.commit()?;
    }
    if json {
        return crate::output::emit(&format!("{}\n", serde_json::to_string_pretty(&r.params)?));
    }
    let mut s = format!("# Virtual KES-F tests: {}\n\n", f.name);
    let mut t = MdTable::new(&["parameter", "measured", "recovered", "error"]);
    for (k, v) in &r.params {
        t.row([
            k.clone(),
            format!("{:.4}", v.measured),
            format!("{:.4}", v.recovered),
            format!("{:+.2} %", 100.0 * v.rel_err),
        ]);
    }
    s.push_str(t.render());
    let worst = r
        .params
        .values()
        .map(|v| v.rel_err.abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "\nWorst error {:.2} %. Tensile to 500 gf/cm and back, shear ±8°, pure bending ±2.5 1/cm, compression 0.5–50 gf/cm², on the material laws; the bending length is half the overhang of an elastic strip (elastica) whose tip line droops 41.5°, against (B/W)^(1/3). `mesh.*` rows (with --mesh): on the large-scale model's mesh, tensile on a 5 cm sample, shear with the sample's boundary held on the deformation (against the mean of warp and weft: the LSM has one shear angle), pure bending likewise along warp and weft, and the Peirce cantilever along warp and weft without hysteresis (Peirce's relation is elastic).",
        100.0 * worst
    );
    crate::output::emit(&s)
}

/// `haptex fabric import`.
fn import(
    csv: &PathBuf,
    out: Option<&PathBuf>,
    citation: Option<&str>,
    license: Option<&str>,
    force: bool,
    estimate: bool,
) -> Result<()> {
    let text =
        std::fs::read_to_string(csv).with_context(|| format!("reading {}", csv.display()))?;
    let files = import_csv(
        &text,
        &csv.display().to_string(),
        citation,
        license,
        estimate,
    )?;
    let dir = match out {
        Some(d) => d.clone(),
        None => user_dir().context("no user fabric folder (set HAPTEX_FABRICS or HOME)")?,
    };
    for (name, _) in &files {
        let p = dir.join(format!("{name}.toml"));
        if p.exists() && !force {
            bail!(
                "{} exists; use --force to overwrite (nothing was written)",
                p.display()
            );
        }
    }
    // Every file or none: staged, then moved in (the check above keeps --force
    // the only way to replace a file).
    let stage = Staged::new(&dir)?;
    for (name, t) in &files {
        stage.write(&format!("{name}.toml"), t)?;
    }
    stage.commit()?;
    crate::output::emit(&format!(
        "imported {} fabric(s) into {}\n",
        files.len(),
        dir.display()
    ))
}
