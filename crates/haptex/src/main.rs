//! `haptex` — command-line tools of the HAPTEX virtual-textile system.

mod cloth_cmd;
mod design_cmd;
mod fabric_cmd;
mod fieldtest_cmd;
mod identify_cmd;
mod plot;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "haptex",
    version,
    about = "HAPTEX: touch virtual textiles — tools for the force-feedback loop"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Dimension the explicit force controller (paper Sec. 5) from the identified
    /// parameters (paper Table 1, or --params) and compare with the paper's tables.
    Design(DesignArgs),
    /// Replay the paper's field test (Sec. 6, Fig. 14) on the simulated device: virtual
    /// users move back and forth at constant speed against a constant desired force.
    Fieldtest(fieldtest_cmd::FieldtestArgs),
    /// Identify the device and the users (paper Sec. 4): PRBS experiments (simulated, or
    /// recorded logs with --input), empirical transfer functions, and the fit of Eqs. 1-2.
    Identify(identify_cmd::IdentifyArgs),
    /// The fabric library (KES-F): list, show, virtual KES-F tests, CSV import.
    Fabric(fabric_cmd::FabricArgs),
    /// Simulate the paper's scene: a square cloth on a horizontal stand settling under
    /// gravity at 25 Hz (the large-scale model).
    Cloth(cloth_cmd::ClothArgs),
}

/// Options of `haptex design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// Parameter file (TOML) replacing Table 1: [device], [human], optional [design].
    #[arg(long, value_name = "FILE.toml")]
    pub params: Option<PathBuf>,
    /// Report first the design made of the filter-search winner and the margin-based K_f
    /// (the paper's design is shown beside it).
    #[arg(long)]
    pub auto: bool,
    /// Print the result as JSON instead of the text report.
    #[arg(long)]
    pub json: bool,
    /// Write report.md, design.json and SVG Bode plots into this directory.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// How many filter-search candidates the text report lists.
    #[arg(long, default_value_t = 12)]
    pub top: usize,
}

/// Write to stdout; a closed pipe (`haptex design | head`) ends the output quietly.
pub fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(anyhow::Error::new(e).context("writing to standard output")),
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Design(a) => design_cmd::run(&a),
        Command::Fieldtest(a) => fieldtest_cmd::run_cmd(&a),
        Command::Identify(a) => identify_cmd::run_cmd(&a),
        Command::Fabric(a) => fabric_cmd::run_cmd(&a),
        Command::Cloth(a) => cloth_cmd::run_cmd(&a),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
