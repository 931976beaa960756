//! `boomcuf preset` and `boomcuf analyze`: a request read (or a preset's), validated, run,
//! its result printed and the files asked for written (`files`).

use super::files::write_files;
use super::what_if::WhatIf;
use super::{print_json, read_input};
use boomcuf::analysis::{self, parse_request, validate, Limits};
use std::process::ExitCode;

/// Files written beside the result JSON of `analyze`.
#[derive(clap::Args, Default)]
pub(super) struct OutputFiles {
    /// Write the Campbell diagram to DIR: `campbell.svg` (rad/s), `campbell-rpm.svg` and
    /// `campbell.csv` (the same as the service's `campbell.svg` / `campbell.csv`: the coupled
    /// satellite where the request has one), `campbell-inertial.*` (its inertial frame); with a
    /// satellite also the clamped comparison `campbell-clamped.*` and
    /// `campbell-clamped-inertial.*`.
    #[arg(long, value_name = "DIR")]
    pub(super) plots: Option<std::path::PathBuf>,
    /// The `--plots` frequency axis [Hz], as the service's `f_min_hz` / `f_max_hz`
    /// [default: from 0 to above the five lowest branches and the crossings].
    #[arg(long, value_name = "HZ", requires = "plots")]
    pub(super) plot_f_min_hz: Option<f64>,
    #[arg(long, value_name = "HZ", requires = "plots")]
    pub(super) plot_f_max_hz: Option<f64>,
    /// Draw only the branches holding one of the N lowest modes (the service's `modes`).
    #[arg(long, value_name = "N", requires = "plots")]
    pub(super) plot_modes: Option<usize>,
    /// The abscissa of `campbell.svg`, `campbell-inertial.svg` and the clamped ones: `rad_s`
    /// or `rpm` (the service's `spin_unit`; `campbell-rpm.svg` is always in rpm).
    #[arg(long, value_name = "UNIT", requires = "plots", value_parser = ["rad_s", "rpm"])]
    pub(super) plot_spin_unit: Option<String>,
    /// Write every mode's shape as VTK XML files to DIR (`mode-KK-spin-Srad_s.vtu`, for
    /// ParaView): at the request's `output.mode_shapes` spin rates, or else at the first and
    /// the last spin rate of the sweep (41 stations, 13 points across); with a satellite also
    /// the coupled satellite's (`satellite-mode-KK-spin-Srad_s.vtu`: hub and every boom).
    #[arg(long, value_name = "DIR")]
    pub(super) vtk: Option<std::path::PathBuf>,
    /// What is printed: `json` (the result, as the service's `/result`) or `table` (the
    /// Campbell table with labels, the critical speeds, the satellite's verdict and the notes,
    /// for a person) [default: `table` when standard output is a terminal, else `json`].
    #[arg(long, value_enum)]
    pub(super) format: Option<Format>,
}

/// The printed form of a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum Format {
    Json,
    Table,
}

pub(super) fn unknown_preset(name: &str) -> ExitCode {
    let names: Vec<&str> = analysis::presets().iter().map(|(n, _, _)| *n).collect();
    eprintln!(
        "boomcuf: unknown preset `{name}` (available: {})",
        names.join(", ")
    );
    ExitCode::from(2)
}

pub(super) fn preset(name: &str, what_if: &WhatIf) -> ExitCode {
    let Some(mut request) = analysis::preset(name) else {
        return unknown_preset(name);
    };
    if let Err(e) = what_if.apply(&mut request) {
        eprintln!("boomcuf: invalid override: {e}");
        return ExitCode::from(2);
    }
    if let Err(errors) = validate(&request, &Limits::default()) {
        for e in errors {
            eprintln!("boomcuf: invalid override: {e}");
        }
        return ExitCode::from(2);
    }
    print_json(&request)
}

pub(super) fn analyze(file: &str, files: &OutputFiles) -> ExitCode {
    match load_request(file) {
        Ok(request) => run_valid(&request, files),
        Err(code) => code,
    }
}

/// Reads, parses and validates a request file (`-`: standard input); the exit status (2) on
/// failure, with every problem on stderr.
pub(super) fn load_request(file: &str) -> Result<analysis::AnalysisRequest, ExitCode> {
    let text = read_input(file).map_err(|e| {
        eprintln!("boomcuf: cannot read {file}: {e}");
        ExitCode::from(2)
    })?;
    let request = parse_request(&text).map_err(|e| {
        eprintln!("boomcuf: invalid request: {e}");
        ExitCode::from(2)
    })?;
    check_request(&request)?;
    Ok(request)
}

/// Validates a request against the default limits; the exit status (2) on failure.
fn check_request(request: &analysis::AnalysisRequest) -> Result<(), ExitCode> {
    validate(request, &Limits::default()).map_err(|errors| {
        for e in errors {
            eprintln!("boomcuf: invalid request: {e}");
        }
        ExitCode::from(2)
    })
}

pub(super) fn run_request(request: &analysis::AnalysisRequest, files: &OutputFiles) -> ExitCode {
    match check_request(request) {
        Ok(()) => run_valid(request, files),
        Err(code) => code,
    }
}

/// Runs a validated request and prints its result (and writes the files asked for).
fn run_valid(request: &analysis::AnalysisRequest, files: &OutputFiles) -> ExitCode {
    match analysis::run(request) {
        Ok(result) => match write_files(request, &result, files) {
            Ok(()) => {
                use std::io::IsTerminal;
                let format = files.format.unwrap_or(if std::io::stdout().is_terminal() {
                    Format::Table
                } else {
                    Format::Json
                });
                match format {
                    Format::Json => print_json(&result),
                    Format::Table => {
                        print!("{}", boomcuf::export::table::table(&result));
                        ExitCode::SUCCESS
                    }
                }
            }
            Err(code) => code,
        },
        Err(e) => {
            eprintln!("boomcuf: analysis failed: {e}");
            ExitCode::from(1)
        }
    }
}
