//! `boomcuf export`: input decks for another FE code (CalculiX), to cross-check an answer.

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
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub(super) enum ExportElement {
    Shell,
    Solid,
}

/// Writes the decks of `target` and prints where they are.
pub(super) fn export(target: ExportTarget) -> ExitCode {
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
