//! What each mode is (docs/theory.md section 7): an exact mass-weighted split of the section
//! motion into rigid section motions and the rest, plus a node count along the boom.
//!
//! At every station the section field `u(x, z)` is projected, in the `<rho u . v>` inner
//! product, onto the rigid motions of the section: translations (bending-x, axial,
//! bending-z), rotation about y (torsion) and rotations about x and z (section rotation).
//! What is left is in-plane distortion (x, z components) or warping (y component). The
//! in-plane and out-of-plane groups are orthogonal and each group is orthonormalized, so the
//! shares add up to one exactly. A share "in expansion terms of order >= 2" would depend on
//! the basis, which is why it is not used.
//!
//! With a tip body its kinetic energy joins the classes ([`BodyFields`]): its six rigid
//! motions, orthonormalized in its mass matrix in the same order (translations x, z, rotation
//! about y, translation y, rotations about x and z), split it exactly (Konig: the centre of
//! mass's translation is bending or axial motion, the rotation about the centre of mass
//! torsion or section rotation). Distributed, not a separate `tip_body` share: a heavy tip
//! then labels a mode by what the body does (a box twisting on the boom is torsion), and the
//! shares stay a split of the whole kinetic energy.
//!
//! Torsion is measured about the mass centre (of each section, and of the body), not the
//! shear centre: only about the mass centre is the kinetic energy a sum of translation and
//! rotation without a cross term (docs/theory.md section 7.6 gives the measured effect).

use crate::solver::discretization::element::ElementKind;
use crate::solver::discretization::expansion::SectionBasis;
use crate::solver::discretization::model::BeamModel;
use crate::solver::discretization::quadrature::gauss_legendre;
use crate::solver::spinning::system::SpinningSystem;
use faer::Mat;
use nalgebra::{Matrix6, Vector6};
use std::ops::Index;

/// Shares below this are left out of a label.
const LABEL_SHARE_THRESHOLD: f64 = 0.05;

/// Amplitudes below this fraction of the peak do not count as a sign change (round-off near
/// a node).
const NODE_THRESHOLD: f64 = 1e-3;

/// The classes of motion a mode's kinetic energy is split into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MotionClass {
    /// Rigid translation of the section along x.
    BendingX,
    /// Rigid translation of the section along z.
    BendingZ,
    /// Rigid translation along the boom axis y.
    Axial,
    /// Rigid rotation of the section about y.
    Torsion,
    /// Rigid rotations of the section about x and z.
    SectionRotation,
    /// The rest of the in-plane (x, z) motion.
    Distortion,
    /// The rest of the out-of-plane (y) motion.
    Warping,
}

impl MotionClass {
    /// Every class, in the order of the shares.
    pub const ALL: [MotionClass; 7] = [
        MotionClass::BendingX,
        MotionClass::BendingZ,
        MotionClass::Axial,
        MotionClass::Torsion,
        MotionClass::SectionRotation,
        MotionClass::Distortion,
        MotionClass::Warping,
    ];

    /// The name used in labels, e.g. `bending-z`.
    pub fn name(self) -> &'static str {
        match self {
            MotionClass::BendingX => "bending-x",
            MotionClass::BendingZ => "bending-z",
            MotionClass::Axial => "axial",
            MotionClass::Torsion => "torsion",
            MotionClass::SectionRotation => "section-rotation",
            MotionClass::Distortion => "distortion",
            MotionClass::Warping => "warping",
        }
    }

    fn index(self) -> usize {
        self as usize
    }

    /// The rigid field whose amplitude's sign changes count the nodes of this class (none
    /// for distortion and warping).
    fn node_field(self) -> Option<RigidField> {
        match self {
            MotionClass::BendingX => Some(RigidField::TranslationX),
            MotionClass::BendingZ => Some(RigidField::TranslationZ),
            MotionClass::Torsion => Some(RigidField::Torsion),
            MotionClass::Axial => Some(RigidField::TranslationY),
            MotionClass::SectionRotation => Some(RigidField::RotationX),
            MotionClass::Distortion | MotionClass::Warping => None,
        }
    }
}

/// Mass-weighted shares of a mode's motion, keyed by [`MotionClass`]; they add up to one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shares([f64; 7]);

impl Index<MotionClass> for Shares {
    type Output = f64;
    fn index(&self, class: MotionClass) -> &f64 {
        &self.0[class.index()]
    }
}

impl Shares {
    /// Shares of the class energies (non-negative, over `total`).
    fn of(energy: &ClassEnergies, total: f64) -> Shares {
        let mut shares = [0.0; 7];
        if total > 0.0 {
            for (share, e) in shares.iter_mut().zip(&energy.0) {
                *share = (e / total).max(0.0);
            }
        }
        Shares(shares)
    }

    /// `(class, share)` pairs in the order of [`MotionClass::ALL`].
    pub fn iter(&self) -> impl Iterator<Item = (MotionClass, f64)> + '_ {
        MotionClass::ALL.iter().map(|&c| (c, self[c]))
    }

    /// The class with the largest share (the last one on a tie).
    pub fn dominant(&self) -> MotionClass {
        MotionClass::ALL
            .into_iter()
            .max_by(|&a, &b| self[a].total_cmp(&self[b]))
            .unwrap_or(MotionClass::BendingX)
    }
}

/// What a mode is: its shares, the dominant class and the node count.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeClass {
    /// Mass-weighted shares, adding to one.
    pub shares: Shares,
    /// The class of the largest share.
    pub dominant: MotionClass,
    /// Sign changes along the boom (root excluded) of the dominant motion; `None` for
    /// distortion and warping.
    pub nodes: Option<usize>,
}

impl ModeClass {
    pub(crate) fn from_energies(
        energy: &ClassEnergies,
        total: f64,
        nodes: impl FnOnce(RigidField) -> usize,
    ) -> Self {
        let shares = Shares::of(energy, total);
        let dominant = shares.dominant();
        ModeClass {
            shares,
            dominant,
            nodes: dominant.node_field().map(nodes),
        }
    }

    /// The dominant class's name, e.g. `torsion`.
    pub fn dominant_name(&self) -> &'static str {
        self.dominant.name()
    }

    /// "torsion 1": the dominant class with its ordinal among the reported modes.
    pub fn short_label(&self, ordinal: usize) -> String {
        format!("{} {}", self.dominant_name(), ordinal)
    }

    /// "torsion 1 (77 % torsion, 23 % bending-x)": the short label and every share of 5 % or
    /// more.
    pub fn label(&self, ordinal: usize) -> String {
        let mut parts: Vec<(MotionClass, f64)> = self
            .shares
            .iter()
            .filter(|(_, s)| *s >= LABEL_SHARE_THRESHOLD)
            .collect();
        parts.sort_by(|a, b| b.1.total_cmp(&a.1));
        let detail: Vec<String> = parts
            .iter()
            .map(|(c, s)| format!("{:.0} % {}", 100.0 * s, c.name()))
            .collect();
        format!("{} ({})", self.short_label(ordinal), detail.join(", "))
    }
}

/// The six rigid section motions, in the order they are orthonormalized: the in-plane group
/// (translations x, z; torsion), then the out-of-plane group (translation y; rotations x, z).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RigidField {
    TranslationX,
    TranslationZ,
    Torsion,
    TranslationY,
    RotationX,
    RotationZ,
}

/// Amplitudes of a section field on the six rigid fields, in [`RigidField`] order.
pub(crate) type RigidAmplitudes = [f64; 6];

/// Class energies `[bending-x, bending-z, axial, torsion, section rotation, distortion,
/// warping]` of one station (or summed), in the order of [`MotionClass::ALL`].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ClassEnergies(pub [f64; 7]);

/// Class energies of one station and its total, from the products `sq[f]` of the rigid
/// amplitudes and the in-plane and out-of-plane totals.
pub(crate) fn station_energies(
    sq: &RigidAmplitudes,
    inplane: f64,
    outplane: f64,
) -> (ClassEnergies, f64) {
    use RigidField::*;
    let s = |f: RigidField| sq[f as usize];
    (
        ClassEnergies([
            s(TranslationX),
            s(TranslationZ),
            s(TranslationY),
            s(Torsion),
            s(RotationX) + s(RotationZ),
            inplane - s(TranslationX) - s(TranslationZ) - s(Torsion),
            outplane - s(TranslationY) - s(RotationX) - s(RotationZ),
        ]),
        inplane + outplane,
    )
}

/// Rigid section motions orthonormalized in the section mass inner product.
pub struct RigidFields {
    pub(crate) m: usize,
    /// Each field: coefficients `[tau * 3 + comp]`, in [`RigidField`] order.
    pub(crate) fields: Vec<Vec<f64>>,
    pub(crate) section_mass: Mat<f64>,
}

impl RigidFields {
    /// The six rigid fields of a basis, orthonormalized in `<rho u . v>`.
    pub fn new(basis: &SectionBasis, section_mass: &Mat<f64>) -> Self {
        let m = basis.len;
        let one = basis.coefficients_of_linear_field(1.0, 0.0, 0.0);
        let x = basis.coefficients_of_linear_field(0.0, 1.0, 0.0);
        let z = basis.coefficients_of_linear_field(0.0, 0.0, 1.0);
        let field = |cx: &[f64], cy: &[f64], cz: &[f64]| -> Vec<f64> {
            let mut f = vec![0.0; m * 3];
            for tau in 0..m {
                f[tau * 3] = cx[tau];
                f[tau * 3 + 1] = cy[tau];
                f[tau * 3 + 2] = cz[tau];
            }
            f
        };
        let zero = vec![0.0; m];
        let neg = |v: &[f64]| v.iter().map(|a| -a).collect::<Vec<f64>>();
        // Rigid rotation w x (x, 0, z): about y -> (z, 0, -x); about x -> (0, -z, 0);
        // about z -> (0, x, 0).
        let raw = [
            field(&one, &zero, &zero),
            field(&zero, &zero, &one),
            field(&z, &zero, &neg(&x)),
            field(&zero, &one, &zero),
            field(&zero, &neg(&z), &zero),
            field(&zero, &x, &zero),
        ];
        let mut rf = RigidFields {
            m,
            fields: Vec::new(),
            section_mass: section_mass.clone(),
        };
        for f in raw {
            let mut g = f;
            for h in &rf.fields {
                let c = rf.inner(&g, h);
                g.iter_mut().zip(h).for_each(|(a, b)| *a -= c * b);
            }
            let n = rf.inner(&g, &g).sqrt();
            g.iter_mut().for_each(|a| *a /= n);
            rf.fields.push(g);
        }
        rf
    }

    /// `<rho u . v>` per unit length for section coefficient fields.
    fn inner(&self, u: &[f64], v: &[f64]) -> f64 {
        let mu = self.mass_times(v);
        u.iter().zip(&mu).map(|(a, b)| a * b).sum()
    }

    /// `(Mass (x) I_3) u` for a section coefficient field.
    pub(crate) fn mass_times(&self, u: &[f64]) -> Vec<f64> {
        let m = self.m;
        let mut mu = vec![0.0; 3 * m];
        for r in 0..m {
            for t in 0..m {
                let g = self.section_mass[(r, t)];
                if g == 0.0 {
                    continue;
                }
                for c in 0..3 {
                    mu[r * 3 + c] += g * u[t * 3 + c];
                }
            }
        }
        mu
    }

    /// Rigid amplitudes of a field `u` given `mu = (Mass (x) I_3) u`.
    pub(crate) fn amplitudes(&self, mu: &[f64]) -> RigidAmplitudes {
        std::array::from_fn(|k| self.fields[k].iter().zip(mu).map(|(a, b)| a * b).sum())
    }

    /// In-plane and out-of-plane energies `u^T (Mass (x) I_3) v` of two fields.
    pub(crate) fn plane_energies(&self, u: &[f64], mv: &[f64]) -> (f64, f64) {
        let (mut inplane, mut outplane) = (0.0, 0.0);
        for t in 0..self.m {
            inplane += u[t * 3] * mv[t * 3] + u[t * 3 + 2] * mv[t * 3 + 2];
            outplane += u[t * 3 + 1] * mv[t * 3 + 1];
        }
        (inplane, outplane)
    }

    /// Energies of one section field: its rigid amplitudes and the in-plane and out-of-plane
    /// totals (one product with the section mass, then dot products only).
    fn split(&self, u: &[f64]) -> (RigidAmplitudes, f64, f64) {
        let mu = self.mass_times(u);
        let (inplane, outplane) = self.plane_energies(u, &mu);
        (self.amplitudes(&mu), inplane, outplane)
    }
}

/// The tip body's six rigid motions (its master DOFs `[a; v]`), orthonormalized in its mass
/// matrix in [`RigidField`] order.
pub(crate) struct BodyFields {
    mass: Matrix6<f64>,
    fields: Vec<Vector6<f64>>,
}

impl BodyFields {
    /// The fields of a body with mass matrix `mass` on its masters (positive definite).
    pub(crate) fn new(mass: &Matrix6<f64>) -> Self {
        // Master index of each RigidField: a_x, a_z, v_y, a_y, v_x, v_z.
        let order = [0, 2, 4, 1, 3, 5];
        let mut fields: Vec<Vector6<f64>> = Vec::with_capacity(6);
        for k in order {
            let mut g = Vector6::zeros();
            g[k] = 1.0;
            for h in &fields {
                let c = (g.transpose() * mass * h)[0];
                g -= h * c;
            }
            let n = (g.transpose() * mass * g)[0].max(0.0).sqrt();
            if n > 0.0 {
                g /= n;
            }
            fields.push(g);
        }
        BodyFields {
            mass: *mass,
            fields,
        }
    }

    /// The body's fields of a system, if it has a tip body.
    pub(crate) fn of(sys: &SpinningSystem<'_>) -> Option<Self> {
        sys.setup.tip.map(|b| BodyFields::new(&b.mass_matrix()))
    }

    /// Amplitudes `g_f^T M_b m` of master displacements `m` on the fields.
    pub(crate) fn amplitudes(&self, masters: &Vector6<f64>) -> RigidAmplitudes {
        let mm = self.mass * masters;
        std::array::from_fn(|f| self.fields[f].dot(&mm))
    }

    /// `m1^T M_b m2`.
    pub(crate) fn energy(&self, a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
        (a.transpose() * self.mass * b)[0]
    }

    /// Class energies of products `sq[f]` of amplitudes (the body has no distortion or
    /// warping: its in-plane group is exactly translations x, z and the rotation about y).
    pub(crate) fn class_energies(sq: &RigidAmplitudes) -> ClassEnergies {
        let inplane = sq[0] + sq[1] + sq[2];
        let outplane = sq[3] + sq[4] + sq[5];
        station_energies(sq, inplane, outplane).0
    }
}

impl RigidFields {
    /// Class of a real vector on the system DOFs of `sys` (the tip masters expanded back onto
    /// the tip section), sampled at the Gauss stations of every element, with the tip body's
    /// kinetic energy.
    pub fn classify_system_vector(&self, sys: &SpinningSystem<'_>, v: &[f64]) -> ModeClass {
        let model = sys.model;
        let nodes = model.node_coefficients(&sys.expand(v));
        let stations = [sample_stations(model.mesh.kind, &model.mesh.ends, &nodes)];
        let body = match (BodyFields::of(sys), sys.tip_masters(v)) {
            (Some(b), Some(m)) => {
                let sq = b.amplitudes(&m).map(|a| a * a);
                Some((BodyFields::class_energies(&sq), b.energy(&m, &m)))
            }
            _ => None,
        };
        classify_with_body(self, &stations, body)
    }

    /// Class of a real vector on the model's free DOFs.
    pub fn classify_model_vector(&self, model: &BeamModel, v: &[f64]) -> ModeClass {
        let nodes = model.node_coefficients(v);
        classify(
            self,
            &[sample_stations(model.mesh.kind, &model.mesh.ends, &nodes)],
        )
    }
}

/// Section coefficients of a mode at sampling stations along the boom, with axial weights.
pub struct Stations {
    /// Axial quadrature weight of each station [m].
    pub weights: Vec<f64>,
    /// `[station][tau * 3 + comp]`
    pub coefficients: Vec<Vec<f64>>,
}

/// Interpolates node coefficients to Gauss stations of every element.
pub fn sample_stations(kind: ElementKind, ends: &[f64], nodes: &[Vec<f64>]) -> Stations {
    let n = kind.nodes();
    let (xs, ws) = gauss_legendre(n + 2);
    let mut weights = Vec::new();
    let mut coefficients = Vec::new();
    for e in 0..ends.len() - 1 {
        let le = ends[e + 1] - ends[e];
        for (xi, w) in xs.iter().zip(&ws) {
            let (v, _) = kind.shape(*xi);
            let len = nodes[0].len();
            let mut c = vec![0.0; len];
            for (i, vi) in v.iter().enumerate() {
                let node = &nodes[e * (n - 1) + i];
                c.iter_mut().zip(node).for_each(|(a, b)| *a += vi * b);
            }
            weights.push(0.5 * le * w);
            coefficients.push(c);
        }
    }
    Stations {
        weights,
        coefficients,
    }
}

/// Classifies a mode given as one or more real parts (a complex mode: real and imaginary).
pub fn classify(rigid: &RigidFields, parts: &[Stations]) -> ModeClass {
    classify_with_body(rigid, parts, None)
}

/// [`classify`] with the tip body's class energies and kinetic energy added.
pub(crate) fn classify_with_body(
    rigid: &RigidFields,
    parts: &[Stations],
    body: Option<(ClassEnergies, f64)>,
) -> ModeClass {
    let (mut energy, mut total) = body.unwrap_or_default();
    for stations in parts {
        for (w, u) in stations.weights.iter().zip(&stations.coefficients) {
            let (amps, inplane, outplane) = rigid.split(u);
            let (e, t) = station_energies(&amps.map(|a| a * a), inplane, outplane);
            for (k, class) in MotionClass::ALL.iter().enumerate() {
                // Distortion and warping are differences: clamp their round-off per station.
                let v = e.0[k];
                energy.0[k] += w * match class {
                    MotionClass::Distortion | MotionClass::Warping => v.max(0.0),
                    _ => v,
                };
            }
            total += w * t;
        }
    }
    ModeClass::from_energies(&energy, total, |field| {
        parts.first().map_or(0, |stations| {
            let signal: Vec<f64> = stations
                .coefficients
                .iter()
                .map(|u| rigid.split(u).0[field as usize])
                .collect();
            sign_changes(&signal)
        })
    })
}

/// Ordinal of each mode within its dominant class (1-based, in the given order).
pub fn ordinals(classes: &[ModeClass]) -> Vec<usize> {
    let mut seen = [0usize; 7];
    classes
        .iter()
        .map(|c| {
            seen[c.dominant.index()] += 1;
            seen[c.dominant.index()]
        })
        .collect()
}

/// Sign changes of a signal along the boom, ignoring values below [`NODE_THRESHOLD`] of its
/// peak.
pub(crate) fn sign_changes(signal: &[f64]) -> usize {
    let peak = signal.iter().fold(0.0f64, |a, s| a.max(s.abs()));
    if peak == 0.0 {
        return 0;
    }
    let mut last_sign = 0.0;
    let mut changes = 0;
    for s in signal {
        if s.abs() < NODE_THRESHOLD * peak {
            continue;
        }
        let sign = s.signum();
        if last_sign != 0.0 && sign != last_sign {
            changes += 1;
        }
        last_sign = sign;
    }
    changes
}

#[cfg(test)]
mod tests;
