//! The files `boomcuf analyze` writes beside the result: the Campbell diagrams of `--plots`
//! (SVG and CSV, as the service draws them) and the VTK mode shapes of `--vtk`.

use super::analyze::OutputFiles;
use boomcuf::analysis::{self, result::ModeShapeSet, AnalysisRequest, AnalysisResult};
use boomcuf::export::campbell::{csv::campbell_csv, svg::campbell_svg};
use boomcuf::export::campbell::{view, CampbellOptions, Frame, Model, SpinUnit};
use boomcuf::export::vtu;
use std::path::Path;
use std::process::ExitCode;

/// The `--plots` and `--vtk` files of a result; the exit status (1) on failure. Each file
/// written is named on stderr (stdout is the result JSON).
pub(super) fn write_files(
    request: &AnalysisRequest,
    result: &AnalysisResult,
    files: &OutputFiles,
) -> Result<(), ExitCode> {
    if let Some(dir) = &files.plots {
        write_plots(dir, request, result, files)?;
    }
    if let Some(dir) = &files.vtk {
        write_vtk(dir, request, result)?;
    }
    Ok(())
}

/// Writes `text` to `dir/name` (creating `dir`) and names the file on stderr.
fn write(dir: &Path, name: &str, text: &str) -> Result<(), ExitCode> {
    let path = dir.join(name);
    std::fs::create_dir_all(dir)
        .and_then(|()| std::fs::write(&path, text))
        .map_err(|e| {
            eprintln!("boomcuf: cannot write {}: {e}", path.display());
            ExitCode::from(1)
        })?;
    eprintln!("boomcuf: wrote {}", path.display());
    Ok(())
}

/// The Campbell diagrams of `--plots` in `dir`.
fn write_plots(
    dir: &Path,
    request: &AnalysisRequest,
    result: &AnalysisResult,
    files: &OutputFiles,
) -> Result<(), ExitCode> {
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
    for (name, opts, svg) in plot_files(&options, result.satellite.is_some()) {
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
    Ok(())
}

/// The plots' file names, their options and whether each is an SVG (else a CSV): the default
/// model (the coupled satellite where there is one) in both frames, and with a satellite also
/// the clamped comparison in both, each file saying which it is.
fn plot_files(
    options: &CampbellOptions,
    satellite: bool,
) -> Vec<(&'static str, CampbellOptions, bool)> {
    let rpm = CampbellOptions {
        spin_unit: SpinUnit::Rpm,
        ..options.clone()
    };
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
    if satellite {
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
    files
}

/// The mode shapes of `--vtk` in `dir`, with their ParaView collections.
fn write_vtk(
    dir: &Path,
    request: &AnalysisRequest,
    result: &AnalysisResult,
) -> Result<(), ExitCode> {
    let sets = vtk_sets(request, result)?;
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
    Ok(())
}

/// The sets of `--vtk` with their file-name prefixes: the clamped boom's (`mode-*`) and, with
/// a satellite, the coupled satellite's (`satellite-mode-*`: hub and every boom).
fn vtk_sets(
    request: &AnalysisRequest,
    result: &AnalysisResult,
) -> Result<Vec<(&'static str, ModeShapeSet)>, ExitCode> {
    let mut sets: Vec<(&str, ModeShapeSet)> = mode_shape_sets(request, result)?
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
    Ok(sets)
}

/// The spin rates of the shapes written: the result's mode-shape sets', or else the first
/// and the last spin rate of the sweep.
fn shape_spins(request: &AnalysisRequest, result: &AnalysisResult) -> Vec<f64> {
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
    request: &AnalysisRequest,
    result: &AnalysisResult,
) -> Result<Vec<ModeShapeSet>, ExitCode> {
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
