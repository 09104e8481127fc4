//! `vbi diff A.mcap B.mcap [--topic GLOB]... [--exclude GLOB]... [--field GLOB]...
//! [--align time|position] [--rtol R] [--atol A] [--tolerances FILE.toml] [--all] [--json]
//! [--plot OUT.svg]`.
//!
//! A thin layer over [`vbi::replay`]: arguments → [`vbi::replay::DiffOptions`]
//! → report (table or JSON) → exit code 0 (within tolerance) or 1 (differ);
//! errors exit 2 through `main`.

use super::AlignArg;
use anyhow::{bail, Context};
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use vbi::record::VIEWER_TOPICS;
use vbi::replay::{DiffOptions, Glob, Tolerances};

#[derive(Debug, Args)]
pub struct DiffArgs {
    /// First recording (a, the reference of the relative L2 norm).
    a: PathBuf,
    /// Second recording (b).
    b: PathBuf,
    /// Compare only topics matching GLOB (`*` any text, `?` one character); repeatable.
    #[arg(long = "topic", value_name = "GLOB")]
    topics: Vec<String>,
    /// Leave out topics matching GLOB; repeatable. Without --topic, the
    /// viewer-only topics /scene and /tf are left out too.
    #[arg(long = "exclude", value_name = "GLOB")]
    exclude: Vec<String>,
    /// List every compared field, not only those outside tolerance.
    #[arg(long)]
    all: bool,
    /// Compare only field paths matching GLOB, e.g. 'displacement', 'wheels[*].force'; repeatable.
    #[arg(long = "field", value_name = "GLOB")]
    fields: Vec<String>,
    /// Align samples by log time, or by the leading vehicle's position (runs at different speeds).
    #[arg(long, value_enum, default_value_t = AlignArg::Time)]
    align: AlignArg,
    /// Relative tolerance, a fraction of each field's peak magnitude (default 0).
    #[arg(long, value_name = "R")]
    rtol: Option<f64>,
    /// Absolute tolerance, in each field's unit (default 0).
    #[arg(long, value_name = "A")]
    atol: Option<f64>,
    /// Per topic/field tolerances (TOML; --rtol/--atol override its defaults).
    #[arg(long, value_name = "FILE.toml")]
    tolerances: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Also write an SVG overlay of the worst fields.
    #[arg(long, value_name = "OUT.svg")]
    plot: Option<PathBuf>,
    /// Number of fields in the plot (with --plot).
    #[arg(long, value_name = "N", default_value_t = 4, requires = "plot",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    plot_fields: usize,
}

pub fn run(args: DiffArgs) -> anyhow::Result<ExitCode> {
    let DiffArgs {
        a,
        b,
        topics,
        exclude,
        all,
        fields,
        align,
        rtol,
        atol,
        tolerances,
        json,
        plot,
        plot_fields,
    } = args;
    for (name, value) in [("--rtol", rtol), ("--atol", atol)] {
        if let Some(v) = value {
            if !(v.is_finite() && v >= 0.0) {
                bail!("{name} {v}: a tolerance must be finite and ≥ 0");
            }
        }
    }
    if let Some(out) = &plot {
        // Checked before any reading: `--plot A.mcap` would overwrite a recording.
        let mut inputs = vec![a.clone(), b.clone()];
        inputs.extend(tolerances.clone());
        vbi::record::output::refuse_inputs(out, &inputs)?;
    }
    let tolerances = match &tolerances {
        Some(path) => Tolerances::from_file(path)?,
        None => Tolerances::default(),
    }
    .with_default(rtol, atol);
    let mut exclude: Vec<Glob> = exclude.iter().map(|g| Glob::new(g)).collect();
    if topics.is_empty() {
        // The 3-D scene is drawn from the other channels: comparing its
        // geometry repeats their differences as thousands of rows.
        exclude.extend(VIEWER_TOPICS.iter().map(|t| Glob::new(t)));
    }
    let options = DiffOptions {
        topics: topics.iter().map(|g| Glob::new(g)).collect(),
        fields: fields.iter().map(|g| Glob::new(g)).collect(),
        exclude,
        align: align.into(),
        tolerances,
    };
    let report = vbi::replay::diff(&a, &b, &options)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).context("cannot encode the report as JSON")?
        );
    } else {
        let colour = std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none();
        print!("{}", report.to_table(colour, all));
    }
    if let Some(out) = &plot {
        let drawn = vbi::replay::plot(&a, &b, &options, &report, out, plot_fields)?;
        if drawn == 0 {
            eprintln!("no field with more than one aligned sample: no plot written");
        } else {
            eprintln!("plot of the {drawn} worst field(s): {}", out.display());
        }
    }
    Ok(ExitCode::from(report.exit_code()))
}
