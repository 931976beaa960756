//! `boomcuf`: command line for the CUF boom solver.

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Preset { name } => preset(&name),
        Command::Analyze { file, preset } => match (file, preset) {
            (_, Some(name)) => match preset_request(&name) {
                Some(request) => run_request(&request),
                None => unknown_preset(&name),
            },
            (Some(file), None) => analyze(&file),
            (None, None) => unknown_preset(""),
        },
    }
}

fn preset_request(name: &str) -> Option<analysis::AnalysisRequest> {
    (name == "paper").then(paper_preset)
}

fn unknown_preset(name: &str) -> ExitCode {
    eprintln!("boomcuf: unknown preset `{name}` (available: paper)");
    ExitCode::from(2)
}

fn preset(name: &str) -> ExitCode {
    match preset_request(name) {
        Some(request) => print_json(&request),
        None => unknown_preset(name),
    }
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
