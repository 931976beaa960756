//! The satellite's modal data for attitude simulators (docs/satellite.md section 13): the
//! request's satellite built as the coupled mode shapes build it (its component bases anchored
//! at the one spin rate asked for), then each boom's clamped modes at that spin and their
//! coupling coefficients about the satellite's centre of mass
//! (`solver::satellite::modal_model`), as a serde type with the units in every name.
//!
//! Conventions, stated once for every field below: the **satellite frame** is the request's
//! (the frame of `satellite.hub`, `spin_axis` and the mounts); the hub's coordinates are its
//! translation `a` [m] and small rotation `v` [rad] about the **centre of mass of the whole
//! undeformed satellite** (`centre_of_mass_m`), in the satellite frame. Each mode is real and
//! normalized to **unit modal mass**: the shape is dimensionless, the modal coordinate `q` is
//! a generalized displacement [m] and `phi^T M phi = 1 kg`. The hybrid-coordinate equations
//! are then
//!
//! ```text
//! [ M_r  L^T ] [a; v]''           [ G_r  -Cg^T ] [a; v]'
//! [ L    I   ] [q   ]    + Omega  [ Cg   Gq    ] [q   ]
//!      + ( [ 0  0  ]            [ K_r  Ck^T ] ) [a; v]
//!        ( [ 0  Kq ] + Omega^2  [ Ck   K2q  ] ) [q   ]  = 0,
//! ```
//!
//! `L` the participation (rows: modes; columns: `a_x, a_y, a_z` [kg], `v_x, v_y, v_z` [kg m]),
//! `Cg`, `Ck` the Coriolis and centrifugal couplings in the same columns, `Gq`, `K2q` the
//! modal Coriolis (per unit spin) and centrifugal (per unit spin squared) matrices [kg],
//! `Kq = diag(w^2) - Omega^2 K2q` [N/m] (at the model's spin `Kq + Omega^2 K2q = diag(w^2)`),
//! `M_r`, `G_r`, `K_r` the rigid satellite's 6x6 matrices about the centre of mass; the booms'
//! blocks stacked, coupled through the hub only.
//!
//! Invariant: no I/O; the satellite is built by `satellite::assemble` as for the sweep.

use super::request::AnalysisRequest;
use super::satellite::assemble;
use super::stages::{RunError, RunSettings};
use super::validate::{FieldError, MAX_SPIN_RAD_S};
use crate::solver::post::mode_shape::{BoomSampler, Surface};
use crate::solver::satellite::{
    damping_matrix, modal_model, Damping, ModalModel as SolverModal, SatelliteError,
};
use faer::Mat;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// The name and version of this layout, written into every model.
pub const MODAL_FORMAT: &str = "boomcuf-modal-model/1";

/// Most modes per boom a model retains (the component basis has about 50).
pub const MAX_MODAL_MODES: usize = 200;

/// The satellite as hybrid-coordinate modal data at one spin rate (module doc:
/// docs/satellite.md section 13). Frames: every vector and matrix is in the satellite frame;
/// the hub's motions are about the centre of mass of the whole undeformed satellite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModalModel {
    /// `boomcuf-modal-model/1`.
    pub format: String,
    /// The spin rate the clamped modes were computed at [rad/s].
    pub spin_rad_s: f64,
    /// How the modes are scaled: `unit modal mass` (dimensionless shapes, modal coordinates
    /// in metres, `phi^T M phi = 1 kg`).
    pub normalization: String,
    /// Unit spin axis, satellite frame.
    pub spin_axis: [f64; 3],
    /// Centre of mass of the whole undeformed satellite, satellite frame [m]: the origin of
    /// the hub's rotation and of every rotational coefficient below.
    pub centre_of_mass_m: [f64; 3],
    /// Mass of the whole satellite: hub, booms and tip bodies [kg].
    pub total_mass_kg: f64,
    /// Inertia tensor of the whole undeformed satellite about its centre of mass, satellite
    /// frame [kg m^2].
    pub inertia_about_centre_of_mass_kg_m2: [[f64; 3]; 3],
    /// Principal inertias `I_1, I_2, I_3` [kg m^2] about `principal_axes` (columns
    /// `e_1, e_2, n`, satellite frame; `n` the spin axis).
    pub principal_inertias_kg_m2: [f64; 3],
    /// Columns `e_1, e_2, n` of the principal axes, as rows of this array (`principal_axes[k]`
    /// is axis `k`), satellite frame.
    pub principal_axes: [[f64; 3]; 3],
    /// The rigid satellite's mass matrix `M_r = [[m I, 0], [0, J]]` on `[a; v]` about the
    /// centre of mass (blocks in kg, kg m, kg m^2).
    pub rigid_mass_matrix_kg_kg_m_kg_m2: [[f64; 6]; 6],
    /// The rigid satellite's Coriolis matrix per unit spin `G_r / Omega` (skew; blocks in kg,
    /// kg m, kg m^2).
    pub rigid_coriolis_per_spin_kg_kg_m_kg_m2: [[f64; 6]; 6],
    /// The rigid satellite's centrifugal matrix per unit spin squared `K_r / Omega^2` (the
    /// rotations' block is Euler's `I_3 - I_2`, `I_3 - I_1`; blocks in kg, kg m, kg m^2).
    pub rigid_centrifugal_per_spin2_kg_kg_m_kg_m2: [[f64; 6]; 6],
    /// Per boom, in the request's order.
    pub booms: Vec<ModalBoom>,
    /// Over every boom and retained mode: the summed effective masses of the hub's
    /// translations [kg] and rotations about the centre of mass [kg m^2], and their fractions
    /// of the booms' total mass (translation) and of the booms' inertia about the centre of
    /// mass (rotation).
    pub effective_mass_sum_kg: [f64; 3],
    pub effective_inertia_sum_kg_m2: [f64; 3],
    pub effective_mass_fraction: [f64; 3],
    pub effective_inertia_fraction: [f64; 3],
}

/// One boom's retained clamped modes and their coupling with the hub.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModalBoom {
    /// 0-based, the request's order.
    pub index: usize,
    /// Root-section centroid, satellite frame [m].
    pub root_m: [f64; 3],
    /// Unit direction along the boom, satellite frame.
    pub direction: [f64; 3],
    /// Boom and tip body [kg].
    pub mass_kg: f64,
    /// Tip-section centroid, satellite frame [m] (the output point of `tip_shape_m_per_m`).
    pub tip_m: [f64; 3],
    /// The retained modes, ascending in frequency.
    pub modes: Vec<ModalMode>,
    /// `Gq = Phi^T G_1 Phi` per unit spin, skew (rows, columns: the modes) [kg].
    pub coriolis_per_spin_kg: Vec<Vec<f64>>,
    /// `K2q = Phi^T K_2 Phi` per unit spin squared, symmetric [kg].
    pub centrifugal_per_spin2_kg: Vec<Vec<f64>>,
    /// `Kq = Phi^T K_e Phi = diag(w^2) - Omega^2 K2q`, symmetric [N/m].
    pub elastic_stiffness_n_per_m: Vec<Vec<f64>>,
    /// `Phi^T D Phi` of the request's damping (absent without damping) [kg/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_kg_per_s: Option<Vec<Vec<f64>>>,
}

/// One retained clamped mode of a boom.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModalMode {
    /// 1-based, ascending in frequency.
    pub index: usize,
    /// Frequency of the clamped boom at the model's spin, `w / 2 pi` [Hz]; negative for a
    /// divergent mode (`w^2 < 0`: `-sqrt(-w^2) / 2 pi`).
    pub frequency_hz: f64,
    /// `w^2` [rad^2/s^2].
    pub eigenvalue_rad2_per_s2: f64,
    /// `(Phi^T D Phi)_kk / (2 w)` of the request's damping (0 without damping).
    pub damping_ratio: f64,
    /// 1 kg (unit modal mass).
    pub modal_mass_kg: f64,
    /// The modal mass with the mode scaled to a unit tip displacement, `1 kg / |u_tip|^2`
    /// [kg] (absent when the tip does not move).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_modal_mass_kg: Option<f64>,
    /// Participation `L` of the hub's translation along the satellite axes [kg].
    pub participation_translation_kg: [f64; 3],
    /// Participation `L` of the hub's rotation about the satellite axes through the centre of
    /// mass [kg m].
    pub participation_rotation_kg_m: [f64; 3],
    /// Effective masses `L^2 / (1 kg)` of the translations [kg].
    pub effective_mass_kg: [f64; 3],
    /// Effective inertias `L^2 / (1 kg)` of the rotations about the centre of mass [kg m^2].
    pub effective_inertia_kg_m2: [f64; 3],
    /// `Cg` per unit spin: the mode's Coriolis coupling with the hub's translation [kg] ...
    pub coriolis_coupling_translation_per_spin_kg: [f64; 3],
    /// ... and rotation [kg m].
    pub coriolis_coupling_rotation_per_spin_kg_m: [f64; 3],
    /// `Ck` per unit spin squared: the centrifugal coupling with the hub's translation [kg] ...
    pub centrifugal_coupling_translation_per_spin2_kg: [f64; 3],
    /// ... and rotation [kg m].
    pub centrifugal_coupling_rotation_per_spin2_kg_m: [f64; 3],
    /// The mode's displacement of the tip-section centroid per metre of modal coordinate,
    /// satellite frame [m/m].
    pub tip_shape_m_per_m: [f64; 3],
    /// The tip body's small rotation per metre of modal coordinate, satellite frame [rad/m]
    /// (absent for a boom without a tip body).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_rotation_rad_per_m: Option<[f64; 3]>,
}

/// Why a modal model cannot be made.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ModalError {
    /// A bad argument: the field (query key or flag) and its allowed range.
    #[error("{0}")]
    Field(FieldError),
    /// The request has no satellite.
    #[error("{0}")]
    NoSatellite(String),
    /// The build or a solve failed.
    #[error(transparent)]
    Run(#[from] RunError),
}

fn field(pointer: &str, message: String) -> ModalError {
    ModalError::Field(FieldError {
        pointer: pointer.to_string(),
        message,
    })
}

/// Checks the arguments: `spin` in `[0, MAX_SPIN_RAD_S]` rad/s, finite; `modes` in
/// `1..=MAX_MODAL_MODES` (absent, or more than a component basis holds: every mode of it). The names are the query
/// keys (`spin`, `modes`).
pub fn check_modal_arguments(spin_rad_s: f64, modes: Option<usize>) -> Result<(), ModalError> {
    if !spin_rad_s.is_finite() || !(0.0..=MAX_SPIN_RAD_S).contains(&spin_rad_s) {
        return Err(field(
            "spin",
            format!("must be a spin rate from 0 to {MAX_SPIN_RAD_S} rad/s (got {spin_rad_s})"),
        ));
    }
    if let Some(m) = modes {
        if m == 0 || m > MAX_MODAL_MODES {
            return Err(field(
                "modes",
                format!("must be a number of modes per boom from 1 to {MAX_MODAL_MODES} (got {m})"),
            ));
        }
    }
    Ok(())
}

fn run_error(e: SatelliteError) -> RunError {
    match e {
        SatelliteError::Eigen(e) => e.into(),
        e => RunError::Satellite(e),
    }
}

fn rows(a: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)]).collect())
        .collect()
}

fn six(a: &nalgebra::Matrix6<f64>) -> [[f64; 6]; 6] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]))
}

/// The solver's modal model of a validated request with a satellite at `spin_rad_s`, each
/// boom's `modes` lowest clamped modes (`None`: all of the component basis), with the built
/// satellite's parts the caller may need (the system, to solve the hybrid model).
pub fn solver_modal_model(
    req: &AnalysisRequest,
    spin_rad_s: f64,
    modes: Option<usize>,
    settings: &RunSettings,
) -> Result<(SolverModal, ModalModel), ModalError> {
    check_modal_arguments(spin_rad_s, modes)?;
    let Some(sat) = &req.satellite else {
        return Err(ModalError::NoSatellite(
            "this analysis has no satellite: its modal model needs a hub".to_string(),
        ));
    };
    crate::solver::cancel::scope(&settings.cancel, || {
        let a = assemble(req, sat, settings, &[spin_rad_s], false)?;
        let mounts: Vec<_> = a
            .booms
            .iter()
            .zip(&a.kind_of)
            .map(|(b, &k)| (k, b.mount))
            .collect();
        let model = modal_model(
            &a.built.system.layout,
            &a.built.components,
            &mounts,
            spin_rad_s,
            modes,
        )
        .map_err(run_error)?;
        // Per component: the tip-section centroid's displacement per basis vector (boom frame).
        let tip_maps: Vec<Option<Mat<f64>>> = a
            .models
            .iter()
            .zip(&a.built.shape_bases)
            .map(|(m, basis)| {
                basis.as_ref().map(|basis| {
                    let surface = Surface {
                        points: vec![[0.0, m.spec.length_m, 0.0]],
                        quads: Vec::new(),
                    };
                    let sampler = BoomSampler::new(m, &surface);
                    let cols = basis.model_vectors.ncols();
                    let mut map = Mat::<f64>::zeros(3, cols);
                    for j in 0..cols {
                        let q: Vec<f64> = (0..basis.model_vectors.nrows())
                            .map(|i| basis.model_vectors[(i, j)])
                            .collect();
                        let u = sampler.displacement(m, &q);
                        for (c, v) in u.first().copied().unwrap_or([0.0; 3]).iter().enumerate() {
                            map[(c, j)] = *v;
                        }
                    }
                    map
                })
            })
            .collect();
        // Per component with a tip body: its rotation per basis vector (boom frame).
        let rotation_maps: Vec<Option<Mat<f64>>> = a
            .built
            .shape_bases
            .iter()
            .map(|basis| {
                let masters = basis.as_ref()?.tip_masters.as_ref()?;
                Some(Mat::from_fn(3, masters.len(), |c, j| masters[j][3 + c]))
            })
            .collect();
        let damping = sat.damping.as_ref().and_then(|d| {
            if let Some(z) = d.modal_ratio {
                Some(Damping::ModalRatio(z))
            } else {
                match (d.rayleigh_mass_per_s, d.rayleigh_stiffness_s) {
                    (None, None) => None,
                    (a, b) => Some(Damping::Rayleigh {
                        alpha: a.unwrap_or(0.0),
                        beta: b.unwrap_or(0.0),
                    }),
                }
            }
        });
        let d_all = damping.map(|d| damping_matrix(&a.built.system, &a.built.components, d));
        let result = to_result(&model, &a, &tip_maps, &rotation_maps, d_all.as_ref());
        Ok((model, result))
    })
    .map_err(ModalError::Run)
}

/// [`solver_modal_model`]'s serde form alone.
pub fn modal_model_of(
    req: &AnalysisRequest,
    spin_rad_s: f64,
    modes: Option<usize>,
    settings: &RunSettings,
) -> Result<ModalModel, ModalError> {
    solver_modal_model(req, spin_rad_s, modes, settings).map(|(_, m)| m)
}

fn to_result(
    model: &SolverModal,
    a: &super::satellite::Assembled,
    tip_maps: &[Option<Mat<f64>>],
    rotation_maps: &[Option<Mat<f64>>],
    d_all: Option<&Mat<f64>>,
) -> ModalModel {
    let layout = &model.layout;
    let j = layout.totals.inertia_kg_m2();
    let mut booms = Vec::with_capacity(model.booms.len());
    let (mut sum_m, mut sum_j) = ([0.0; 3], [0.0; 3]);
    let mut boom_mass = 0.0;
    let mut boom_inertia = nalgebra::Matrix3::<f64>::zeros();
    for (b, bm) in model.booms.iter().enumerate() {
        let frame = bm.mount.frame;
        let r = bm.mount.root_m;
        let length = a.models[bm.component].spec.length_m;
        let tip = r + frame.column(1) * length;
        boom_mass += bm.mass_kg;
        if let Some(props) = a.built.components.get(bm.component).map(|c| c.props) {
            boom_inertia += props
                .rotated(&frame)
                .shifted(&(r - layout.centre_m))
                .inertia_kg_m2();
        }
        // This boom's block of the damping matrix (the system's blocks: hub first).
        let damping = d_all.and_then(|d| {
            let (_, range) = a.built.system.blocks.get(b)?;
            let len = range.len();
            let block = Mat::from_fn(len, len, |i, k| d[(range.start + i, range.start + k)]);
            (block.nrows() == bm.shapes.nrows()).then(|| bm.modal_damping(block.as_ref()))
        });
        let mut modes = Vec::with_capacity(bm.len());
        for k in 0..bm.len() {
            let l = |m: &Mat<f64>, c: usize| m[(k, c)];
            // `F (map phi_k)`: a boom-frame map of the component's coordinates, in the
            // satellite frame.
            let shape_of = |maps: &[Option<Mat<f64>>]| -> Option<[f64; 3]> {
                let map = maps.get(bm.component)?.as_ref()?;
                if map.ncols() != bm.shapes.nrows() {
                    return None;
                }
                let local = nalgebra::Vector3::from_fn(|c, _| {
                    (0..bm.shapes.nrows())
                        .map(|i| map[(c, i)] * bm.shapes[(i, k)])
                        .sum()
                });
                Some((frame * local).into())
            };
            let tip_shape = shape_of(tip_maps).unwrap_or([0.0; 3]);
            let tip_rotation = shape_of(rotation_maps);
            let tip_norm2: f64 = tip_shape.iter().map(|v| v * v).sum();
            let eff = bm.effective_mass(k);
            for c in 0..3 {
                sum_m[c] += eff[c];
                sum_j[c] += eff[3 + c];
            }
            modes.push(ModalMode {
                index: k + 1,
                frequency_hz: bm.frequency_hz(k),
                eigenvalue_rad2_per_s2: bm.eigenvalue_rad2_s2[k],
                damping_ratio: damping.as_ref().map_or(0.0, |(_, z)| z[k]),
                modal_mass_kg: 1.0,
                tip_modal_mass_kg: (tip_norm2 > 0.0).then(|| 1.0 / tip_norm2),
                participation_translation_kg: std::array::from_fn(|c| l(&bm.participation, c)),
                participation_rotation_kg_m: std::array::from_fn(|c| l(&bm.participation, 3 + c)),
                effective_mass_kg: [eff[0], eff[1], eff[2]],
                effective_inertia_kg_m2: [eff[3], eff[4], eff[5]],
                coriolis_coupling_translation_per_spin_kg: std::array::from_fn(|c| {
                    l(&bm.coriolis_coupling, c)
                }),
                coriolis_coupling_rotation_per_spin_kg_m: std::array::from_fn(|c| {
                    l(&bm.coriolis_coupling, 3 + c)
                }),
                centrifugal_coupling_translation_per_spin2_kg: std::array::from_fn(|c| {
                    l(&bm.centrifugal_coupling, c)
                }),
                centrifugal_coupling_rotation_per_spin2_kg_m: std::array::from_fn(|c| {
                    l(&bm.centrifugal_coupling, 3 + c)
                }),
                tip_shape_m_per_m: tip_shape,
                tip_rotation_rad_per_m: tip_rotation,
            });
        }
        booms.push(ModalBoom {
            index: b,
            root_m: r.into(),
            direction: frame.column(1).into_owned().into(),
            mass_kg: bm.mass_kg,
            tip_m: tip.into(),
            modes,
            coriolis_per_spin_kg: rows(&bm.coriolis),
            centrifugal_per_spin2_kg: rows(&bm.centrifugal),
            elastic_stiffness_n_per_m: rows(&bm.elastic_stiffness(model.spin_rad_s)),
            damping_kg_per_s: damping.map(|(d, _)| rows(&d)),
        });
    }
    let ratio = |s: f64, t: f64| if t > 0.0 { s / t } else { 0.0 };
    ModalModel {
        format: MODAL_FORMAT.to_string(),
        spin_rad_s: model.spin_rad_s,
        normalization: "unit modal mass".to_string(),
        spin_axis: layout.axis.into(),
        centre_of_mass_m: layout.centre_m.into(),
        total_mass_kg: layout.totals.mass_kg,
        inertia_about_centre_of_mass_kg_m2: std::array::from_fn(|i| {
            std::array::from_fn(|k| j[(i, k)])
        }),
        principal_inertias_kg_m2: layout.inertias_kg_m2,
        principal_axes: std::array::from_fn(|k| layout.principal.column(k).into_owned().into()),
        rigid_mass_matrix_kg_kg_m_kg_m2: six(&model.rigid.mass),
        rigid_coriolis_per_spin_kg_kg_m_kg_m2: six(&model.rigid.g1),
        rigid_centrifugal_per_spin2_kg_kg_m_kg_m2: six(&model.rigid.k2),
        booms,
        effective_mass_sum_kg: sum_m,
        effective_inertia_sum_kg_m2: sum_j,
        effective_mass_fraction: sum_m.map(|s| ratio(s, boom_mass)),
        effective_inertia_fraction: std::array::from_fn(|c| ratio(sum_j[c], boom_inertia[(c, c)])),
    }
}
