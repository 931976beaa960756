//! `boomcuf`: command line for the CUF boom solver.

use boomcuf::analysis::request::{SpinInput, TipLoadInput, TipSizeInput};
use boomcuf::analysis::{self, paper_preset, parse_request, validate, Limits};
use clap::{Parser, Subcommand};
use std::io::Read;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "boomcuf",
    version,
    about = "Vibration of spinning tape-spring booms (CUF refined beam model)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a ready-made analysis request as JSON.
    Preset {
        /// Preset name: `paper` (the seed paper's boom, steel, TE 6, 20 graded B4).
        name: String,
        #[command(flatten)]
        what_if: WhatIf,
    },
    /// Run an analysis request (JSON file, or `-` for stdin) and print the result as JSON.
    Analyze {
        /// Path of the request, or `-` for standard input.
        #[arg(required_unless_present = "preset")]
        file: Option<String>,
        /// Run a preset instead of a file (e.g. `paper`).
        #[arg(long, conflicts_with = "file")]
        preset: Option<String>,
    },
    /// Run the HTTP service (asynchronous analysis jobs; see README, "The service").
    Serve(boomcuf::service::config::ServeArgs),
    /// Write the service's OpenAPI 3.1 document (stdout, or --out FILE), or --check a file.
    Openapi {
        /// File to write (default: standard output).
        #[arg(long, value_name = "FILE", conflicts_with = "check")]
        out: Option<std::path::PathBuf>,
        /// Compare FILE with the generated document; exit status 1 if they differ.
        #[arg(long, value_name = "FILE")]
        check: Option<std::path::PathBuf>,
    },
    /// Copy the service's store into FILE (SQLite online backup: safe while a server runs).
    Backup {
        /// Data directory of the store (that of `serve --data-dir`).
        #[arg(long, env = "BOOMCUF_DATA_DIR", default_value = "./data")]
        data_dir: std::path::PathBuf,
        /// The backup file to write (replaced atomically if it exists).
        #[arg(long, value_name = "FILE")]
        out: std::path::PathBuf,
    },
    /// Restore a backup FILE as the store of a data directory (refused while a server runs
    /// on it).
    Restore {
        /// The backup file (written by `boomcuf backup`).
        file: std::path::PathBuf,
        /// Data directory to restore into (created if missing).
        #[arg(long, env = "BOOMCUF_DATA_DIR", default_value = "./data")]
        data_dir: std::path::PathBuf,
        /// Replace a store that already has jobs.
        #[arg(long)]
        force: bool,
    },
}

/// Overrides of a preset, for quick what-if studies.
#[derive(clap::Args)]
struct WhatIf {
    /// Tip load mass as a ratio of the boom mass (`omega = m_t / m_B`); 0 removes the load.
    #[arg(long, value_name = "R")]
    tip_mass_ratio: Option<f64>,
    /// Tip load cuboid edges [m]: along the boom (y), out of plane (x), in plane (z).
    #[arg(long, value_name = "L,W,H", value_parser = parse_triple)]
    tip_size: Option<[f64; 3]>,
    /// Base radius as a ratio of the boom length (`delta = r0 / L`).
    #[arg(long, value_name = "D")]
    base_radius_ratio: Option<f64>,
    /// Spin rates [rad/s]: `FROM:TO:STEPS` (STEPS points, both ends included) or a list `a,b,c`.
    #[arg(long, value_name = "FROM:TO:STEPS|LIST", value_parser = parse_spin)]
    spin: Option<SpinInput>,
}

fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    let v = parse_list(s)?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("`{s}`: expected three numbers L,W,H"))
}

fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .map_err(|e| format!("`{t}` is not a number: {e}"))
        })
        .collect()
}

fn parse_spin(s: &str) -> Result<SpinInput, String> {
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [from, to, steps] => {
            let num = |t: &str| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|e| format!("`{t}` is not a number: {e}"))
            };
            Ok(SpinInput {
                from_rad_s: Some(num(from)?),
                to_rad_s: Some(num(to)?),
                steps: Some(
                    steps
                        .trim()
                        .parse::<usize>()
                        .map_err(|e| format!("`{steps}` is not a point count: {e}"))?,
                ),
                values_rad_s: None,
            })
        }
        [list] => Ok(SpinInput {
            values_rad_s: Some(parse_list(list)?),
            ..SpinInput::default()
        }),
        _ => Err(format!(
            "`{s}`: expected FROM:TO:STEPS or a comma-separated list"
        )),
    }
}

impl WhatIf {
    fn apply(&self, request: &mut analysis::AnalysisRequest) {
        if let Some(ratio) = self.tip_mass_ratio {
            if ratio == 0.0 {
                request.tip_load = None;
            } else {
                let tip = request.tip_load.get_or_insert_with(TipLoadInput::default);
                tip.mass_kg = None;
                tip.mass_ratio = Some(ratio);
            }
        }
        if let Some([l, w, h]) = self.tip_size {
            let tip = request.tip_load.get_or_insert_with(TipLoadInput::default);
            tip.size = TipSizeInput {
                along_y_m: l,
                along_x_m: w,
                along_z_m: h,
            };
        }
        if let Some(delta) = self.base_radius_ratio {
            request.hub.base_radius_m = None;
            request.hub.base_radius_ratio = Some(delta);
        }
        if let Some(spin) = &self.spin {
            request.spin = spin.clone();
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Preset { name, what_if } => preset(&name, &what_if),
        Command::Analyze { file, preset } => match (file, preset) {
            (_, Some(name)) => match preset_request(&name) {
                Some(request) => run_request(&request),
                None => unknown_preset(&name),
            },
            (Some(file), None) => analyze(&file),
            (None, None) => unknown_preset(""),
        },
        Command::Serve(args) => match boomcuf::service::serve(args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("boomcuf serve: {e}");
                ExitCode::from(1)
            }
        },
        Command::Openapi { out, check } => openapi(out, check),
        Command::Backup { data_dir, out } => {
            match boomcuf::service::backup::backup(&data_dir, &out) {
                Ok(c) => {
                    println!(
                        "backed up {} jobs (schema version {}) to {}",
                        c.jobs,
                        c.schema_version,
                        c.path.display()
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("boomcuf backup: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Restore {
            file,
            data_dir,
            force,
        } => match boomcuf::service::backup::restore(&file, &data_dir, force) {
            Ok(c) => {
                println!(
                    "restored {} jobs (schema version {}) into {}",
                    c.jobs,
                    c.schema_version,
                    c.path.display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("boomcuf restore: {e}");
                ExitCode::from(1)
            }
        },
    }
}

fn openapi(out: Option<std::path::PathBuf>, check: Option<std::path::PathBuf>) -> ExitCode {
    let doc = match boomcuf::service::openapi::document() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("boomcuf: cannot encode the OpenAPI document: {e}");
            return ExitCode::from(1);
        }
    };
    if let Some(path) = check {
        return match std::fs::read_to_string(&path) {
            Ok(text) if text == doc => ExitCode::SUCCESS,
            Ok(_) => {
                eprintln!(
                    "boomcuf: {} differs from the generated OpenAPI document; regenerate it with `boomcuf openapi --out {}`",
                    path.display(),
                    path.display()
                );
                ExitCode::from(1)
            }
            Err(e) => {
                eprintln!("boomcuf: cannot read {}: {e}", path.display());
                ExitCode::from(1)
            }
        };
    }
    match out {
        Some(path) => {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                if let Err(e) = std::fs::create_dir_all(dir) {
                    eprintln!("boomcuf: cannot create {}: {e}", dir.display());
                    return ExitCode::from(1);
                }
            }
            match std::fs::write(&path, doc) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("boomcuf: cannot write {}: {e}", path.display());
                    ExitCode::from(1)
                }
            }
        }
        None => {
            print!("{doc}");
            ExitCode::SUCCESS
        }
    }
}

fn preset_request(name: &str) -> Option<analysis::AnalysisRequest> {
    (name == "paper").then(paper_preset)
}

fn unknown_preset(name: &str) -> ExitCode {
    eprintln!("boomcuf: unknown preset `{name}` (available: paper)");
    ExitCode::from(2)
}

fn preset(name: &str, what_if: &WhatIf) -> ExitCode {
    let Some(mut request) = preset_request(name) else {
        return unknown_preset(name);
    };
    what_if.apply(&mut request);
    if let Err(errors) = validate(&request, &Limits::default()) {
        for e in errors {
            eprintln!("boomcuf: invalid override: {e}");
        }
        return ExitCode::from(2);
    }
    print_json(&request)
}

fn analyze(file: &str) -> ExitCode {
    let text = match read_input(file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("boomcuf: cannot read {file}: {e}");
            return ExitCode::from(2);
        }
    };
    let request = match parse_request(&text) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("boomcuf: invalid request: {e}");
            return ExitCode::from(2);
        }
    };
    run_request(&request)
}

fn run_request(request: &analysis::AnalysisRequest) -> ExitCode {
    if let Err(errors) = validate(request, &Limits::default()) {
        for e in errors {
            eprintln!("boomcuf: invalid request: {e}");
        }
        return ExitCode::from(2);
    }
    match analysis::run(request) {
        Ok(result) => print_json(&result),
        Err(e) => {
            eprintln!("boomcuf: analysis failed: {e}");
            ExitCode::from(1)
        }
    }
}

fn read_input(file: &str) -> std::io::Result<String> {
    if file == "-" {
        let mut s = String::new();
        std::io::stdin().read_to_string(&mut s)?;
        Ok(s)
    } else {
        std::fs::read_to_string(file)
    }
}

fn print_json<T: serde::Serialize>(value: &T) -> ExitCode {
    match serde_json::to_string_pretty(value) {
        Ok(s) => {
            println!("{s}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("boomcuf: cannot encode the output: {e}");
            ExitCode::from(1)
        }
    }
}
