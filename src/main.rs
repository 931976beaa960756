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
        file: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Preset { name } => preset(&name),
        Command::Analyze { file } => analyze(&file),
    }
}

fn preset(name: &str) -> ExitCode {
    if name != "paper" {
        eprintln!("boomcuf: unknown preset `{name}` (available: paper)");
        return ExitCode::from(2);
    }
    print_json(&paper_preset())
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
    if let Err(errors) = validate(&request, &Limits::default()) {
        for e in errors {
            eprintln!("boomcuf: invalid request: {e}");
        }
        return ExitCode::from(2);
    }
    match analysis::run(&request) {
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
