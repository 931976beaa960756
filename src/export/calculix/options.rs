//! What the caller may choose (element family, mesh counts, spin rates, modes, job name), the
//! defaults, and the checks that turn the options and a request into a [`Plan`].

use super::section::Section;
use super::{err, ExportError};
use crate::analysis::request::{AnalysisRequest, SectionInput};

/// How the boom wall is discretized.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ElementFamily {
    /// S8R shells on the mid-surface (ccx expands them to C3D20R bricks internally).
    /// Thin-walled sections only (open arc, closed tube).
    #[default]
    Shell,
    /// C3D20R bricks through the wall (arc, tube) or over the rectangle.
    Solid,
}

impl ElementFamily {
    /// The family's name on the command line (`shell`, `solid`).
    pub fn name(self) -> &'static str {
        match self {
            ElementFamily::Shell => "shell",
            ElementFamily::Solid => "solid",
        }
    }
}

/// Mesh and step options. `None` takes the default, which depends on the section and family
/// (see [`DeckOptions::resolved_mesh`]); the defaults are the ones docs/calculix.md shows
/// converged to about 0.1 % on the paper boom's first five frequencies.
#[derive(Clone, Debug, PartialEq)]
pub struct DeckOptions {
    /// Shells or bricks for the boom wall.
    pub element: ElementFamily,
    /// Elements along the boom.
    pub elements_along: Option<usize>,
    /// Elements across the section: along the arc, around the tube, along the width (x).
    pub elements_across: Option<usize>,
    /// Solid elements through the wall (arc, tube) or along the height z (rectangle).
    pub elements_through: Option<usize>,
    /// Element ends at `L (e / n)^p` from the root: `p = 1` uniform, larger: shorter elements
    /// at the clamp (and, with a tip body, at the rigid tip section too: see
    /// [`MeshFacts::shortest_along_m`](super::MeshFacts::shortest_along_m)).
    pub root_grading_exponent: f64,
    /// Spin rates [rad/s]; `None`: the request's.
    pub spin_rates_rad_s: Option<Vec<f64>>,
    /// Modes reported by the complex step; `None`: the request's `output.modes`.
    pub modes: Option<usize>,
    /// Modes of the `*FREQUENCY` step, the basis of ccx's Coriolis projection; `None`:
    /// `max(2 modes, modes + 10)`.
    pub basis_modes: Option<usize>,
    /// C3D20R elements along each edge of the tip block.
    pub tip_block_elements: usize,
    /// Young's modulus of the tip block as a multiple of the boom's.
    pub tip_block_stiffness_factor: f64,
    /// Base name of the jobs (`<job>_<k>.inp`).
    pub job_name: String,
    /// Write the mode shapes (`*NODE FILE`, U) to the `.frd` file.
    pub mode_shapes_to_frd: bool,
}

impl Default for DeckOptions {
    fn default() -> Self {
        DeckOptions {
            element: ElementFamily::Shell,
            elements_along: None,
            elements_across: None,
            elements_through: None,
            root_grading_exponent: 1.5,
            spin_rates_rad_s: None,
            modes: None,
            basis_modes: None,
            tip_block_elements: 1,
            tip_block_stiffness_factor: 100.0,
            job_name: "boom".to_string(),
            mode_shapes_to_frd: false,
        }
    }
}

/// Mesh counts after the defaults are applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshCounts {
    /// Elements along the boom.
    pub along: usize,
    /// Elements across the section (arc, circumference, width).
    pub across: usize,
    /// Elements through the wall (or along the rectangle's height); 0 for shells.
    pub through: usize,
}

impl DeckOptions {
    /// Element counts for a section: the options where given, else the defaults.
    pub fn resolved_mesh(&self, section: &SectionInput) -> MeshCounts {
        let (across, through) = match (section, self.element) {
            (SectionInput::OpenArc { .. }, ElementFamily::Shell) => (16, 0),
            (SectionInput::OpenArc { .. }, ElementFamily::Solid) => (16, 1),
            (SectionInput::ClosedTube { .. }, ElementFamily::Shell) => (24, 0),
            (SectionInput::ClosedTube { .. }, ElementFamily::Solid) => (24, 1),
            (SectionInput::Rectangle { .. }, _) => (4, 4),
        };
        MeshCounts {
            along: self.elements_along.unwrap_or(40),
            across: self.elements_across.unwrap_or(across),
            through: match self.element {
                ElementFamily::Shell => 0,
                ElementFamily::Solid => self.elements_through.unwrap_or(through),
            },
        }
    }
}

/// The checked options for one request: what the mesh and the steps are made of.
#[derive(Clone, Debug)]
pub(super) struct Plan {
    pub(super) counts: MeshCounts,
    pub(super) spin_rates_rad_s: Vec<f64>,
    /// Modes of the complex (Coriolis) step.
    pub(super) modes: usize,
    /// Modes of the `*FREQUENCY` step.
    pub(super) basis_modes: usize,
}

impl Plan {
    /// Checks the options against the request and its section, and applies the defaults; the
    /// first problem found is the error.
    pub(super) fn new(
        req: &AnalysisRequest,
        opts: &DeckOptions,
        section: &Section,
    ) -> Result<Plan, ExportError> {
        let counts = checked_counts(req, opts, section)?;
        check_real(
            "options.root_grading_exponent",
            opts.root_grading_exponent,
            (1.0, 4.0),
            "[1, 4]",
        )?;
        check_real(
            "options.tip_block_stiffness_factor",
            opts.tip_block_stiffness_factor,
            (1.0, 1e6),
            "[1, 1e6]",
        )?;
        check_job_name(&opts.job_name)?;
        let spin_rates_rad_s = checked_spin_rates_rad_s(req, opts)?;
        let modes = opts.modes.unwrap_or(req.output.modes);
        check_count("options.modes", modes, 1, 1000)?;
        let basis_modes = opts.basis_modes.unwrap_or((2 * modes).max(modes + 10));
        if basis_modes < modes {
            return Err(err(
                "options.basis_modes",
                format!("{basis_modes} must be at least the number of modes ({modes})"),
            ));
        }
        Ok(Plan {
            counts,
            spin_rates_rad_s,
            modes,
            basis_modes,
        })
    }
}

/// The element counts (defaults applied) and the tip block's, each within its range.
fn checked_counts(
    req: &AnalysisRequest,
    opts: &DeckOptions,
    section: &Section,
) -> Result<MeshCounts, ExportError> {
    let counts = opts.resolved_mesh(&req.boom.section);
    let min_across = if section.periodic() { 3 } else { 1 };
    check_count("options.elements_along", counts.along, 1, 100_000)?;
    check_count("options.elements_across", counts.across, min_across, 10_000)?;
    if opts.element == ElementFamily::Solid {
        check_count("options.elements_through", counts.through, 1, 1_000)?;
    }
    check_count("options.tip_block_elements", opts.tip_block_elements, 1, 20)?;
    Ok(counts)
}

/// The option's spin rates (each finite, in [0, 1e4] rad/s), or the request's.
fn checked_spin_rates_rad_s(
    req: &AnalysisRequest,
    opts: &DeckOptions,
) -> Result<Vec<f64>, ExportError> {
    let Some(rates) = &opts.spin_rates_rad_s else {
        return Ok(req.spin.rates());
    };
    if rates.is_empty() {
        return Err(err(
            "options.spin_rates_rad_s",
            "give at least one spin rate",
        ));
    }
    for (i, &w) in rates.iter().enumerate() {
        check_real(
            &format!("options.spin_rates_rad_s/{i}"),
            w,
            (0.0, 1e4),
            "[0, 10000] rad/s",
        )?;
    }
    Ok(rates.clone())
}

fn check_job_name(job_name: &str) -> Result<(), ExportError> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    if job_name.is_empty() || !job_name.chars().all(allowed) {
        return Err(err(
            "options.job_name",
            format!("`{job_name}` must be non-empty ASCII letters, digits, `_` or `-`"),
        ));
    }
    Ok(())
}

fn check_count(field: &str, v: usize, lo: usize, hi: usize) -> Result<(), ExportError> {
    if v < lo || v > hi {
        return Err(err(
            field,
            format!("{v} is out of range: allowed {lo}..={hi}"),
        ));
    }
    Ok(())
}

/// `v` finite and in `[lo, hi]`; `allowed` is how the message states the range.
fn check_real(field: &str, v: f64, (lo, hi): (f64, f64), allowed: &str) -> Result<(), ExportError> {
    if !v.is_finite() || !(lo..=hi).contains(&v) {
        return Err(err(
            field,
            format!("{v} is out of range: allowed {allowed}"),
        ));
    }
    Ok(())
}
