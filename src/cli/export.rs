//! `boomcuf export`: input decks for another FE code (CalculiX), to cross-check an answer;
//! the satellite's modal model for attitude simulators (`export modal`).

use super::analyze::load_request;
use clap::Subcommand;
use std::process::ExitCode;

#[derive(Subcommand)]
pub(super) enum ExportTarget {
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
    /// The satellite's modal model for attitude simulators (hybrid coordinates: each boom's
    /// clamped modes at one spin rate, their participation factors about the centre of mass,
    /// the Coriolis and centrifugal terms; docs/satellite.md section 13), as JSON on standard
    /// output or in `--out`; `--format 42` the same as the 42 simulator's flexible-body file.
    Modal {
        /// Path of the request (with a `satellite`), or `-` for standard input.
        file: String,
        /// Spin rate the clamped modes are computed at [rad/s], 0 to 1e4.
        #[arg(long, value_name = "RAD_S")]
        spin_rad_s: f64,
        /// Modes kept per boom, 1 to 200 (default, or more than a boom's component basis
        /// holds: every mode of its basis).
        #[arg(long, value_name = "N")]
        modes: Option<usize>,
        /// Write to this file instead of standard output.
        #[arg(long, value_name = "FILE")]
        out: Option<std::path::PathBuf>,
        /// `json`, or `42`: the flexible-body input file of NASA Goddard's 42 simulator.
        #[arg(long, value_enum, default_value = "json")]
        format: ModalFormat,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum ModalFormat {
    Json,
    #[value(name = "42")]
    Flex42,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub(super) enum ExportElement {
    Shell,
    Solid,
}

/// Writes the decks of `target` and prints where they are (or the modal model).
pub(super) fn export(target: ExportTarget) -> ExitCode {
    use boomcuf::export::calculix::{write_deck, DeckOptions, ElementFamily};
    let (file, out, element, spin, elements_along, elements_across, elements_through, grading, frd) =
        match target {
            ExportTarget::Modal {
                file,
                spin_rad_s,
                modes,
                out,
                format,
            } => return export_modal(&file, spin_rad_s, modes, out.as_deref(), format),
            ExportTarget::Calculix {
                file,
                out,
                element,
                spin,
                elements_along,
                elements_across,
                elements_through,
                grading,
                frd,
            } => (
                file,
                out,
                element,
                spin,
                elements_along,
                elements_across,
                elements_through,
                grading,
                frd,
            ),
        };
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

/// `boomcuf export modal`: the modal model of a request's satellite at `spin_rad_s`, as JSON
/// on standard output or in `out`. Exit status 2 for a bad request or argument (naming the
/// flag and its range), 1 when the solver or the output fails.
fn export_modal(
    file: &str,
    spin_rad_s: f64,
    modes: Option<usize>,
    out: Option<&std::path::Path>,
    format: ModalFormat,
) -> ExitCode {
    use boomcuf::analysis::modal::{modal_model_of, ModalError};
    let request = match load_request(file) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let model = match modal_model_of(
        &request,
        spin_rad_s,
        modes,
        &boomcuf::analysis::RunSettings::default(),
    ) {
        Ok(m) => m,
        Err(ModalError::Field(f)) => {
            let flag = match f.pointer.as_str() {
                "spin" => "--spin-rad-s",
                "modes" => "--modes",
                other => other,
            };
            eprintln!("boomcuf: {flag}: {}", f.message);
            return ExitCode::from(2);
        }
        Err(e @ ModalError::NoSatellite(_)) => {
            eprintln!("boomcuf: cannot export the modal model: {e}");
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("boomcuf: cannot export the modal model: {e}");
            return ExitCode::from(1);
        }
    };
    let text = if format == ModalFormat::Flex42 {
        match boomcuf::export::flex42::flex_file_42(&model) {
            Ok(t) => t.trim_end().to_string(),
            Err(e) => {
                eprintln!("boomcuf: --spin-rad-s: {e}");
                return ExitCode::from(2);
            }
        }
    } else {
        match serde_json::to_string_pretty(&model) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("boomcuf: cannot write the modal model: {e}");
                return ExitCode::from(1);
            }
        }
    };
    match out {
        Some(path) => {
            if let Err(e) = std::fs::write(path, text + "\n") {
                eprintln!("boomcuf: cannot write {}: {e}", path.display());
                return ExitCode::from(1);
            }
        }
        None => {
            use std::io::Write as _;
            // A closed pipe on stdout is not a failure of the model.
            let _ = writeln!(std::io::stdout().lock(), "{text}");
        }
    }
    ExitCode::SUCCESS
}
