//! CalculiX (`ccx` 2.20) input decks for an analysis request, and the `.dat` frequency parser.
//!
//! The deck reproduces the solver's problem in a general 3-D finite-element code: the boom as
//! S8R shells on the mid-surface or C3D20R solids, clamped at `y = r0`, the tip body as a block
//! of C3D20R elements with the body's mass, centre and inertia (rigidly joined to a rigid tip
//! section), a linear static step with the centrifugal load, a perturbed `*FREQUENCY` step
//! (stress stiffening and spin softening) and `*COMPLEX FREQUENCY, CORIOLIS`. Which terms ccx
//! includes, and why the tip body is a block and not `*MASS`, is in docs/calculix.md.
//!
//! Plain data in, text out: no I/O here (see [`super::ccx_run`] for running ccx).

use crate::analysis::request::{AnalysisRequest, SectionInput, TipLoadInput};
use crate::analysis::{validate, Limits};
use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::fmt::Write as _;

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
    pub element: ElementFamily,
    /// Elements along the boom.
    pub elements_along: Option<usize>,
    /// Elements across the section: along the arc, around the tube, along the width (x).
    pub elements_across: Option<usize>,
    /// Solid elements through the wall (arc, tube) or along the height z (rectangle).
    pub elements_through: Option<usize>,
    /// Element ends at `L (e / n)^p` from the root: `p = 1` uniform, larger: shorter elements
    /// at the clamp (and, with a tip body, at the rigid tip section too: see
    /// [`MeshFacts::shortest_along_m`]).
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
    pub along: usize,
    pub across: usize,
    /// 0 for shells.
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

/// A problem with the request or the options; `field` is a JSON pointer into the request
/// (`/boom/section/kind`) or the option's name (`options.elements_along`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ExportError {
    pub field: String,
    pub message: String,
}

fn err(field: &str, message: impl Into<String>) -> ExportError {
    ExportError {
        field: field.to_string(),
        message: message.into(),
    }
}

/// One ccx job: the `.inp` text for one spin rate.
#[derive(Clone, Debug, PartialEq)]
pub struct DeckFile {
    /// Job name: write `inp` to `<job_name>.inp` and run `ccx -i <job_name>`.
    pub job_name: String,
    pub spin_rad_s: f64,
    pub inp: String,
    /// Modes asked of the `*FREQUENCY` step and of the complex (Coriolis) step; the latter is 0
    /// when the deck has none (no spin, or the request has `model.coriolis = false`).
    pub frequency_modes: usize,
    pub complex_modes: usize,
    /// The tip body's rigid joint, when the deck has one (see [`rigid_joint_stiffness_kg_m2_s2`]).
    pub rigid_joint: Option<RigidJoint>,
}

/// The `*RIGID BODY` that joins the tip body to the tip section: its nodes and coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidJoint {
    pub ref_node: usize,
    pub rot_node: usize,
    /// Position of the reference node [m].
    pub ref_m: [f64; 3],
    /// The constrained nodes and their positions [m].
    pub nodes: Vec<(usize, [f64; 3])>,
    /// First free node and element numbers, for the correction's extra node and springs.
    pub next_node: usize,
    pub next_element: usize,
}

/// What the decks contain (the same mesh for every spin rate).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshFacts {
    pub element_type: &'static str,
    pub counts: MeshCounts,
    pub boom_nodes: usize,
    pub boom_elements: usize,
    /// Block elements and nodes of the tip body (0 without one).
    pub tip_nodes: usize,
    pub tip_elements: usize,
    /// Shortest and longest element along the boom [m].
    pub shortest_along_m: f64,
    pub longest_along_m: f64,
    pub area_m2: f64,
    pub boom_mass_kg: f64,
    pub base_radius_m: f64,
    pub tip_mass_kg: Option<f64>,
    /// Tip body inertia about its centre of mass, axes x, y, z [kg m^2].
    pub tip_inertia_kg_m2: Option<[f64; 3]>,
    /// Tip body centre of mass in the hub frame [m].
    pub tip_centre_m: Option<[f64; 3]>,
}

/// The decks for a request, one per spin rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Deck {
    pub files: Vec<DeckFile>,
    pub mesh: MeshFacts,
    /// What differs from the boomcuf model (e.g. the prestress model ccx always uses).
    pub notes: Vec<String>,
}

/// Geometry of the section, centred on its area centroid and rotated.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Arc { r: f64, theta: f64, h: f64 },
    Tube { r: f64, h: f64 },
    Rect { w: f64, hz: f64 },
}

#[derive(Clone, Copy, Debug)]
struct Section {
    shape: Shape,
    rotation_rad: f64,
    /// Arc: distance of the area centroid from the arc centre [m].
    centroid_m: f64,
}

impl Section {
    fn new(input: &SectionInput) -> Section {
        match *input {
            SectionInput::OpenArc {
                radius_m,
                angle_rad,
                thickness_m,
                rotation_rad,
            } => Section {
                shape: Shape::Arc {
                    r: radius_m,
                    theta: angle_rad,
                    h: thickness_m,
                },
                rotation_rad,
                centroid_m: arc_centroid_m(radius_m, angle_rad, thickness_m),
            },
            SectionInput::ClosedTube {
                radius_m,
                thickness_m,
                rotation_rad,
            } => Section {
                shape: Shape::Tube {
                    r: radius_m,
                    h: thickness_m,
                },
                rotation_rad,
                centroid_m: 0.0,
            },
            SectionInput::Rectangle {
                width_m,
                height_m,
                rotation_rad,
            } => Section {
                shape: Shape::Rect {
                    w: width_m,
                    hz: height_m,
                },
                rotation_rad,
                centroid_m: 0.0,
            },
        }
    }

    fn area_m2(&self) -> f64 {
        match self.shape {
            Shape::Arc { r, theta, h } => theta * r * h,
            Shape::Tube { r, h } => 2.0 * PI * r * h,
            Shape::Rect { w, hz } => w * hz,
        }
    }

    fn periodic(&self) -> bool {
        matches!(self.shape, Shape::Tube { .. })
    }

    /// `(x, z)` of the point at fraction `u` across (arc angle, tube angle, width) and `t`
    /// through (wall thickness, height; 0.5 is the mid-surface).
    fn point(&self, u: f64, t: f64) -> (f64, f64) {
        let (x, z) = match self.shape {
            Shape::Arc { r, theta, h } => {
                let phi = theta * (u - 0.5);
                let rho = r + h * (t - 0.5);
                (rho * phi.sin(), rho * phi.cos() - self.centroid_m)
            }
            Shape::Tube { r, h } => {
                let phi = 2.0 * PI * u;
                let rho = r + h * (t - 0.5);
                (rho * phi.sin(), rho * phi.cos())
            }
            Shape::Rect { w, hz } => (w * (u - 0.5), hz * (t - 0.5)),
        };
        let (s, c) = self.rotation_rad.sin_cos();
        (x * c + z * s, -x * s + z * c)
    }

    fn thickness_m(&self) -> Option<f64> {
        match self.shape {
            Shape::Arc { h, .. } | Shape::Tube { h, .. } => Some(h),
            Shape::Rect { .. } => None,
        }
    }
}

/// Distance of the centroid of a thin annular sector (mid radius `r`, angle `theta`,
/// thickness `h`) from its centre: `(2/3) (ro^3 - ri^3) / (ro^2 - ri^2) sin(a) / a`, `a = theta/2`.
pub fn arc_centroid_m(r: f64, theta: f64, h: f64) -> f64 {
    let (ro, ri) = (r + 0.5 * h, r - 0.5 * h);
    let a = 0.5 * theta;
    (2.0 / 3.0) * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri) * a.sin() / a
}

/// Base radius `r0` [m] of a request.
pub fn base_radius_m(req: &AnalysisRequest) -> f64 {
    match (req.hub.base_radius_m, req.hub.base_radius_ratio) {
        (Some(r0), _) => r0,
        (None, Some(delta)) => delta * req.boom.length_m,
        (None, None) => 0.0,
    }
}

/// The tip body's mass [kg] (`mass_kg`, or `mass_ratio` times the boom mass), if positive.
pub fn tip_mass_kg(tip: &TipLoadInput, boom_mass_kg: f64) -> Option<f64> {
    let m = match (tip.mass_kg, tip.mass_ratio) {
        (Some(m), _) => m,
        (None, Some(r)) => r * boom_mass_kg,
        (None, None) => return None,
    };
    (m > 0.0).then_some(m)
}

/// Inertia of a homogeneous cuboid about its centre, axes x, y, z, for edges along y, x, z.
pub fn cuboid_inertia_kg_m2(
    mass_kg: f64,
    along_y_m: f64,
    along_x_m: f64,
    along_z_m: f64,
) -> [f64; 3] {
    let k = mass_kg / 12.0;
    let (ly, lx, lz) = (along_y_m, along_x_m, along_z_m);
    [
        k * (ly * ly + lz * lz),
        k * (lx * lx + lz * lz),
        k * (lx * lx + ly * ly),
    ]
}

/// S8R: corners counter-clockwise, then mid-sides, as (across, along) half-element offsets.
const S8R_OFFSETS: [(usize, usize); 8] = [
    (0, 0),
    (2, 0),
    (2, 2),
    (0, 2),
    (1, 0),
    (2, 1),
    (1, 2),
    (0, 1),
];

/// C3D20R: (xi, eta, zeta) half-element offsets of the 20 nodes in ccx order.
const C3D20_OFFSETS: [(usize, usize, usize); 20] = [
    (0, 0, 0),
    (2, 0, 0),
    (2, 2, 0),
    (0, 2, 0),
    (0, 0, 2),
    (2, 0, 2),
    (2, 2, 2),
    (0, 2, 2),
    (1, 0, 0),
    (2, 1, 0),
    (1, 2, 0),
    (0, 1, 0),
    (1, 0, 2),
    (2, 1, 2),
    (1, 2, 2),
    (0, 1, 2),
    (0, 0, 1),
    (2, 0, 1),
    (2, 2, 1),
    (0, 2, 1),
];

/// A structured grid of quadratic serendipity nodes over (across u, through t, along w), in
/// half-element index units; `nt = 0` is a surface (shell) grid.
struct Grid {
    nu: usize,
    nt: usize,
    nw: usize,
    periodic_u: bool,
    /// Node ids (1-based; 0: not a node of the serendipity mesh).
    ids: Vec<usize>,
}

impl Grid {
    fn su(&self) -> usize {
        if self.periodic_u {
            2 * self.nu
        } else {
            2 * self.nu + 1
        }
    }
    fn st(&self) -> usize {
        2 * self.nt + 1
    }
    fn sw(&self) -> usize {
        2 * self.nw + 1
    }
    fn index(&self, iu: usize, it: usize, iw: usize) -> usize {
        let iu = iu % self.su();
        (iw * self.st() + it) * self.su() + iu
    }
    fn id(&self, iu: usize, it: usize, iw: usize) -> usize {
        self.ids[self.index(iu, it, iw)]
    }

    /// Numbers the nodes from `first_id`, along-major; returns the grid and the grid indices of
    /// each node in id order.
    fn new(
        nu: usize,
        nt: usize,
        nw: usize,
        periodic_u: bool,
        first_id: usize,
    ) -> (Grid, Vec<(usize, usize, usize)>) {
        let mut g = Grid {
            nu,
            nt,
            nw,
            periodic_u,
            ids: Vec::new(),
        };
        g.ids = vec![0; g.su() * g.st() * g.sw()];
        let mut order = Vec::new();
        for iw in 0..g.sw() {
            for it in 0..g.st() {
                for iu in 0..g.su() {
                    let odd = (iu % 2) + (it % 2) + (iw % 2);
                    if odd <= 1 {
                        let k = g.index(iu, it, iw);
                        g.ids[k] = first_id + order.len();
                        order.push((iu, it, iw));
                    }
                }
            }
        }
        (g, order)
    }

    fn shells(&self) -> Vec<Vec<usize>> {
        let mut out = Vec::with_capacity(self.nu * self.nw);
        for ew in 0..self.nw {
            for eu in 0..self.nu {
                out.push(
                    S8R_OFFSETS
                        .iter()
                        .map(|&(du, dw)| self.id(2 * eu + du, 0, 2 * ew + dw))
                        .collect(),
                );
            }
        }
        out
    }

    /// C3D20R bricks; `pos` gives node coordinates by id, used to orient each brick so that
    /// its Jacobian is positive.
    fn bricks(&self, pos: &dyn Fn(usize) -> [f64; 3]) -> Vec<Vec<usize>> {
        let mut out = Vec::with_capacity(self.nu * self.nt * self.nw);
        for ew in 0..self.nw {
            for et in 0..self.nt {
                for eu in 0..self.nu {
                    let (u0, t0, w0) = (2 * eu, 2 * et, 2 * ew);
                    let make = |swap: bool| -> Vec<usize> {
                        C3D20_OFFSETS
                            .iter()
                            .map(|&(a, b, c)| {
                                let (du, dt) = if swap { (b, a) } else { (a, b) };
                                self.id(u0 + du, t0 + dt, w0 + c)
                            })
                            .collect()
                    };
                    let el = make(false);
                    if orientation(&el, pos) > 0.0 {
                        out.push(el);
                    } else {
                        out.push(make(true));
                    }
                }
            }
        }
        out
    }
}

/// Sign of the brick's Jacobian at its first corner (triple product of its edges there).
fn orientation(el: &[usize], pos: &dyn Fn(usize) -> [f64; 3]) -> f64 {
    let p1 = pos(el[0]);
    let d = |k: usize| {
        let q = pos(el[k]);
        [q[0] - p1[0], q[1] - p1[1], q[2] - p1[2]]
    };
    let (a, b, c) = (d(1), d(3), d(4));
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Element ends along the boom from the root: `L s^p` (`s = e / n`), or with `both_ends`
/// (a rigid tip section: its warping boundary layer wants short elements too)
/// `L s^p / (s^p + (1 - s)^p)`.
fn element_ends_m(length_m: f64, n: usize, p: f64, both_ends: bool) -> Vec<f64> {
    (0..=n)
        .map(|e| {
            let s = e as f64 / n as f64;
            let g = if both_ends {
                let (a, b) = (s.powf(p), (1.0 - s).powf(p));
                a / (a + b)
            } else {
                s.powf(p)
            };
            length_m * g
        })
        .collect()
}

/// The mesh of one request (shared by all spin rates).
struct Mesh {
    nodes: Vec<[f64; 3]>,
    boom_elements: Vec<Vec<usize>>,
    boom_type: &'static str,
    tip_elements: Vec<Vec<usize>>,
    root: Vec<usize>,
    /// Nodes tied into the rigid tip body (tip section plus block face or whole block).
    rigid: Vec<usize>,
    ref_node: Option<usize>,
    rot_node: Option<usize>,
    boom_node_count: usize,
}

struct Tip {
    mass_kg: f64,
    edges_yxz_m: [f64; 3],
    centre_m: [f64; 3],
    inertia_kg_m2: [f64; 3],
}

fn build_mesh(
    section: &Section,
    counts: MeshCounts,
    element: ElementFamily,
    r0: f64,
    length_m: f64,
    grading: f64,
    tip: Option<(&Tip, usize)>,
) -> Mesh {
    let ends = element_ends_m(length_m, counts.along, grading, tip.is_some());
    let rows = counts.along;
    let y_of = |iw: usize| -> f64 {
        if iw.is_multiple_of(2) {
            ends[iw / 2]
        } else {
            0.5 * (ends[iw / 2] + ends[iw / 2 + 1])
        }
    };
    let (grid, order) = Grid::new(counts.across, counts.through, rows, section.periodic(), 1);
    let nu_half = (2 * counts.across) as f64;
    let nodes: Vec<[f64; 3]> = order
        .iter()
        .map(|&(iu, it, iw)| {
            let u = iu as f64 / nu_half;
            let t = if counts.through == 0 {
                0.5
            } else {
                it as f64 / (2 * counts.through) as f64
            };
            let (x, z) = section.point(u, t);
            [x, r0 + y_of(iw), z]
        })
        .collect();
    let (boom_elements, boom_type) = match element {
        ElementFamily::Shell => (grid.shells(), "S8R"),
        ElementFamily::Solid => {
            let pos = |id: usize| nodes[id - 1];
            (grid.bricks(&pos), "C3D20R")
        }
    };
    let at_along = |iw: usize| -> Vec<usize> {
        let mut v: Vec<usize> = order
            .iter()
            .enumerate()
            .filter(|(_, &(_, _, w))| w == iw)
            .map(|(k, _)| k + 1)
            .collect();
        v.sort_unstable();
        v
    };
    let root = at_along(0);
    let tip_section = at_along(2 * rows);
    let boom_node_count = nodes.len();
    let mut mesh = Mesh {
        nodes,
        boom_elements,
        boom_type,
        tip_elements: Vec::new(),
        root,
        rigid: Vec::new(),
        ref_node: None,
        rot_node: None,
        boom_node_count,
    };
    if let Some((tip, nb)) = tip {
        let [ly, lx, lz] = tip.edges_yxz_m;
        let [cx, cy, cz] = tip.centre_m;
        let (bgrid, border) = Grid::new(nb, nb, nb, false, mesh.nodes.len() + 1);
        let h = (2 * nb) as f64;
        for &(iu, it, iw) in &border {
            mesh.nodes.push([
                cx + lx * (iu as f64 / h - 0.5),
                cy + ly * (iw as f64 / h - 0.5),
                cz + lz * (it as f64 / h - 0.5),
            ]);
        }
        let all = mesh.nodes.clone();
        let pos = |id: usize| all[id - 1];
        mesh.tip_elements = bgrid.bricks(&pos);
        let mut rigid: BTreeSet<usize> = tip_section.into_iter().collect();
        // The block's near face and the tip section form one rigid body.
        for (k, &(_, _, iw)) in border.iter().enumerate() {
            if iw == 0 {
                rigid.insert(boom_node_count + k + 1);
            }
        }
        mesh.rigid = rigid.into_iter().collect();
        let y_plane = r0 + length_m;
        mesh.nodes.push([0.0, y_plane, 0.0]);
        mesh.ref_node = Some(mesh.nodes.len());
        mesh.nodes.push([0.0, y_plane, 0.0]);
        mesh.rot_node = Some(mesh.nodes.len());
    }
    mesh
}

fn push_id_list(out: &mut String, ids: &[usize]) {
    for chunk in ids.chunks(16) {
        let line: Vec<String> = chunk.iter().map(|i| i.to_string()).collect();
        out.push_str(&line.join(","));
        out.push_str(",\n");
    }
}

fn push_elements(out: &mut String, first_id: usize, elements: &[Vec<usize>]) {
    for (k, el) in elements.iter().enumerate() {
        let _ = write!(out, "{}", first_id + k);
        for (j, n) in el.iter().enumerate() {
            // ccx reads at most 16 entries per line; continue after the 15th node.
            if j == 15 {
                out.push_str(",\n");
                let _ = write!(out, "{n}");
            } else {
                let _ = write!(out, ",{n}");
            }
        }
        out.push('\n');
    }
}

fn num(v: f64) -> String {
    format!("{v:.12e}")
}

/// Writes the CalculiX decks for `req`, one per spin rate. The request is validated first
/// (geometry, material, tip load, hub, spin; not the CUF model's size limits).
pub fn write_deck(req: &AnalysisRequest, opts: &DeckOptions) -> Result<Deck, ExportError> {
    let unlimited = Limits::unlimited();
    if let Err(errors) = validate(req, &unlimited) {
        if let Some(e) = errors.into_iter().next() {
            return Err(err(&e.pointer, e.message));
        }
    }
    let section = Section::new(&req.boom.section);
    if opts.element == ElementFamily::Shell && section.thickness_m().is_none() {
        return Err(err(
            "/boom/section/kind",
            "shell elements need a thin-walled section (open_arc or closed_tube); use the solid element family for a rectangle",
        ));
    }
    let counts = opts.resolved_mesh(&req.boom.section);
    let min_across = if section.periodic() { 3 } else { 1 };
    check_count("options.elements_along", counts.along, 1, 100_000)?;
    check_count("options.elements_across", counts.across, min_across, 10_000)?;
    if opts.element == ElementFamily::Solid {
        check_count("options.elements_through", counts.through, 1, 1_000)?;
    }
    check_count("options.tip_block_elements", opts.tip_block_elements, 1, 20)?;
    let p = opts.root_grading_exponent;
    if !p.is_finite() || !(1.0..=4.0).contains(&p) {
        return Err(err(
            "options.root_grading_exponent",
            format!("{p} is out of range: allowed [1, 4]"),
        ));
    }
    for (field, v) in [(
        "options.tip_block_stiffness_factor",
        opts.tip_block_stiffness_factor,
    )] {
        if !v.is_finite() || !(1.0..=1e6).contains(&v) {
            return Err(err(field, format!("{v} is out of range: allowed [1, 1e6]")));
        }
    }
    if opts.job_name.is_empty()
        || !opts
            .job_name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(err(
            "options.job_name",
            format!(
                "`{}` must be non-empty ASCII letters, digits, `_` or `-`",
                opts.job_name
            ),
        ));
    }
    let rates = match &opts.spin_rates_rad_s {
        Some(v) => {
            if v.is_empty() {
                return Err(err(
                    "options.spin_rates_rad_s",
                    "give at least one spin rate",
                ));
            }
            for (i, &w) in v.iter().enumerate() {
                if !w.is_finite() || !(0.0..=1e4).contains(&w) {
                    return Err(err(
                        &format!("options.spin_rates_rad_s/{i}"),
                        format!("{w} is out of range: allowed [0, 10000] rad/s"),
                    ));
                }
            }
            v.clone()
        }
        None => req.spin.rates(),
    };
    let modes = opts.modes.unwrap_or(req.output.modes);
    check_count("options.modes", modes, 1, 1000)?;
    let basis = opts.basis_modes.unwrap_or((2 * modes).max(modes + 10));
    if basis < modes {
        return Err(err(
            "options.basis_modes",
            format!("{basis} must be at least the number of modes ({modes})"),
        ));
    }

    let mat = &req.material;
    let length_m = req.boom.length_m;
    let r0 = base_radius_m(req);
    let area_m2 = section.area_m2();
    let boom_mass_kg = mat.density_kg_m3 * area_m2 * length_m;
    let tip = req.tip_load.as_ref().and_then(|t| {
        tip_mass_kg(t, boom_mass_kg).map(|m| {
            let (ly, lx, lz) = (t.size.along_y_m, t.size.along_x_m, t.size.along_z_m);
            Tip {
                mass_kg: m,
                edges_yxz_m: [ly, lx, lz],
                centre_m: [
                    t.offset_m[0],
                    r0 + length_m + 0.5 * ly + t.offset_m[1],
                    t.offset_m[2],
                ],
                inertia_kg_m2: cuboid_inertia_kg_m2(m, ly, lx, lz),
            }
        })
    });
    let mesh = build_mesh(
        &section,
        counts,
        opts.element,
        r0,
        length_m,
        p,
        tip.as_ref().map(|t| (t, opts.tip_block_elements)),
    );
    let axis = {
        let a = req.hub.spin_axis;
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        [a[0] / n, a[1] / n, a[2] / n]
    };
    let ends = element_ends_m(length_m, counts.along, p, tip.is_some());
    let lens: Vec<f64> = ends.windows(2).map(|w| w[1] - w[0]).collect();
    let facts = MeshFacts {
        element_type: mesh.boom_type,
        counts,
        boom_nodes: mesh.boom_node_count,
        boom_elements: mesh.boom_elements.len(),
        tip_nodes: mesh.nodes.len() - mesh.boom_node_count,
        tip_elements: mesh.tip_elements.len(),
        shortest_along_m: lens.iter().copied().fold(f64::INFINITY, f64::min),
        longest_along_m: lens.iter().copied().fold(0.0, f64::max),
        area_m2,
        boom_mass_kg,
        base_radius_m: r0,
        tip_mass_kg: tip.as_ref().map(|t| t.mass_kg),
        tip_inertia_kg_m2: tip.as_ref().map(|t| t.inertia_kg_m2),
        tip_centre_m: tip.as_ref().map(|t| t.centre_m),
    };

    let model = model_text(req, opts, &section, &mesh, &facts, tip.as_ref());
    let rigid_joint = match (mesh.ref_node, mesh.rot_node) {
        (Some(ref_node), Some(rot_node)) => Some(RigidJoint {
            ref_node,
            rot_node,
            ref_m: mesh.nodes[ref_node - 1],
            nodes: mesh.rigid.iter().map(|&n| (n, mesh.nodes[n - 1])).collect(),
            next_node: mesh.nodes.len() + 1,
            next_element: mesh.boom_elements.len() + mesh.tip_elements.len() + 1,
        }),
        _ => None,
    };
    let width = rates.len().saturating_sub(1).to_string().len();
    let coriolis = req.model.coriolis;
    let files = rates
        .iter()
        .enumerate()
        .map(|(k, &w)| {
            let complex_modes = if w > 0.0 && coriolis { modes } else { 0 };
            let mut inp = String::with_capacity(model.len() + 1024);
            let _ = writeln!(
                inp,
                "** boomcuf {} export calculix: spin rate {} rad/s ({} of {})",
                crate::analysis::SOLVER_VERSION,
                w,
                k + 1,
                rates.len()
            );
            inp.push_str(&model);
            inp.push_str(&steps_text(
                w,
                axis,
                basis,
                complex_modes,
                opts,
                rigid_joint.is_some(),
            ));
            DeckFile {
                job_name: format!("{}_{:0width$}", opts.job_name, k),
                spin_rad_s: w,
                inp,
                frequency_modes: basis,
                complex_modes,
                rigid_joint: rigid_joint.clone(),
            }
        })
        .collect();
    let mut notes = vec![
        "ccx computes the prestress from a linear static step with the full centrifugal load and adds the stress stiffness of all stress components (the consistent model); the request's `model.prestress` is not used".to_string(),
        format!("ccx's Coriolis step projects onto the {basis} undamped modes of the *FREQUENCY step (modal, not full-order)"),
    ];
    if tip.is_some() {
        notes.push(format!(
            "tip body: C3D20R block of the body's size and density, E = {} x the boom's, nu = 0 (*MASS in ccx 2.20 has no spin softening, Coriolis or rotary inertia)",
            opts.tip_block_stiffness_factor
        ));
        notes.push("tip joint: the tip section and the block's near face are one *RIGID BODY; ccx's MPCs have no geometric stiffness of their own, and where this one holds back the wall's Poisson contraction the wall's lateral stresses stiffen torsion under spin spuriously (docs/calculix.md): the static step prints the joint's forces; a second pass with the joint's geometric stiffness as springs (boomcuf::export::ccx_run::run_deck_two_pass) removes it".to_string());
    }
    Ok(Deck {
        files,
        mesh: facts,
        notes,
    })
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

/// Nodes, elements, sets, materials, sections and the clamp: everything but the steps.
fn model_text(
    req: &AnalysisRequest,
    opts: &DeckOptions,
    section: &Section,
    mesh: &Mesh,
    facts: &MeshFacts,
    tip: Option<&Tip>,
) -> String {
    let mat = &req.material;
    let mut out = String::with_capacity(mesh.nodes.len() * 64 + mesh.boom_elements.len() * 120);
    let kind = match req.boom.section {
        SectionInput::OpenArc { .. } => "open arc",
        SectionInput::ClosedTube { .. } => "closed tube",
        SectionInput::Rectangle { .. } => "rectangle",
    };
    let _ =
        writeln!(
        out,
        "** boom: {kind}, L = {} m, area = {} m^2, boom mass = {} kg, r0 = {} m, spin axis = {:?}",
        req.boom.length_m, facts.area_m2, facts.boom_mass_kg, facts.base_radius_m, req.hub.spin_axis
    );
    let _ = writeln!(
        out,
        "** mesh: {} {} elements ({} along x {} across{}), {} boom nodes; elements along {:.4e} .. {:.4e} m",
        facts.boom_elements,
        facts.element_type,
        facts.counts.along,
        facts.counts.across,
        if facts.counts.through > 0 {
            format!(" x {} through", facts.counts.through)
        } else {
            String::new()
        },
        facts.boom_nodes,
        facts.shortest_along_m,
        facts.longest_along_m
    );
    if let Some(t) = tip {
        let _ = writeln!(
            out,
            "** tip body: mass = {} kg, edges (y, x, z) = {:?} m, centre = {:?} m, inertia about centre (x, y, z) = {:?} kg m^2",
            t.mass_kg, t.edges_yxz_m, t.centre_m, t.inertia_kg_m2
        );
    }
    out.push_str("*HEADING\nboomcuf cross-check deck (see docs/calculix.md)\n");
    out.push_str("*NODE, NSET=NALL\n");
    for (k, p) in mesh.nodes.iter().enumerate() {
        let _ = writeln!(out, "{},{},{},{}", k + 1, num(p[0]), num(p[1]), num(p[2]));
    }
    let _ = writeln!(out, "*ELEMENT, TYPE={}, ELSET=BOOM", mesh.boom_type);
    push_elements(&mut out, 1, &mesh.boom_elements);
    if !mesh.tip_elements.is_empty() {
        out.push_str("*ELEMENT, TYPE=C3D20R, ELSET=TIPBLOCK\n");
        push_elements(&mut out, mesh.boom_elements.len() + 1, &mesh.tip_elements);
        out.push_str("*ELSET, ELSET=EALL\nBOOM,TIPBLOCK\n");
    } else {
        out.push_str("*ELSET, ELSET=EALL\nBOOM\n");
    }
    out.push_str("*NSET, NSET=ROOT\n");
    push_id_list(&mut out, &mesh.root);
    if let (Some(rf), Some(rt)) = (mesh.ref_node, mesh.rot_node) {
        out.push_str("*NSET, NSET=TIPRIGID\n");
        push_id_list(&mut out, &mesh.rigid);
        out.push_str("*NSET, NSET=TIPREF\n");
        push_id_list(&mut out, &[rf]);
        let _ = writeln!(
            out,
            "*RIGID BODY, NSET=TIPRIGID, REF NODE={rf}, ROT NODE={rt}"
        );
    }
    out.push_str("*MATERIAL, NAME=BOOM_MATERIAL\n*ELASTIC\n");
    let _ = writeln!(out, "{},{}", num(mat.youngs_modulus_pa), mat.poisson_ratio);
    let _ = writeln!(out, "*DENSITY\n{}", num(mat.density_kg_m3));
    match section.thickness_m() {
        Some(h) if opts.element == ElementFamily::Shell => {
            let _ = writeln!(
                out,
                "*SHELL SECTION, ELSET=BOOM, MATERIAL=BOOM_MATERIAL\n{}",
                num(h)
            );
        }
        _ => out.push_str("*SOLID SECTION, ELSET=BOOM, MATERIAL=BOOM_MATERIAL\n"),
    }
    if let Some(t) = tip {
        let [ly, lx, lz] = t.edges_yxz_m;
        let rho = t.mass_kg / (ly * lx * lz);
        let factor = opts.tip_block_stiffness_factor;
        out.push_str("*MATERIAL, NAME=TIP_MATERIAL\n*ELASTIC\n");
        // Poisson's ratio 0: the rigid face then holds back no lateral contraction.
        let _ = writeln!(out, "{},0.", num(factor * mat.youngs_modulus_pa));
        let _ = writeln!(out, "*DENSITY\n{}", num(rho));
        out.push_str("*SOLID SECTION, ELSET=TIPBLOCK, MATERIAL=TIP_MATERIAL\n");
    }
    let dofs = if opts.element == ElementFamily::Shell {
        6
    } else {
        3
    };
    let _ = writeln!(out, "*BOUNDARY\nROOT,1,{dofs}");
    out
}

fn steps_text(
    spin_rad_s: f64,
    axis: [f64; 3],
    basis: usize,
    complex_modes: usize,
    opts: &DeckOptions,
    print_joint_forces: bool,
) -> String {
    let mut out = String::new();
    let frd = if opts.mode_shapes_to_frd {
        "*NODE FILE\nU\n"
    } else {
        ""
    };
    if spin_rad_s > 0.0 {
        out.push_str(
            "** centrifugal prestress: linear static step (no NLGEOM)\n*STEP\n*STATIC\n*DLOAD\n",
        );
        let _ = writeln!(
            out,
            "EALL,CENTRIF,{},0.,0.,0.,{},{},{}",
            num(spin_rad_s * spin_rad_s),
            num(axis[0]),
            num(axis[1]),
            num(axis[2])
        );
        if print_joint_forces {
            out.push_str("** the rigid joint's constraint forces, for rigid_joint_stiffness (docs/calculix.md)\n*NODE PRINT, NSET=TIPRIGID\nRF\n");
        }
        out.push_str("*END STEP\n");
        out.push_str(
            "** undamped modes about the prestressed state: stress stiffness and spin softening\n",
        );
        let _ = writeln!(
            out,
            "*STEP, PERTURBATION\n*FREQUENCY, STORAGE=YES\n{basis}\n{frd}*END STEP"
        );
        if complex_modes > 0 {
            out.push_str("** gyroscopic (Coriolis) frequencies, rotating frame\n");
            let _ = writeln!(
                out,
                "*STEP, PERTURBATION\n*COMPLEX FREQUENCY, CORIOLIS\n{complex_modes}\n*END STEP"
            );
        }
    } else {
        let _ = writeln!(out, "*STEP\n*FREQUENCY\n{basis}\n{frd}*END STEP");
    }
    out
}

/// The first pass of a two-pass run: the deck up to (without) its perturbation steps, i.e.
/// the static centrifugal step that prints the rigid joint's constraint forces. `None` when
/// the deck has no rigid joint or no spin.
pub fn static_pass(deck: &DeckFile) -> Option<DeckFile> {
    deck.rigid_joint.as_ref()?;
    let cut = deck.inp.find("*STEP, PERTURBATION")?;
    Some(DeckFile {
        job_name: format!("{}_static", deck.job_name),
        inp: deck.inp[..cut].to_string(),
        frequency_modes: 0,
        complex_modes: 0,
        ..deck.clone()
    })
}

/// Nodal forces `RF` of the first `*NODE PRINT` force table in a `.dat` file.
pub fn parse_node_forces(text: &str) -> Result<Vec<(usize, [f64; 3])>, ExportError> {
    let start = text
        .find("forces (fx,fy,fz)")
        .ok_or_else(|| err(".dat", "no nodal force table (the static pass prints RF)"))?;
    let mut out = Vec::new();
    for line in text[start..].lines().skip(1) {
        let t = line.trim();
        if t.is_empty() {
            if out.is_empty() {
                continue;
            }
            break;
        }
        let v: Vec<&str> = t.split_whitespace().collect();
        let parsed = (v.len() == 4)
            .then(|| {
                let n = v[0].parse::<usize>().ok()?;
                let f = |k: usize| v[k].parse::<f64>().ok();
                Some((n, [f(1)?, f(2)?, f(3)?]))
            })
            .flatten();
        match parsed {
            Some(row) => out.push(row),
            None => break,
        }
    }
    Ok(out)
}

/// The geometric stiffness that ccx's rigid-body MPC lacks [N m / rad], about the reference
/// node, for the rotation DOFs (x, y, z) of the joint.
///
/// A rigid body loaded by forces `f_i` at points `r_i` (from the reference node) has, for a
/// small rotation `v`, the second-order displacements `u2_i = (v x (v x r_i)) / 2`, so the
/// potential of the forces changes by `v^T K v / 2` with
/// `K = sum_i (f_i . r_i) I - sym(r_i f_i^T)`. An exact rigid body balances that against the
/// stresses of the parts it holds; ccx linearizes the MPC and drops `K`, while it keeps the
/// stress stiffness of the wall next to the joint. `f_i = -RF_i` are the forces the boom and the
/// block exert on the joint, from the static pass (nodal external loads at the joint nodes,
/// which `RF` also carries, act along the pull and only touch the off-diagonal terms).
pub fn rigid_joint_stiffness_kg_m2_s2(
    joint: &RigidJoint,
    forces: &[(usize, [f64; 3])],
) -> Result<[[f64; 3]; 3], ExportError> {
    let mut k = [[0.0; 3]; 3];
    let mut found = 0;
    for &(n, p) in &joint.nodes {
        let Some(&(_, rf)) = forces.iter().find(|(m, _)| *m == n) else {
            continue;
        };
        found += 1;
        let f = [-rf[0], -rf[1], -rf[2]];
        let r = [
            p[0] - joint.ref_m[0],
            p[1] - joint.ref_m[1],
            p[2] - joint.ref_m[2],
        ];
        let fr = f[0] * r[0] + f[1] * r[1] + f[2] * r[2];
        for i in 0..3 {
            for j in 0..3 {
                let diag = if i == j { fr } else { 0.0 };
                k[i][j] += diag - 0.5 * (r[i] * f[j] + f[i] * r[j]);
            }
        }
    }
    if found < joint.nodes.len() {
        return Err(err(
            ".dat",
            format!(
                "forces of {found} of the {} joint nodes found",
                joint.nodes.len()
            ),
        ));
    }
    Ok(k)
}

/// The deck with the joint's missing geometric stiffness `k` added as springs on its rotation
/// node: `SPRING1` for the diagonal, `SPRING2` to a node tied to the rotation node by
/// `*EQUATION` for the couplings.
pub fn with_rigid_joint_stiffness(deck: &DeckFile, k: &[[f64; 3]; 3]) -> Option<DeckFile> {
    let joint = deck.rigid_joint.as_ref()?;
    let cut = deck.inp.find("*STEP")?;
    let (rot, aux) = (joint.rot_node, joint.next_node);
    let scale = (0..3).map(|i| k[i][i].abs()).fold(0.0, f64::max);
    let mut add = String::from(
        "** geometric stiffness of the rigid joint, from the static pass's constraint forces\n",
    );
    let mut id = joint.next_element;
    let couplings: Vec<(usize, usize)> = [(0, 1), (0, 2), (1, 2)]
        .into_iter()
        .filter(|&(i, j)| k[i][j].abs() > 1e-9 * scale)
        .collect();
    if !couplings.is_empty() {
        let _ = writeln!(
            add,
            "*NODE\n{aux},{},{},{}",
            num(joint.ref_m[0]),
            num(joint.ref_m[1]),
            num(joint.ref_m[2])
        );
        add.push_str("*EQUATION\n");
        for d in 1..=3 {
            let _ = writeln!(add, "2\n{aux},{d},1.,{rot},{d},-1.");
        }
    }
    for i in 0..3 {
        // Grounded part: the diagonal plus what the coupling springs take off it.
        let ground = k[i][i]
            + couplings
                .iter()
                .filter(|&&(a, b)| a == i || b == i)
                .map(|&(a, b)| k[a][b])
                .sum::<f64>();
        let _ = writeln!(
            add,
            "*ELEMENT, TYPE=SPRING1, ELSET=JOINTK{d}\n{id},{rot}\n*SPRING, ELSET=JOINTK{d}\n{d}\n{}",
            num(ground),
            d = i + 1
        );
        id += 1;
    }
    for &(i, j) in &couplings {
        let _ = writeln!(
            add,
            "*ELEMENT, TYPE=SPRING2, ELSET=JOINTK{a}{b}\n{id},{rot},{aux}\n*SPRING, ELSET=JOINTK{a}{b}\n{a},{b}\n{}",
            num(-k[i][j]),
            a = i + 1,
            b = j + 1
        );
        id += 1;
    }
    let mut inp = deck.inp[..cut].to_string();
    inp.push_str(&add);
    inp.push_str(&deck.inp[cut..]);
    Some(DeckFile {
        job_name: format!("{}_joint", deck.job_name),
        inp,
        ..deck.clone()
    })
}

/// Frequencies read from a ccx `.dat` file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DatFrequencies {
    /// `*FREQUENCY` step: eigenvalues `omega^2` [rad^2/s^2] (negative: buckled) and the
    /// frequencies [Hz] (0 for a negative eigenvalue).
    pub eigenvalues_rad2_s2: Vec<f64>,
    pub undamped_hz: Vec<f64>,
    /// `*COMPLEX FREQUENCY, CORIOLIS` step: frequencies [Hz] in ascending order as printed.
    pub gyroscopic_hz: Vec<f64>,
}

impl DatFrequencies {
    /// The frequencies to compare: the gyroscopic ones if the deck had a complex step, else
    /// the undamped ones.
    pub fn best_hz(&self) -> &[f64] {
        if self.gyroscopic_hz.is_empty() {
            &self.undamped_hz
        } else {
            &self.gyroscopic_hz
        }
    }
}

/// Parses the eigenvalue tables of a ccx `.dat` file (the first `*FREQUENCY` table and the
/// first `*COMPLEX FREQUENCY` table).
pub fn parse_dat(text: &str) -> Result<DatFrequencies, ExportError> {
    let mut out = DatFrequencies::default();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    let (mut got_real, mut got_complex) = (false, false);
    while i < lines.len() {
        if !lines[i].contains("E I G E N V A L U E   O U T P U T") {
            i += 1;
            continue;
        }
        // The header of the *FREQUENCY table has an EIGENVALUE column; the complex one not.
        let mut j = i + 1;
        let mut is_real = false;
        let mut rows: Vec<Vec<f64>> = Vec::new();
        while j < lines.len() {
            let line = lines[j].trim();
            j += 1;
            if line.is_empty() {
                if rows.is_empty() {
                    continue;
                }
                break;
            }
            let fields: Option<Vec<f64>> = line
                .split_whitespace()
                .map(|t| t.parse::<f64>().ok())
                .collect();
            match fields {
                Some(v) if v.len() >= 4 => rows.push(v),
                _ if rows.is_empty() => {
                    if line.contains("EIGENVALUE") {
                        is_real = true;
                    }
                }
                _ => break,
            }
        }
        if is_real && !got_real {
            for r in &rows {
                if r.len() < 5 {
                    return Err(err(".dat", format!("unexpected eigenvalue row {r:?}")));
                }
                out.eigenvalues_rad2_s2.push(r[1]);
                out.undamped_hz.push(if r[1] >= 0.0 { r[3] } else { 0.0 });
            }
            got_real = true;
        } else if !is_real && !got_complex {
            for r in &rows {
                out.gyroscopic_hz.push(r[2]);
            }
            got_complex = true;
        }
        i = j;
    }
    if !got_real {
        return Err(err(
            ".dat",
            "no eigenvalue table found (did ccx finish? see its output)",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::paper_preset;
    use crate::analysis::request::{SpinInput, TipLoadInput};

    fn rectangle() -> AnalysisRequest {
        let mut req = paper_preset();
        req.boom.length_m = 1.0;
        req.boom.section = SectionInput::Rectangle {
            width_m: 0.02,
            height_m: 0.01,
            rotation_rad: 0.0,
        };
        req.spin = SpinInput {
            values_rad_s: Some(vec![0.0]),
            ..SpinInput::default()
        };
        req
    }

    fn node_lines(inp: &str) -> Vec<(usize, [f64; 3])> {
        let start = inp.find("*NODE, NSET=NALL\n").expect("node block") + 17;
        inp[start..]
            .lines()
            .take_while(|l| !l.starts_with('*'))
            .map(|l| {
                let v: Vec<&str> = l.split(',').collect();
                let p = |k: usize| v[k].parse::<f64>().expect("coordinate");
                (v[0].parse().expect("id"), [p(1), p(2), p(3)])
            })
            .collect()
    }

    #[test]
    fn rectangle_solid_nodes_lie_on_the_box_and_count_as_serendipity() {
        let opts = DeckOptions {
            element: ElementFamily::Solid,
            elements_along: Some(5),
            elements_across: Some(2),
            elements_through: Some(1),
            root_grading_exponent: 1.0,
            ..DeckOptions::default()
        };
        let deck = write_deck(&rectangle(), &opts).expect("deck");
        let m = &deck.mesh;
        // Per node layer: a 5 x 3 quadratic grid minus the 2 face centres = 13 nodes on even
        // layers, and the 6 corner columns on odd layers.
        assert_eq!(m.boom_nodes, 6 * 13 + 5 * 6);
        assert_eq!(m.boom_elements, 10);
        let inp = &deck.files[0].inp;
        let nodes = node_lines(inp);
        assert_eq!(nodes.len(), m.boom_nodes);
        for (_, p) in &nodes {
            assert!(p[0].abs() <= 0.01 + 1e-15 && p[2].abs() <= 0.005 + 1e-15);
            assert!((0.0..=1.0 + 1e-15).contains(&p[1]));
            // On the 5 x 3 x 11 lattice.
            let (a, b, c) = (p[0] / 0.005, p[2] / 0.005, p[1] / 0.1);
            for v in [a, b, c] {
                assert!((v - v.round()).abs() < 1e-9, "{p:?}");
            }
        }
        assert_eq!(nodes[0].1, [-0.01, 0.0, -0.005]);
        assert!(inp.contains("*ELEMENT, TYPE=C3D20R, ELSET=BOOM"));
        assert!(inp.contains("*SOLID SECTION, ELSET=BOOM"));
        assert!(inp.contains("*BOUNDARY\nROOT,1,3\n"));
        assert!(!inp.contains("CENTRIF"));
    }

    #[test]
    fn every_brick_has_a_positive_jacobian() {
        for section in [
            rectangle().boom.section,
            paper_preset().boom.section,
            SectionInput::ClosedTube {
                radius_m: 0.01,
                thickness_m: 0.001,
                rotation_rad: 0.3,
            },
        ] {
            let mut req = rectangle();
            req.boom.section = section;
            let section = Section::new(&req.boom.section);
            let counts = MeshCounts {
                along: 3,
                across: 6,
                through: 2,
            };
            let mesh = build_mesh(&section, counts, ElementFamily::Solid, 0.5, 1.0, 1.5, None);
            let pos = |id: usize| mesh.nodes[id - 1];
            for el in &mesh.boom_elements {
                assert_eq!(el.len(), 20);
                assert!(orientation(el, &pos) > 0.0);
            }
        }
    }

    #[test]
    fn paper_shell_deck_has_the_spin_steps_and_the_arc_centred() {
        let mut req = paper_preset();
        req.spin = SpinInput {
            values_rad_s: Some(vec![0.0, 10.0]),
            ..SpinInput::default()
        };
        let opts = DeckOptions {
            elements_along: Some(10),
            elements_across: Some(4),
            ..DeckOptions::default()
        };
        let deck = write_deck(&req, &opts).expect("deck");
        assert_eq!(deck.files.len(), 2);
        assert_eq!(deck.files[0].job_name, "boom_0");
        // S8R grid: 9 x 21 minus the 4 x 10 element centres.
        assert_eq!(deck.mesh.boom_nodes, 9 * 21 - 40);
        assert_eq!(deck.mesh.boom_elements, 40);
        let still = &deck.files[0].inp;
        assert!(still.contains("*STEP\n*FREQUENCY\n20\n"));
        assert!(!still.contains("COMPLEX"));
        let spin = &deck.files[1].inp;
        assert!(spin.contains("*SHELL SECTION, ELSET=BOOM, MATERIAL=BOOM_MATERIAL\n1.0"));
        assert!(spin.contains("*BOUNDARY\nROOT,1,6\n"));
        assert!(spin.contains("EALL,CENTRIF,1.000000000000e2,0.,0.,0.,1.000000000000e0,0.000000000000e0,0.000000000000e0"));
        assert!(spin.contains("*STEP, PERTURBATION\n*FREQUENCY, STORAGE=YES\n20\n"));
        assert!(spin.contains("*COMPLEX FREQUENCY, CORIOLIS\n10\n"));
        assert!(!spin
            .lines()
            .any(|l| l.starts_with("*STEP") && l.contains("NLGEOM")));
        // The mid-surface is centred on the area centroid: the node mean of a root row (the
        // arc is sampled uniformly in angle, so Simpson weights 1,4,2,...,4,1 over the 9
        // points give the arc's mean).
        let nodes = node_lines(spin);
        let root: Vec<[f64; 3]> = nodes
            .iter()
            .filter(|(_, p)| p[1] == 0.0)
            .map(|n| n.1)
            .collect();
        assert_eq!(root.len(), 9);
        let w = [1.0, 4.0, 2.0, 4.0, 2.0, 4.0, 2.0, 4.0, 1.0];
        let zc: f64 = root.iter().zip(w).map(|(p, w)| w * p[2]).sum::<f64>() / 24.0;
        let xc: f64 = root.iter().zip(w).map(|(p, w)| w * p[0]).sum::<f64>() / 24.0;
        assert!(zc.abs() < 1e-6 && xc.abs() < 1e-15, "{xc} {zc}");
        let mass = deck.mesh.boom_mass_kg;
        assert!((mass - 7850.0 * 1.85 * 13.3e-3 * 0.1e-3 * 1.2).abs() < 1e-12);
    }

    #[test]
    fn tip_body_block_has_the_mass_density_and_inertia() {
        let mut req = paper_preset();
        req.tip_load = Some(TipLoadInput::default());
        req.spin = SpinInput {
            values_rad_s: Some(vec![20.0]),
            ..SpinInput::default()
        };
        req.hub.base_radius_ratio = Some(1.0);
        let opts = DeckOptions {
            elements_along: Some(4),
            elements_across: Some(2),
            ..DeckOptions::default()
        };
        let deck = write_deck(&req, &opts).expect("deck");
        let m = &deck.mesh;
        let mb = m.boom_mass_kg;
        assert_eq!(m.tip_mass_kg, Some(mb));
        let i = m.tip_inertia_kg_m2.expect("inertia");
        let expect = mb * (0.02f64.powi(2) * 2.0) / 12.0;
        for v in i {
            assert!((v - expect).abs() < 1e-18);
        }
        assert_eq!(m.tip_centre_m, Some([0.0, 1.2 + 1.2 + 0.01, 0.0]));
        // One C3D20R block (20 nodes) plus reference and rotation nodes.
        assert_eq!(m.tip_elements, 1);
        assert_eq!(m.tip_nodes, 22);
        let inp = &deck.files[0].inp;
        assert!(inp.contains("*ELEMENT, TYPE=C3D20R, ELSET=TIPBLOCK"));
        assert!(inp.contains("*RIGID BODY, NSET=TIPRIGID, REF NODE="));
        let rho = mb / 8e-6;
        assert!(inp.contains(&format!(
            "*MATERIAL, NAME=TIP_MATERIAL\n*ELASTIC\n{},0.\n*DENSITY\n{}\n",
            num(2e13),
            num(rho)
        )));
        assert!(inp.contains("*ELSET, ELSET=EALL\nBOOM,TIPBLOCK\n"));
        // The rigid set: the tip section's 5 nodes and the block's near face (8 nodes).
        let set = inp.split("*NSET, NSET=TIPRIGID\n").nth(1).expect("set");
        let ids: Vec<&str> = set
            .lines()
            .take_while(|l| !l.starts_with('*'))
            .flat_map(|l| l.split(','))
            .filter(|s| !s.is_empty())
            .collect();
        assert_eq!(ids.len(), 5 + 8);
    }

    #[test]
    fn rigid_joint_stiffness_is_the_pendulum_and_becomes_springs() {
        // A pull f along y at r = (0, d, 0) beyond the reference: a pendulum in a field along
        // +y, stiff `f d` about x and z, nothing about y.
        let joint = RigidJoint {
            ref_node: 10,
            rot_node: 11,
            ref_m: [0.0, 1.0, 0.0],
            nodes: vec![(1, [0.0, 1.5, 0.0]), (2, [0.0, 1.0, 0.0])],
            next_node: 12,
            next_element: 7,
        };
        let (f, d) = (4.0, 0.5);
        // RF is the force on the structure: minus the force on the joint.
        let forces = vec![(1, [0.0, -f, 0.0]), (2, [0.0, f, 0.0])];
        let k = rigid_joint_stiffness_kg_m2_s2(&joint, &forces).expect("stiffness");
        assert_eq!(k, [[f * d, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, f * d]]);
        assert!(rigid_joint_stiffness_kg_m2_s2(&joint, &forces[..1]).is_err());
        let deck = DeckFile {
            job_name: "boom_1".into(),
            spin_rad_s: 1.0,
            inp: "*NODE\n1,0,0,0\n*STEP\n*STATIC\n*END STEP\n*STEP, PERTURBATION\n*FREQUENCY\n2\n*END STEP\n".into(),
            frequency_modes: 2,
            complex_modes: 0,
            rigid_joint: Some(joint),
        };
        let first = static_pass(&deck).expect("static pass");
        assert!(first.inp.ends_with("*END STEP\n") && !first.inp.contains("FREQUENCY"));
        let mut coupled = k;
        coupled[0][2] = 0.5;
        coupled[2][0] = 0.5;
        let second = with_rigid_joint_stiffness(&deck, &coupled).expect("springs");
        assert_eq!(second.job_name, "boom_1_joint");
        let inp = &second.inp;
        assert!(inp.contains(&format!(
            "*ELEMENT, TYPE=SPRING1, ELSET=JOINTK1\n7,11\n*SPRING, ELSET=JOINTK1\n1\n{}",
            num(f * d + 0.5)
        )));
        assert!(inp.contains(&format!(
            "*ELEMENT, TYPE=SPRING2, ELSET=JOINTK13\n10,11,12\n*SPRING, ELSET=JOINTK13\n1,3\n{}",
            num(-0.5)
        )));
        assert!(inp.contains("*EQUATION\n2\n12,1,1.,11,1,-1.\n"));
        assert!(inp.find("JOINTK1").expect("springs") < inp.find("*STEP").expect("step"));
        let dat = " forces (fx,fy,fz) for set TIPRIGID and time  0.1000000E+01\n\n      2001 -3.911799E-02  1.115214E-01 -4.995909E-02\n      2002  1.0E+00  2.0E+00  3.0E+00\n\n";
        assert_eq!(
            parse_node_forces(dat).expect("forces"),
            vec![
                (2001, [-3.911799E-02, 1.115214E-01, -4.995909E-02]),
                (2002, [1.0, 2.0, 3.0])
            ]
        );
    }

    #[test]
    fn tip_body_decks_are_graded_at_both_ends() {
        let ends = element_ends_m(1.2, 40, 1.5, true);
        let first = ends[1] - ends[0];
        let last = ends[40] - ends[39];
        assert!((first - last).abs() < 1e-12 && first < 0.3 * 1.2 / 40.0);
        assert!((ends[20] - 0.6).abs() < 1e-12 && ends[40] == 1.2);
        let root = element_ends_m(1.2, 40, 1.5, false);
        assert!(root[1] - root[0] < 0.15 * (root[40] - root[39]));
    }

    #[test]
    fn errors_name_the_field() {
        let e = write_deck(&rectangle(), &DeckOptions::default()).expect_err("shell rectangle");
        assert_eq!(e.field, "/boom/section/kind");
        let mut req = paper_preset();
        req.boom.length_m = -1.0;
        let e = write_deck(&req, &DeckOptions::default()).expect_err("negative length");
        assert_eq!(e.field, "/boom/length_m");
        let opts = DeckOptions {
            elements_along: Some(0),
            ..DeckOptions::default()
        };
        let e = write_deck(&paper_preset(), &opts).expect_err("zero elements");
        assert_eq!(e.field, "options.elements_along");
        let opts = DeckOptions {
            spin_rates_rad_s: Some(vec![1.0, f64::NAN]),
            ..DeckOptions::default()
        };
        let e = write_deck(&paper_preset(), &opts).expect_err("nan spin");
        assert_eq!(e.field, "options.spin_rates_rad_s/1");
    }

    #[test]
    fn dat_tables_are_parsed() {
        let dat = "
     E I G E N V A L U E   O U T P U T

 MODE NO    EIGENVALUE                       FREQUENCY
                                     REAL PART            IMAGINARY PART
                           (RAD/TIME)      (CYCLES/TIME     (RAD/TIME)

      1   0.1061488E+05   0.1030285E+03   0.1639750E+02   0.0000000E+00
      2  -0.1000000E+01   0.0000000E+00   0.0000000E+00   0.1000000E+01

     P A R T I C I P A T I O N   F A C T O R S

     E I G E N V A L U E   O U T P U T

 MODE NO                     FREQUENCY
                      REAL PART         IMAGINARY PART
             (RAD/TIME)   (CYCLES/TIME)   (RAD/TIME)

      1   0.1030285E+03   0.1639750E+02   0.1496199E-16
";
        let f = parse_dat(dat).expect("parse");
        assert_eq!(f.eigenvalues_rad2_s2, vec![0.1061488E+05, -1.0]);
        assert_eq!(f.undamped_hz, vec![0.1639750E+02, 0.0]);
        assert_eq!(f.gyroscopic_hz, vec![0.1639750E+02]);
        assert!(parse_dat("nothing").is_err());
    }
}
