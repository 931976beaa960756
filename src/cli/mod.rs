//! The command line: the clap types of `boomcuf` and its subcommands, one file per group
//! (`analyze`: preset and analyze, with `what_if` the preset's overrides and `files` the
//! plots and mode shapes written beside a result; `study`; `export`; `service`: serve,
//! openapi, backup and restore). Each handler returns the process' exit status.

mod analyze;
mod export;
mod files;
mod service;
mod study;
mod what_if;

use analyze::OutputFiles;
use boomcuf::analysis;
use clap::{Parser, Subcommand};
use export::ExportTarget;
use std::io::Read;
use std::process::ExitCode;
use what_if::WhatIf;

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
        /// Preset name: `paper` (the seed paper's boom, steel, TE 6, 20 graded B4) or `cubesat`
        /// (a 3U CubeSat, hub free, with two of the paper's booms and tip sensors; the
        /// satellite what-ifs below apply to it).
        name: String,
        #[command(flatten)]
        what_if: WhatIf,
    },
    /// Run an analysis request (JSON file, or `-` for stdin) and print the result as JSON.
    Analyze {
        /// Path of the request, or `-` for standard input.
        #[arg(required_unless_present = "preset")]
        file: Option<String>,
        /// Run a preset instead of a file: `paper` or `cubesat` (`boomcuf preset --help`).
        #[arg(long, conflicts_with = "file")]
        preset: Option<String>,
        #[command(flatten)]
        files: OutputFiles,
    },
    /// Run a trade study (JSON file, or `-` for stdin; the body of `POST /v1/studies`) in
    /// this process and print its table (JSON, or CSV with --csv); progress on stderr.
    Study {
        /// Path of the study request, or `-` for standard input.
        file: String,
        /// Print the table as CSV instead of JSON.
        #[arg(long)]
        csv: bool,
        /// Analyses computed at the same time, each single-threaded [default: the number of
        /// cores].
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
        workers: Option<u16>,
    },
    /// Run the HTTP service (asynchronous analysis jobs; see README, "The service").
    Serve(boomcuf::service::config::ServeArgs),
    /// Write input decks for another FE code, to cross-check an answer independently.
    Export {
        #[command(subcommand)]
        target: ExportTarget,
    },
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

/// Parses the command line and runs the subcommand; its exit status.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Preset { name, what_if } => analyze::preset(&name, &what_if),
        Command::Analyze {
            file,
            preset,
            files,
        } => match (file, preset) {
            (_, Some(name)) => match analysis::preset(&name) {
                Some(request) => analyze::run_request(&request, &files),
                None => analyze::unknown_preset(&name),
            },
            (Some(file), None) => analyze::analyze(&file, &files),
            (None, None) => analyze::unknown_preset(""),
        },
        Command::Study { file, csv, workers } => study::study(&file, csv, workers),
        Command::Serve(args) => service::serve(args),
        Command::Openapi { out, check } => service::openapi(out, check),
        Command::Export { target } => export::export(target),
        Command::Backup { data_dir, out } => service::backup(&data_dir, &out),
        Command::Restore {
            file,
            data_dir,
            force,
        } => service::restore(&file, &data_dir, force),
    }
}

/// The text of `file`, or of standard input for `-`.
fn read_input(file: &str) -> std::io::Result<String> {
    if file == "-" {
        let mut s = String::new();
        std::io::stdin().read_to_string(&mut s)?;
        Ok(s)
    } else {
        std::fs::read_to_string(file)
    }
}

/// `value` as pretty JSON on standard output; the exit status (1 if it cannot be encoded).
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
