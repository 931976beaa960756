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

use super::element::ElementKind;
use super::expansion::SectionBasis;
use super::quadrature::gauss_legendre;
use faer::Mat;

pub const CLASS_NAMES: [&str; 7] = [
    "bending-x",
    "bending-z",
    "axial",
    "torsion",
    "section-rotation",
    "distortion",
    "warping",
];

/// Mass-weighted shares of one mode, in the order of [`CLASS_NAMES`], adding to one.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeClass {
    pub shares: [f64; 7],
    /// Index into [`CLASS_NAMES`] of the largest share.
    pub dominant: usize,
    /// Sign changes along the boom (root excluded) of the dominant motion; `None` for
    /// distortion and warping.
    pub nodes: Option<usize>,
}

impl ModeClass {
    pub fn dominant_name(&self) -> &'static str {
        CLASS_NAMES[self.dominant]
    }

    /// "torsion 1 (77 % torsion, 23 % bending-x)": the dominant class with its ordinal among
    /// the reported modes, and every share of 5 % or more.
    pub fn label(&self, ordinal: usize) -> String {
        let mut parts: Vec<(usize, f64)> = self
            .shares
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, s)| *s >= 0.05)
            .collect();
        parts.sort_by(|a, b| b.1.total_cmp(&a.1));
        let detail: Vec<String> = parts
            .iter()
            .map(|(i, s)| format!("{:.0} % {}", 100.0 * s, CLASS_NAMES[*i]))
            .collect();
        format!(
            "{} {} ({})",
            self.dominant_name(),
            ordinal,
            detail.join(", ")
        )
    }
}

/// Rigid section motions orthonormalized in the section mass inner product.
pub struct RigidFields {
    m: usize,
    /// Each field: coefficients `[tau * 3 + comp]`. Order: tx, tz, torsion | ty, rot-x, rot-z.
    fields: Vec<Vec<f64>>,
    section_mass: Mat<f64>,
}

impl RigidFields {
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
        let m = self.m;
        let mut s = 0.0;
        for t in 0..m {
            for r in 0..m {
                let g = self.section_mass[(t, r)];
                if g == 0.0 {
                    continue;
                }
                for c in 0..3 {
                    s += u[t * 3 + c] * g * v[r * 3 + c];
                }
            }
        }
        s
    }

    /// Energies of one section field: `[tx, tz, torsion, ty, rotx, rotz]` projections,
    /// the in-plane and out-of-plane totals, and the signed rigid amplitudes.
    /// One product with the section mass, then dot products only.
    fn split(&self, u: &[f64]) -> ([f64; 6], f64, f64) {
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
        let mut amps = [0.0; 6];
        for (k, f) in self.fields.iter().enumerate() {
            amps[k] = f.iter().zip(&mu).map(|(a, b)| a * b).sum();
        }
        let (mut inplane, mut outplane) = (0.0, 0.0);
        for t in 0..m {
            inplane += u[t * 3] * mu[t * 3] + u[t * 3 + 2] * mu[t * 3 + 2];
            outplane += u[t * 3 + 1] * mu[t * 3 + 1];
        }
        (amps, inplane, outplane)
    }
}

/// Section coefficients of a mode at sampling stations along the boom, with axial weights.
pub struct Stations {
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
    let mut energy = [0.0; 7];
    let mut total = 0.0;
    for stations in parts {
        for (w, u) in stations.weights.iter().zip(&stations.coefficients) {
            let (amps, inplane, outplane) = rigid.split(u);
            let e = station_energies(&amps.map(|a| a * a), inplane, outplane);
            for k in 0..7 {
                // Distortion and warping are differences: clamp their round-off per station.
                energy[k] += w * if k >= 5 { e[k].max(0.0) } else { e[k] };
            }
            total += w * e[7];
        }
    }
    let (shares, dominant) = shares_of(&energy, total);
    let nodes = parts.first().and_then(|s| count_nodes(rigid, s, dominant));
    ModeClass {
        shares,
        dominant,
        nodes,
    }
}

/// Class energies of one station, `[bending-x, bending-z, axial, torsion, section rotation,
/// distortion, warping, total]`, from the products `sq[f]` of the rigid amplitudes (fields
/// tx, tz, torsion, ty, rot-x, rot-z) and the in-plane and out-of-plane totals.
fn station_energies(sq: &[f64; 6], inplane: f64, outplane: f64) -> [f64; 8] {
    [
        sq[0],
        sq[1],
        sq[3],
        sq[2],
        sq[4] + sq[5],
        inplane - sq[0] - sq[1] - sq[2],
        outplane - sq[3] - sq[4] - sq[5],
        inplane + outplane,
    ]
}

/// Shares (non-negative, over `total`) and the dominant class.
fn shares_of(energy: &[f64; 7], total: f64) -> ([f64; 7], usize) {
    let mut shares = [0.0; 7];
    if total > 0.0 {
        for (share, e) in shares.iter_mut().zip(energy) {
            *share = (e / total).max(0.0);
        }
    }
    let dominant = (0..7)
        .max_by(|&a, &b| shares[a].total_cmp(&shares[b]))
        .unwrap_or(0);
    (shares, dominant)
}

/// The rigid field whose amplitude's sign changes count the nodes of a class (none for
/// distortion and warping).
fn node_field(class: usize) -> Option<usize> {
    match class {
        0 => Some(0),
        1 => Some(1),
        3 => Some(2),
        2 => Some(3),
        4 => Some(4),
        _ => None,
    }
}

fn count_nodes(rigid: &RigidFields, stations: &Stations, class: usize) -> Option<usize> {
    let amp_index = node_field(class)?;
    let signal: Vec<f64> = stations
        .coefficients
        .iter()
        .map(|u| rigid.split(u).0[amp_index])
        .collect();
    Some(sign_changes(&signal))
}

/// Ordinal of each mode within its dominant class (1-based, in the given order).
pub fn ordinals(classes: &[ModeClass]) -> Vec<usize> {
    let mut seen = [0usize; 7];
    classes
        .iter()
        .map(|c| {
            seen[c.dominant] += 1;
            seen[c.dominant]
        })
        .collect()
}

/// The classifier in the coordinates of a reduced basis `V`: every energy of [`classify`] is a
/// quadratic form of the section fields, hence `y^H Q_k y` for a mode `V y`, with
/// `Q_k = sum_stations w (.)` precomputed once per basis. A complex mode's real and imaginary
/// parts add up exactly as in [`classify`] (per-station clamping of round-off aside).
pub struct ReducedClassifier {
    r: usize,
    /// Seven class forms and the total, each `r x r` row-major.
    forms: Vec<Vec<f64>>,
    /// Rigid amplitudes per station, `[station][field * r + j]`, for the node count.
    amps: Vec<Vec<f64>>,
}

impl ReducedClassifier {
    /// `basis_stations[j]`: the stations of basis vector `j` (all with the same weights).
    pub fn new(rigid: &RigidFields, basis_stations: &[Stations]) -> Self {
        let r = basis_stations.len();
        let m = rigid.m;
        let n_st = basis_stations.first().map_or(0, |s| s.weights.len());
        let mut forms = vec![vec![0.0; r * r]; 8];
        let mut amps = vec![vec![0.0; 6 * r]; n_st];
        let mut mu = vec![vec![0.0; 3 * m]; r];
        for s in 0..n_st {
            let w = basis_stations[0].weights[s];
            // (Mass x I) u for every basis vector at this station.
            for j in 0..r {
                let u = &basis_stations[j].coefficients[s];
                let out = &mut mu[j];
                out.iter_mut().for_each(|v| *v = 0.0);
                for a in 0..m {
                    for t in 0..m {
                        let g = rigid.section_mass[(a, t)];
                        if g == 0.0 {
                            continue;
                        }
                        for c in 0..3 {
                            out[a * 3 + c] += g * u[t * 3 + c];
                        }
                    }
                }
                for (f, field) in rigid.fields.iter().enumerate() {
                    amps[s][f * r + j] = field.iter().zip(out.iter()).map(|(a, b)| a * b).sum();
                }
            }
            for i in 0..r {
                let ui = &basis_stations[i].coefficients[s];
                let ai: Vec<f64> = (0..6).map(|f| amps[s][f * r + i]).collect();
                for j in 0..r {
                    let mj = &mu[j];
                    let (mut inp, mut outp) = (0.0, 0.0);
                    for t in 0..m {
                        inp += ui[t * 3] * mj[t * 3] + ui[t * 3 + 2] * mj[t * 3 + 2];
                        outp += ui[t * 3 + 1] * mj[t * 3 + 1];
                    }
                    let sq: [f64; 6] = std::array::from_fn(|f| ai[f] * amps[s][f * r + j]);
                    let idx = i * r + j;
                    for (form, e) in forms.iter_mut().zip(station_energies(&sq, inp, outp)) {
                        form[idx] += w * e;
                    }
                }
            }
        }
        ReducedClassifier { r, forms, amps }
    }

    /// Class of the mode `V y` (complex coefficients as `(re, im)` pairs).
    pub fn classify(&self, y: &[(f64, f64)]) -> ModeClass {
        let r = self.r;
        let form = |q: &[f64]| -> f64 {
            let mut s = 0.0;
            for i in 0..r {
                let (ar, ai) = y[i];
                let (mut br, mut bi) = (0.0, 0.0);
                for j in 0..r {
                    br += q[i * r + j] * y[j].0;
                    bi += q[i * r + j] * y[j].1;
                }
                s += ar * br + ai * bi;
            }
            s
        };
        let energy: [f64; 7] = std::array::from_fn(|k| form(&self.forms[k]));
        let (shares, dominant) = shares_of(&energy, form(&self.forms[7]));
        let nodes = node_field(dominant).map(|f| {
            let signal: Vec<f64> = self
                .amps
                .iter()
                .map(|a| (0..r).map(|j| a[f * r + j] * y[j].0).sum())
                .collect();
            sign_changes(&signal)
        });
        ModeClass {
            shares,
            dominant,
            nodes,
        }
    }
}

fn sign_changes(signal: &[f64]) -> usize {
    let peak = signal.iter().fold(0.0f64, |a, s| a.max(s.abs()));
    if peak == 0.0 {
        return 0;
    }
    let mut last_sign = 0.0;
    let mut changes = 0;
    for s in signal {
        if s.abs() < 1e-3 * peak {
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
