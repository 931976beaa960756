//! `boomcuf`: command line for the CUF boom solver.

use boomcuf::analysis::request::{SpinInput, TipLoadInput, TipSizeInput};
use boomcuf::analysis::{self, parse_request, validate, Limits};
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

/// Files written beside the result JSON of `analyze`.
#[derive(clap::Args, Default)]
struct OutputFiles {
    /// Write the Campbell diagram to DIR: `campbell.svg` (rad/s), `campbell-rpm.svg` and
    /// `campbell.csv` (the same as the service's `campbell.svg` / `campbell.csv`: the coupled
    /// satellite where the request has one), `campbell-inertial.*` (its inertial frame); with a
    /// satellite also the clamped comparison `campbell-clamped.*` and
    /// `campbell-clamped-inertial.*`.
    #[arg(long, value_name = "DIR")]
    plots: Option<std::path::PathBuf>,
    /// The `--plots` frequency axis [Hz], as the service's `f_min_hz` / `f_max_hz`
    /// [default: from 0 to above the five lowest branches and the crossings].
    #[arg(long, value_name = "HZ", requires = "plots")]
    plot_f_min_hz: Option<f64>,
    #[arg(long, value_name = "HZ", requires = "plots")]
    plot_f_max_hz: Option<f64>,
    /// Draw only the branches holding one of the N lowest modes (the service's `modes`).
    #[arg(long, value_name = "N", requires = "plots")]
    plot_modes: Option<usize>,
    /// The abscissa of `campbell.svg`, `campbell-inertial.svg` and the clamped ones: `rad_s`
    /// or `rpm` (the service's `spin_unit`; `campbell-rpm.svg` is always in rpm).
    #[arg(long, value_name = "UNIT", requires = "plots", value_parser = ["rad_s", "rpm"])]
    plot_spin_unit: Option<String>,
    /// Write every mode's shape as VTK XML files to DIR (`mode-KK-spin-Srad_s.vtu`, for
    /// ParaView): at the request's `output.mode_shapes` spin rates, or else at the first and
    /// the last spin rate of the sweep (41 stations, 13 points across); with a satellite also
    /// the coupled satellite's (`satellite-mode-KK-spin-Srad_s.vtu`: hub and every boom).
    #[arg(long, value_name = "DIR")]
    vtk: Option<std::path::PathBuf>,
    /// What is printed: `json` (the result, as the service's `/result`) or `table` (the
    /// Campbell table with labels, the critical speeds, the satellite's verdict and the notes,
    /// for a person) [default: `table` when standard output is a terminal, else `json`].
    #[arg(long, value_enum)]
    format: Option<Format>,
}

/// The printed form of a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Json,
    Table,
}

#[derive(Subcommand)]
enum ExportTarget {
    /// CalculiX (ccx 2.20) decks, one per spin rate: `ccx -i <job>` in the output directory
    /// (see docs/calculix.md).
    Calculix {
        /// Path of the request, or `-` for standard input.
        file: String,
        /// Directory for the `.inp` files (created if missing).
        #[arg(long, value_name = "DIR", default_value = ".")]
        out: std::path::PathBuf,
        /// Element family: `shell` (S8R, arc and tube) or `solid` (C3D20R).
        #[arg(long, value_enum, default_value = "shell")]
        element: ExportElement,
        /// Spin rates [rad/s] instead of the request's: a list `a,b,c`.
        #[arg(long, value_name = "LIST", value_delimiter = ',')]
        spin: Option<Vec<f64>>,
        /// Elements along the boom (default: see docs/calculix.md).
        #[arg(long, value_name = "N")]
        elements_along: Option<usize>,
        /// Elements across the section (along the arc, around the tube, along the width).
        #[arg(long, value_name = "N")]
        elements_across: Option<usize>,
        /// Solid elements through the wall (or along the rectangle's height).
        #[arg(long, value_name = "N")]
        elements_through: Option<usize>,
        /// Element ends at `L (e/n)^P` from the root (1: uniform; default 1.5).
        #[arg(long, value_name = "P")]
        grading: Option<f64>,
        /// Also write the mode shapes to the `.frd` files.
        #[arg(long)]
        frd: bool,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportElement {
    Shell,
    Solid,
}

/// Overrides of a preset, for quick what-if studies.
#[derive(clap::Args)]
struct WhatIf {
    /// Tip load mass as a ratio of the boom mass (`omega = m_t / m_B`); 0 removes the load
    /// (also when `--tip-size` is given).
    #[arg(long, value_name = "R")]
    tip_mass_ratio: Option<f64>,
    /// Tip load cuboid edges [m]: along the boom (y), out of plane (x), in plane (z); without
    /// `--tip-mass-ratio` on a preset without a tip load it adds one of ratio 1.
    #[arg(long, value_name = "L,W,H", value_parser = parse_triple)]
    tip_size: Option<[f64; 3]>,
    /// Base radius as a ratio of the boom length (`delta = r0 / L`).
    #[arg(long, value_name = "D")]
    base_radius_ratio: Option<f64>,
    /// Spin rates [rad/s]: `FROM:TO:STEPS` (STEPS points, both ends included) or a list `a,b,c`.
    #[arg(long, value_name = "FROM:TO:STEPS|LIST", value_parser = parse_spin)]
    spin: Option<SpinInput>,
    /// Satellite presets: the hub's mass [kg].
    #[arg(long, value_name = "KG")]
    hub_mass_kg: Option<f64>,
    /// Satellite presets: the hub's inertia about its centre of mass [kg m^2], principal
    /// moments along the satellite axes `Ixx,Iyy,Izz`.
    #[arg(long, value_name = "IXX,IYY,IZZ", value_parser = parse_inertia)]
    hub_inertia_kg_m2: Option<[f64; 3]>,
    /// Satellite presets: the number of equal booms (at equal angles about the spin axis).
    #[arg(long, value_name = "N")]
    booms: Option<usize>,
    /// Satellite presets: `free` (the hub's rigid DOFs join the model) or `prescribed`.
    #[arg(long, value_name = "MODEL", value_parser = parse_spin_model)]
    spin_model: Option<analysis::request::SpinModelInput>,
    /// Satellite presets: add a boom of this length [m] along the spin axis (an axial boom:
    /// the request's boom and tip load, its root on the axis at the hub's face; the pattern
    /// is written out as `booms`; docs/theory.md section 4.8).
    #[arg(long, value_name = "M")]
    axial_boom_length_m: Option<f64>,
}

fn parse_inertia(s: &str) -> Result<[f64; 3], String> {
    let v = parse_list(s)?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("`{s}`: expected three numbers IXX,IYY,IZZ"))
}

fn parse_spin_model(s: &str) -> Result<analysis::request::SpinModelInput, String> {
    match s {
        "free" => Ok(analysis::request::SpinModelInput::Free),
        "prescribed" => Ok(analysis::request::SpinModelInput::Prescribed),
        _ => Err(format!("`{s}`: expected `free` or `prescribed`")),
    }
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
    /// The overrides on a preset. `--tip-mass-ratio 0` removes the tip load whatever
    /// `--tip-size` says (a sweep over the ratio starts at the bare boom, never at a silent
    /// ratio of 1); `--tip-size` alone sizes the preset's tip load, or adds one of ratio 1.
    fn apply(&self, request: &mut analysis::AnalysisRequest) -> Result<(), String> {
        if let Some([l, w, h]) = self.tip_size {
            let tip = request.tip_load.get_or_insert_with(TipLoadInput::default);
            tip.size = TipSizeInput {
                along_y_m: l,
                along_x_m: w,
                along_z_m: h,
            };
        }
        if let Some(ratio) = self.tip_mass_ratio {
            if ratio == 0.0 {
                request.tip_load = None;
            } else {
                let tip = request.tip_load.get_or_insert_with(TipLoadInput::default);
                tip.mass_kg = None;
                tip.mass_ratio = Some(ratio);
            }
        }
        if let Some(delta) = self.base_radius_ratio {
            request.hub.base_radius_m = None;
            request.hub.base_radius_ratio = Some(delta);
        }
        if let Some(spin) = &self.spin {
            request.spin = spin.clone();
        }
        let satellite_asked = self.hub_mass_kg.is_some()
            || self.hub_inertia_kg_m2.is_some()
            || self.booms.is_some()
            || self.spin_model.is_some()
            || self.axial_boom_length_m.is_some();
        if !satellite_asked {
            return Ok(());
        }
        let Some(sat) = request.satellite.as_mut() else {
            return Err(
                "--hub-mass-kg, --hub-inertia-kg-m2, --booms, --spin-model and \
                        --axial-boom-length-m need a preset with a satellite (cubesat)"
                    .to_string(),
            );
        };
        if let Some(m) = self.hub_mass_kg {
            sat.hub.mass_kg = m;
        }
        if let Some([a, b, c]) = self.hub_inertia_kg_m2 {
            sat.hub.inertia_kg_m2 = [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
        }
        if let Some(model) = self.spin_model {
            sat.spin = model;
        }
        if let Some(n) = self.booms {
            let Some(pattern) = sat.boom_pattern.as_mut() else {
                return Err("--booms needs a preset whose booms are a pattern".to_string());
            };
            pattern.count = n;
        }
        if let Some(l) = self.axial_boom_length_m {
            analysis::axial::add_axial_boom(request, l)?;
        }
        Ok(())
    }
}

fn main() -> ExitCode {
    boomcuf::heap::keep_freed_memory();
    let cli = Cli::parse();
    match cli.command {
        Command::Preset { name, what_if } => preset(&name, &what_if),
        Command::Analyze {
            file,
            preset,
            files,
        } => match (file, preset) {
            (_, Some(name)) => match analysis::preset(&name) {
                Some(request) => run_request(&request, &files),
                None => unknown_preset(&name),
            },
            (Some(file), None) => analyze(&file, &files),
            (None, None) => unknown_preset(""),
        },
        Command::Study { file, csv, workers } => study(&file, csv, workers),
        Command::Serve(args) => match boomcuf::service::serve(args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("boomcuf serve: {e}");
                ExitCode::from(1)
            }
        },
        Command::Openapi { out, check } => openapi(out, check),
        Command::Export { target } => export(target),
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

fn unknown_preset(name: &str) -> ExitCode {
    let names: Vec<&str> = analysis::presets().iter().map(|(n, _, _)| *n).collect();
    eprintln!(
        "boomcuf: unknown preset `{name}` (available: {})",
        names.join(", ")
    );
    ExitCode::from(2)
}

fn preset(name: &str, what_if: &WhatIf) -> ExitCode {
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

fn analyze(file: &str, files: &OutputFiles) -> ExitCode {
    match load_request(file) {
        Ok(request) => run_valid(&request, files),
        Err(code) => code,
    }
}

/// Reads, parses and validates a request file (`-`: standard input); the exit status (2) on
/// failure, with every problem on stderr.
fn load_request(file: &str) -> Result<analysis::AnalysisRequest, ExitCode> {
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

fn run_request(request: &analysis::AnalysisRequest, files: &OutputFiles) -> ExitCode {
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

/// The `--plots` and `--vtk` files of a result; the exit status (1) on failure. Each file
/// written is named on stderr (stdout is the result JSON).
fn write_files(
    request: &analysis::AnalysisRequest,
    result: &analysis::AnalysisResult,
    files: &OutputFiles,
) -> Result<(), ExitCode> {
    use boomcuf::export::campbell::{csv::campbell_csv, svg::campbell_svg};
    use boomcuf::export::campbell::{view, CampbellOptions, Frame, Model, SpinUnit};
    let write = |dir: &std::path::Path, name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::create_dir_all(dir)
            .and_then(|()| std::fs::write(&path, text))
            .map_err(|e| {
                eprintln!("boomcuf: cannot write {}: {e}", path.display());
                ExitCode::from(1)
            })?;
        eprintln!("boomcuf: wrote {}", path.display());
        Ok::<(), ExitCode>(())
    };
    if let Some(dir) = &files.plots {
        let options = CampbellOptions {
            engine_orders: request.output.engine_orders.clone(),
            frequency_min_hz: files.plot_f_min_hz,
            frequency_max_hz: files.plot_f_max_hz,
            modes: files.plot_modes,
            spin_unit: files
                .plot_spin_unit
                .as_deref()
                .and_then(SpinUnit::parse)
                .unwrap_or_default(),
            ..CampbellOptions::default()
        };
        // The service's checks of the same options, named by their flags.
        options.check(result).map_err(|e| {
            eprintln!(
                "boomcuf: --plot-{}: {}",
                e.field.replace('_', "-"),
                e.message
            );
            ExitCode::from(2)
        })?;
        let rpm = CampbellOptions {
            spin_unit: SpinUnit::Rpm,
            ..options.clone()
        };
        // The default model (the coupled satellite where there is one) in both frames, and
        // with a satellite also the clamped comparison in both, each file saying which it is.
        let inertial = CampbellOptions {
            frame: Frame::Inertial,
            ..options.clone()
        };
        let mut files = vec![
            ("campbell.svg", options.clone(), true),
            ("campbell-rpm.svg", rpm, true),
            ("campbell.csv", options.clone(), false),
            ("campbell-inertial.svg", inertial.clone(), true),
            ("campbell-inertial.csv", inertial, false),
        ];
        if result.satellite.is_some() {
            let clamped = CampbellOptions {
                model: Some(Model::Clamped),
                ..options.clone()
            };
            let clamped_inertial = CampbellOptions {
                frame: Frame::Inertial,
                ..clamped.clone()
            };
            files.push(("campbell-clamped.svg", clamped.clone(), true));
            files.push(("campbell-clamped.csv", clamped, false));
            files.push((
                "campbell-clamped-inertial.svg",
                clamped_inertial.clone(),
                true,
            ));
            files.push(("campbell-clamped-inertial.csv", clamped_inertial, false));
        }
        for (name, opts, svg) in files {
            let shown = view(result, &opts).map_err(|e| {
                eprintln!("boomcuf: cannot draw {name}: {e}");
                ExitCode::from(1)
            })?;
            let text = if svg {
                campbell_svg(&shown, &opts)
            } else {
                campbell_csv(&shown, &opts)
            };
            write(dir, name, &text)?;
        }
    }
    if let Some(dir) = &files.vtk {
        // The clamped boom's (`mode-*`) and, with a satellite, the coupled satellite's
        // (`satellite-mode-*`: hub and every boom).
        let mut sets: Vec<(&str, analysis::result::ModeShapeSet)> =
            mode_shape_sets(request, result)?
                .into_iter()
                .map(|s| ("", s))
                .collect();
        if result.satellite.is_some() {
            for spin in shape_spins(request, result) {
                let set = analysis::satellite_shapes_at(
                    request,
                    spin,
                    &analysis::request::ModeShapeOutput::default(),
                    &analysis::RunSettings::default(),
                )
                .map_err(|e| {
                    eprintln!("boomcuf: the satellite's mode shapes at {spin} rad/s failed: {e}");
                    ExitCode::from(1)
                })?;
                sets.push(("satellite-", set));
            }
        }
        use boomcuf::export::vtu;
        // The collections: per (prefix, mode) over the spin rates, per (prefix, spin) over
        // the modes, in the order written.
        type Collection = Vec<(f64, String)>;
        let mut by_mode: std::collections::BTreeMap<(&str, usize), Collection> =
            std::collections::BTreeMap::new();
        let mut by_spin: Vec<(&str, f64, Collection)> = Vec::new();
        for (prefix, set) in &sets {
            let mut at_spin = Vec::new();
            for mode in &set.modes {
                let text = vtu::mode_vtu(&set.mesh, mode, set.spin_rad_s).map_err(|e| {
                    eprintln!("boomcuf: cannot write the mode shape: {e}");
                    ExitCode::from(1)
                })?;
                let name = format!("{prefix}{}", vtu::file_name(mode.index, set.spin_rad_s));
                write(dir, &name, &text)?;
                by_mode
                    .entry((prefix, mode.index))
                    .or_default()
                    .push((set.spin_rad_s, name.clone()));
                at_spin.push((mode.index as f64, name));
            }
            by_spin.push((prefix, set.spin_rad_s, at_spin));
        }
        for ((prefix, k), files) in &by_mode {
            let name = format!("{prefix}{}", vtu::mode_collection_name(*k));
            write(dir, &name, &vtu::pvd_collection(files))?;
        }
        for (prefix, spin, files) in &by_spin {
            let name = format!("{prefix}{}", vtu::spin_collection_name(*spin));
            write(dir, &name, &vtu::pvd_collection(files))?;
        }
    }
    Ok(())
}

/// The spin rates of the shapes written: the result's mode-shape sets', or else the first
/// and the last spin rate of the sweep.
fn shape_spins(request: &analysis::AnalysisRequest, result: &analysis::AnalysisResult) -> Vec<f64> {
    if !result.mode_shapes.is_empty() {
        return result.mode_shapes.iter().map(|s| s.spin_rad_s).collect();
    }
    let rates = request.spin.rates();
    let mut spins: Vec<f64> = rates
        .first()
        .into_iter()
        .chain(rates.last())
        .copied()
        .collect();
    spins.dedup();
    spins
}

/// The result's mode-shape sets, or (when the request asked for none) those at the first and
/// the last spin rate of the sweep, solved now.
fn mode_shape_sets(
    request: &analysis::AnalysisRequest,
    result: &analysis::AnalysisResult,
) -> Result<Vec<analysis::result::ModeShapeSet>, ExitCode> {
    if !result.mode_shapes.is_empty() {
        return Ok(result.mode_shapes.clone());
    }
    let output = analysis::request::ModeShapeOutput::default();
    shape_spins(request, result)
        .into_iter()
        .map(|spin| {
            analysis::mode_shapes_at(request, spin, &output, &analysis::RunSettings::default())
                .map_err(|e| {
                    eprintln!("boomcuf: mode shapes at {spin} rad/s failed: {e}");
                    ExitCode::from(1)
                })
        })
        .collect()
}

/// `boomcuf study FILE`: the study validated as the service validates it (default limits),
/// its points computed here, the table on stdout; exit status 2 for an invalid study, 1 when
/// a point failed (the table is printed all the same).
fn study(file: &str, csv: bool, workers: Option<u16>) -> ExitCode {
    use boomcuf::trade::{expand, run_study, StudyLimits, StudyProgress, StudyRequest};
    let text = match read_input(file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("boomcuf: cannot read {file}: {e}");
            return ExitCode::from(2);
        }
    };
    let mut de = serde_json::Deserializer::from_str(&text);
    let spec: StudyRequest = match serde_path_to_error::deserialize(&mut de) {
        Ok(s) => s,
        Err(e) => {
            let at = e.path().to_string();
            eprintln!("boomcuf: invalid study: {at}: {}", e.into_inner());
            return ExitCode::from(2);
        }
    };
    let points = match expand(&spec, &StudyLimits::default()) {
        Ok(p) => p,
        Err(errors) => {
            for e in errors {
                eprintln!("boomcuf: invalid study: {e}");
            }
            return ExitCode::from(2);
        }
    };
    let workers = workers.map_or_else(boomcuf::service::config::cores, usize::from);
    let bar = |p: StudyProgress| {
        const WIDTH: usize = 30;
        let filled = (WIDTH * p.done).checked_div(p.total).unwrap_or(WIDTH);
        eprint!(
            "\r[{}{}] {}/{} analyses done, {} running",
            "#".repeat(filled),
            ".".repeat(WIDTH - filled),
            p.done,
            p.total,
            p.running
        );
        if p.done == p.total {
            eprintln!();
        }
    };
    let table = run_study(&spec, &points, workers, &bar);
    let failed = table.rows.iter().any(|r| r.status != "succeeded");
    let code = if csv {
        print!("{}", boomcuf::trade::csv(&table));
        ExitCode::SUCCESS
    } else {
        print_json(&table)
    };
    if failed {
        eprintln!("boomcuf: some points failed (see their `error`)");
        return ExitCode::from(1);
    }
    code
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

fn export(target: ExportTarget) -> ExitCode {
    use boomcuf::export::calculix::{write_deck, DeckOptions, ElementFamily};
    let ExportTarget::Calculix {
        file,
        out,
        element,
        spin,
        elements_along,
        elements_across,
        elements_through,
        grading,
        frd,
    } = target;
    let request = match load_request(&file) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let opts = DeckOptions {
        element: match element {
            ExportElement::Shell => ElementFamily::Shell,
            ExportElement::Solid => ElementFamily::Solid,
        },
        elements_along,
        elements_across,
        elements_through,
        spin_rates_rad_s: spin,
        mode_shapes_to_frd: frd,
        root_grading_exponent: grading.unwrap_or(DeckOptions::default().root_grading_exponent),
        ..DeckOptions::default()
    };
    let deck = match write_deck(&request, &opts) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("boomcuf: cannot export: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(code) = write_deck_files(&out, &deck) {
        return code;
    }
    print_deck_summary(&out, &deck);
    ExitCode::SUCCESS
}

/// Writes each deck to `<out>/<job>.inp`, creating `out`; the exit status on failure.
fn write_deck_files(
    out: &std::path::Path,
    deck: &boomcuf::export::calculix::Deck,
) -> Result<(), ExitCode> {
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("boomcuf: cannot create {}: {e}", out.display());
        return Err(ExitCode::from(1));
    }
    for f in &deck.files {
        let path = out.join(format!("{}.inp", f.job_name));
        if let Err(e) = std::fs::write(&path, &f.inp) {
            eprintln!("boomcuf: cannot write {}: {e}", path.display());
            return Err(ExitCode::from(1));
        }
    }
    Ok(())
}

/// The mesh, the decks written to `out` with the command that runs each, and the notes.
fn print_deck_summary(out: &std::path::Path, deck: &boomcuf::export::calculix::Deck) {
    // A closed pipe on stdout is not a failure: the decks are written.
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    let m = &deck.mesh;
    let _ = writeln!(
        stdout,
        "{} {} elements, {} nodes on the boom{}",
        m.boom_elements,
        m.element_type,
        m.boom_nodes,
        if m.tip_elements > 0 {
            format!(", tip body block of {} C3D20R", m.tip_elements)
        } else {
            String::new()
        }
    );
    for f in &deck.files {
        let _ = writeln!(
            stdout,
            "{}  spin {} rad/s  (cd {} && ccx -i {})",
            out.join(format!("{}.inp", f.job_name)).display(),
            f.spin_rad_s,
            out.display(),
            f.job_name
        );
    }
    for note in &deck.notes {
        let _ = writeln!(stdout, "note: {note}");
    }
}
