//! Global assembly: element matrices from section x axial integrals, scattered into sparse
//! global matrices; clamped root (docs/theory.md section 3).
//!
//! DOFs are numbered node by node (`((node - 1) * M + tau) * 3 + component` for free nodes), so
//! every column couples to one contiguous band of rows. We exploit that: the pattern is built
//! directly as a banded CSC (no triplet sort), and each element adds into it by offset.

use super::element::{element_ends, AxialIntegrals, ElementKind, Grading};
use super::nuclei::SectionIntegrals;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::Mat;
use nalgebra::Matrix3;

/// The 1-D mesh along the boom.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub kind: ElementKind,
    /// Element end stations [m].
    pub ends: Vec<f64>,
}

impl Mesh {
    pub fn new(length_m: f64, elements: usize, kind: ElementKind, grading: Grading) -> Self {
        Mesh {
            kind,
            ends: element_ends(length_m, elements, grading),
        }
    }

    pub fn elements(&self) -> usize {
        self.ends.len() - 1
    }

    pub fn nodes(&self) -> usize {
        self.elements() * (self.kind.nodes() - 1) + 1
    }

    /// Global node numbers of element `e`.
    pub fn element_nodes(&self, e: usize) -> std::ops::Range<usize> {
        let k = self.kind.nodes() - 1;
        e * k..e * k + k + 1
    }

    pub fn element_length(&self, e: usize) -> f64 {
        self.ends[e + 1] - self.ends[e]
    }
}

/// Map from (node, tau, component) to a global DOF, `None` where clamped.
#[derive(Clone, Debug)]
pub struct DofMap {
    pub m: usize,
    pub free: usize,
}

/// Free DOFs of a clamped boom of `elements` elements of `kind` at Taylor order `order`:
/// `(nodes - 1) M 3` with `M = (N + 1)(N + 2) / 2`; `None` if that overflows.
pub fn clamped_dof_count(order: usize, elements: usize, kind: ElementKind) -> Option<usize> {
    let m = order.checked_add(1)?.checked_mul(order.checked_add(2)?)? / 2;
    elements
        .checked_mul(kind.nodes() - 1)?
        .checked_mul(m)?
        .checked_mul(3)
}

impl DofMap {
    /// Clamped root: every generalized DOF of node 0 is fixed (warping and Poisson
    /// contraction restrained, docs/theory.md section 3).
    pub fn clamped_root(m: usize, nodes: usize) -> Self {
        DofMap {
            m,
            free: (nodes - 1) * m * 3,
        }
    }

    pub fn dof(&self, node: usize, tau: usize, comp: usize) -> Option<usize> {
        if node == 0 {
            None
        } else {
            Some(((node - 1) * self.m + tau) * 3 + comp)
        }
    }

    /// Local-to-global map of an element, local order `(i * M + tau) * 3 + comp`.
    pub fn element_map(&self, mesh: &Mesh, e: usize) -> Vec<Option<usize>> {
        let mut map = Vec::with_capacity(mesh.kind.nodes() * self.m * 3);
        for node in mesh.element_nodes(e) {
            for tau in 0..self.m {
                for comp in 0..3 {
                    map.push(self.dof(node, tau, comp));
                }
            }
        }
        map
    }
}

/// Dense element stiffness `K[(i,tau,a),(j,s,b)] = sum S[(a,al,tau),(b,be,s)] I^{al be}_{ij}`.
pub fn element_stiffness(si: &SectionIntegrals, axial: &AxialIntegrals) -> Mat<f64> {
    let size = axial.nodes * si.m * 3;
    let mut k = Mat::<f64>::zeros(size, size);
    element_stiffness_into(&StiffnessColumns::new(si), axial, &mut k);
    k
}

/// The section stiffness integrals `S` re-laid for [`element_stiffness_into`]: for each
/// generalized column `(b, be, s)` and axial derivative `al` of the row, the `3M` values
/// `S[(a, al, tau), (b, be, s)]` in the element's row order `tau * 3 + a`, contiguous. Made
/// once per assembly: a node pair's part of an element column is then four contiguous
/// multiply-adds of these.
pub struct StiffnessColumns {
    m: usize,
    /// Index `(((b * 2 + be) * M + s) * 2 + al) * 3M + tau * 3 + a`.
    values: Vec<f64>,
}

impl StiffnessColumns {
    pub fn new(si: &SectionIntegrals) -> Self {
        let m = si.m;
        let rows = 3 * m;
        let mut values = vec![0.0; 6 * m * 2 * rows];
        for col in 0..6 * m {
            for al in 0..2 {
                let out = &mut values[(col * 2 + al) * rows..][..rows];
                for tau in 0..m {
                    for a in 0..3 {
                        out[tau * 3 + a] = si.stiffness[((a * 2 + al) * m + tau, col)];
                    }
                }
            }
        }
        StiffnessColumns { m, values }
    }

    /// `S[(., al, .), (b, be, s)]` in row order `tau * 3 + a`.
    #[inline(always)]
    fn column(&self, b: usize, be: usize, s: usize, al: usize) -> &[f64] {
        let rows = 3 * self.m;
        &self.values[((((b * 2 + be) * self.m + s) * 2) + al) * rows..][..rows]
    }
}

/// [`element_stiffness`] written into `k` (every entry overwritten; `k` already of the
/// element's size), so that an assembly loop reuses one buffer: a fresh 336 x 336 matrix per
/// element was a page fault per 4 KB on the paper's boom (`perf`: page faults 19 % of a
/// modal solve with the per-element allocations of the assembly).
///
/// Column by column of `k`: a node pair's `3M` rows of a column are contiguous, the sum over
/// `(al, be)` of `I^{al be}_{ij}` times a re-laid column of `S` ([`StiffnessColumns`]), the
/// terms in the order `al`, then `be`, an exact zero integral skipped: each entry the same
/// sum as when the element was formed by `3 x 3` component blocks scattered into `k` (a
/// column stride per entry), bit for bit (asserted while timed), in half the time: the paper
/// boom's 20 elements 4.5 -> 2.25 ms compiled for SSE2 (a temporary timing test, 10 repeats;
/// 9.4-10.0 -> 4.3-4.8 ms while the host was busy).
#[inline(always)]
pub fn element_stiffness_into(
    columns: &StiffnessColumns,
    axial: &AxialIntegrals,
    k: &mut Mat<f64>,
) {
    let (m, n) = (columns.m, axial.nodes);
    let rows = 3 * m;
    debug_assert_eq!(k.nrows(), n * rows);
    for j in 0..n {
        for s in 0..m {
            for b in 0..3 {
                let col = k.col_as_slice_mut((j * m + s) * 3 + b);
                for i in 0..n {
                    let out = &mut col[i * rows..][..rows];
                    out.fill(0.0);
                    for al in 0..2 {
                        for be in 0..2 {
                            let w = axial.ints[al * 2 + be][i * n + j];
                            if w == 0.0 {
                                continue;
                            }
                            let y = columns.column(b, be, s, al);
                            out.iter_mut().zip(y).for_each(|(x, y)| *x += w * y);
                        }
                    }
                }
            }
        }
    }
}

/// The stiffness `K_e` on `pattern`'s band: element `e` (local-to-global map `maps[e]`, axial
/// integrals `axials[e]`) formed by [`element_stiffness_into`] and added by
/// [`BandedPattern::add`], both compiled for the CPU's vector width by pulp's dispatch (the
/// build's baseline is SSE2): the same operations in the same order, so the same bits.
pub fn assemble_stiffness(
    pattern: &BandedPattern,
    maps: &[Vec<Option<usize>>],
    integrals: &SectionIntegrals,
    axials: &[AxialIntegrals],
) -> Vec<f64> {
    struct Assemble<'a> {
        pattern: &'a BandedPattern,
        maps: &'a [Vec<Option<usize>>],
        integrals: &'a SectionIntegrals,
        axials: &'a [AxialIntegrals],
    }
    impl pulp::WithSimd for Assemble<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) -> Vec<f64> {
            let mut values = self.pattern.zeros();
            let size = self.maps.first().map_or(0, Vec::len);
            let mut element = Mat::<f64>::zeros(size, size);
            let columns = StiffnessColumns::new(self.integrals);
            for (map, axial) in self.maps.iter().zip(self.axials) {
                element_stiffness_into(&columns, axial, &mut element);
                self.pattern.add(&mut values, map, &element);
            }
            values
        }
    }
    pulp::Arch::new().dispatch(Assemble {
        pattern,
        maps,
        integrals,
        axials,
    })
}

/// Dense element matrix of the form `<g F_tau F_s> I^{ab}_{ij} * P_{ab}` where `g` is a
/// section Gram matrix (mass or area), `axial_pair` picks `I^{00}` (mass) or `I^{yy}`
/// (axial-prestress geometric stiffness) and `component` is the 3x3 matrix `P`. The assembly
/// adds it without forming it ([`BandedPattern::add_product`]); this dense form is the
/// reference that method is tested against.
#[cfg(test)]
pub fn element_product(
    gram: &Mat<f64>,
    axial: &AxialIntegrals,
    axial_pair: usize,
    component: &Matrix3<f64>,
) -> Mat<f64> {
    let (m, n) = (gram.nrows(), axial.nodes);
    let size = n * m * 3;
    let mut out = Mat::<f64>::zeros(size, size);
    for i in 0..n {
        for j in 0..n {
            let aij = axial.ints[axial_pair][i * n + j];
            for tau in 0..m {
                for s in 0..m {
                    let g = gram[(tau, s)] * aij;
                    if g == 0.0 {
                        continue;
                    }
                    for a in 0..3 {
                        for b in 0..3 {
                            let p = component[(a, b)];
                            if p != 0.0 {
                                out[((i * m + tau) * 3 + a, (j * m + s) * 3 + b)] = g * p;
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// The matrix `<g F_tau F_s> I^{00}_{ij} delta_ab` (the mass matrix for `g` the section's
/// mass Gram matrix) without its structural zeros: it couples only equal components, so it
/// is assembled once on the `(node, tau)` pairs (a third of the DOFs, a ninth of the band)
/// and each entry copied to the three components. The same entries, bit for bit, as adding
/// [`element_product`] with the identity into the whole band and pruning the zeros
/// ([`BandedPattern::to_sparse_pruned`]): each entry is the same sum of the same element
/// terms in the same order (`g * 1.0` is `g`). Why: the whole band of the paper's boom is
/// 2.1 million values zeroed, written and scanned for a matrix with a sixth of them (`perf`:
/// the mass was 15 % of a static modal solve's assembly and page faults).
///
/// Returns the whole matrix and its scalar matrix `S` on the `(node, tau)` pairs
/// (`A[3p + a, 3q + b] = delta_ab S[p, q]`), which its products read instead
/// (`linalg::sparse::component_diagonal_times`).
pub fn assemble_component_diagonal(
    mesh: &Mesh,
    dofs: &DofMap,
    gram: &Mat<f64>,
) -> ComponentDiagonal {
    let m = dofs.m;
    let n = dofs.free;
    let scalar_maps: Vec<Vec<Option<usize>>> = (0..mesh.elements())
        .map(|e| {
            mesh.element_nodes(e)
                .flat_map(|node| (0..m).map(move |tau| (node, tau)))
                .map(|(node, tau)| dofs.dof(node, tau, 0).map(|d| d / 3))
                .collect()
        })
        .collect();
    let pattern = BandedPattern::new(n / 3, &scalar_maps);
    let mut values = pattern.zeros();
    for (e, map) in scalar_maps.iter().enumerate() {
        let axial = AxialIntegrals::new(mesh.kind, mesh.element_length(e));
        pattern.add_terms(&mut values, map, 1, &[(0, 0, 1.0)], gram, &axial, 0);
    }
    let scalar = pattern.to_sparse_pruned(&values);
    let (scalar_pattern, scalar_values) = (scalar.symbolic(), scalar.val());
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0);
    let nnz = 3 * scalar_values.len();
    let (mut row_idx, mut vals) = (Vec::with_capacity(nnz), Vec::with_capacity(nnz));
    for c in 0..n {
        let (q, b) = (c / 3, c % 3);
        let range = scalar_pattern.col_ptr()[q]..scalar_pattern.col_ptr()[q + 1];
        row_idx.extend(
            scalar_pattern.row_idx()[range.clone()]
                .iter()
                .map(|r| 3 * r + b),
        );
        vals.extend_from_slice(&scalar_values[range]);
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    ComponentDiagonal {
        whole: SparseColMat::new(symbolic, vals),
        scalar,
    }
}

/// A matrix that couples only equal components of the DOFs, whole and as its scalar matrix
/// ([`assemble_component_diagonal`]).
pub struct ComponentDiagonal {
    pub whole: SparseColMat<usize, f64>,
    pub scalar: SparseColMat<usize, f64>,
}

/// Sparsity pattern where each column holds one contiguous band of rows.
#[derive(Clone, Debug)]
pub struct BandedPattern {
    n: usize,
    lo: Vec<usize>,
    col_ptr: Vec<usize>,
}

impl BandedPattern {
    pub fn new(n: usize, element_maps: &[Vec<Option<usize>>]) -> Self {
        let mut lo = vec![usize::MAX; n];
        let mut hi = vec![0usize; n];
        for map in element_maps {
            let dofs: Vec<usize> = map.iter().flatten().copied().collect();
            let (Some(&min), Some(&max)) = (dofs.iter().min(), dofs.iter().max()) else {
                continue;
            };
            for &c in &dofs {
                lo[c] = lo[c].min(min);
                hi[c] = hi[c].max(max);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        for c in 0..n {
            if lo[c] == usize::MAX {
                lo[c] = c;
                hi[c] = c;
            }
            let last = col_ptr[c];
            col_ptr.push(last + hi[c] - lo[c] + 1);
        }
        BandedPattern { n, lo, col_ptr }
    }

    pub fn zeros(&self) -> Vec<f64> {
        vec![0.0; self.col_ptr[self.n]]
    }

    /// Adds a dense element matrix into `values` through its local-to-global map.
    #[inline(always)]
    pub fn add(&self, values: &mut [f64], map: &[Option<usize>], element: &Mat<f64>) {
        // The map's runs of consecutive global DOFs (the whole element but a clamped node):
        // each column of the element then adds as contiguous slices, the same sums as entry
        // by entry (4.7 % of a static modal solve's samples went to the indexed adds, `perf`).
        let mut runs: Vec<(usize, usize, usize)> = Vec::new();
        for (l, g) in map.iter().enumerate() {
            let Some(g) = *g else { continue };
            match runs.last_mut() {
                Some((l0, g0, len)) if *l0 + *len == l && *g0 + *len == g => *len += 1,
                _ => runs.push((l, g, 1)),
            }
        }
        for (lj, gj) in map.iter().enumerate() {
            let Some(c) = *gj else { continue };
            let (start, lo) = (self.col_ptr[c], self.lo[c]);
            let col = element.col_as_slice(lj);
            for &(l0, g0, len) in &runs {
                let target = &mut values[start + g0 - lo..start + g0 - lo + len];
                for (v, e) in target.iter_mut().zip(&col[l0..l0 + len]) {
                    *v += e;
                }
            }
        }
    }

    /// Adds the element matrix of [`element_product`] into `values` directly, entry by entry
    /// through the element's local-to-global map, without forming it: the same sums as
    /// `add(values, map, &element_product(..))` (each global entry gets one term per element,
    /// skipped where that term is exactly zero), bit for bit, without the dense 336 x 336
    /// element matrix of the paper's boom or the two thirds of it that an identity component
    /// leaves zero.
    pub fn add_product(
        &self,
        values: &mut [f64],
        map: &[Option<usize>],
        gram: &Mat<f64>,
        axial: &AxialIntegrals,
        axial_pair: usize,
        component: &Matrix3<f64>,
    ) {
        let nonzero: Vec<(usize, usize, f64)> = (0..3)
            .flat_map(|a| (0..3).map(move |b| (a, b)))
            .map(|(a, b)| (a, b, component[(a, b)]))
            .filter(|&(_, _, p)| p != 0.0)
            .collect();
        self.add_terms(values, map, 3, &nonzero, gram, axial, axial_pair);
    }

    /// Adds `<g F_tau F_s> I_ij p` at `((i, tau, a), (j, s, b))` for each `(a, b, p)` of
    /// `nonzero`, with `components` DOFs per `(node, tau)` in `map` (3 for the beam's
    /// displacements, 1 for a scalar field); a term that is exactly zero is skipped.
    #[allow(clippy::too_many_arguments)]
    fn add_terms(
        &self,
        values: &mut [f64],
        map: &[Option<usize>],
        components: usize,
        nonzero: &[(usize, usize, f64)],
        gram: &Mat<f64>,
        axial: &AxialIntegrals,
        axial_pair: usize,
    ) {
        let (m, n) = (gram.nrows(), axial.nodes);
        for j in 0..n {
            for s in 0..m {
                for i in 0..n {
                    let aij = axial.ints[axial_pair][i * n + j];
                    for tau in 0..m {
                        let g = gram[(tau, s)] * aij;
                        if g == 0.0 {
                            continue;
                        }
                        for &(a, b, p) in nonzero {
                            let (Some(r), Some(c)) = (
                                map[(i * m + tau) * components + a],
                                map[(j * m + s) * components + b],
                            ) else {
                                continue;
                            };
                            values[self.col_ptr[c] + r - self.lo[c]] += g * p;
                        }
                    }
                }
            }
        }
    }

    /// Like [`Self::to_sparse`] but drops exact zeros (the mass matrix couples only equal
    /// components, so two thirds of its band are structurally zero).
    pub fn to_sparse_pruned(&self, values: &[f64]) -> SparseColMat<usize, f64> {
        let nnz = values.iter().filter(|v| **v != 0.0).count();
        let mut col_ptr = Vec::with_capacity(self.n + 1);
        let mut row_idx = Vec::with_capacity(nnz);
        let mut vals = Vec::with_capacity(nnz);
        col_ptr.push(0);
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                if values[k] != 0.0 {
                    row_idx.push(self.lo[c] + k - self.col_ptr[c]);
                    vals.push(values[k]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let symbolic = SymbolicSparseColMat::new_checked(self.n, self.n, col_ptr, None, row_idx);
        SparseColMat::new(symbolic, vals)
    }

    pub fn to_sparse(&self, values: Vec<f64>) -> SparseColMat<usize, f64> {
        let mut row_idx = Vec::with_capacity(values.len());
        for c in 0..self.n {
            let len = self.col_ptr[c + 1] - self.col_ptr[c];
            row_idx.extend(self.lo[c]..self.lo[c] + len);
        }
        let symbolic =
            SymbolicSparseColMat::new_checked(self.n, self.n, self.col_ptr.clone(), None, row_idx);
        SparseColMat::new(symbolic, values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::model::{BeamModel, ModelSpec};

    /// `add_product` sums exactly what adding the dense element matrix did, bit for bit, for
    /// a diagonal, a skew and a full component on a graded mesh with a clamped first node.
    #[test]
    fn adding_an_element_product_directly_is_the_dense_assembly_bit_for_bit() {
        let model = BeamModel::build(&ModelSpec::paper_boom(2, 5, Grading::Root)).unwrap();
        let components = [
            Matrix3::identity(),
            Matrix3::new(0.0, -2.0, 0.5, 2.0, 0.0, -1.0, -0.5, 1.0, 0.0),
            Matrix3::new(1.0, 0.3, -0.7, 0.2, -1.5, 0.4, 0.9, 0.6, 2.5),
        ];
        for component in components {
            for pair in [0, 3] {
                let (mut dense, mut direct) = (model.pattern.zeros(), model.pattern.zeros());
                for e in 0..model.mesh.elements() {
                    let map = model.dofs.element_map(&model.mesh, e);
                    let axial = AxialIntegrals::new(ElementKind::B4, model.mesh.element_length(e));
                    let g = &model.integrals.mass;
                    let element = element_product(g, &axial, pair, &component);
                    model.pattern.add(&mut dense, &map, &element);
                    model
                        .pattern
                        .add_product(&mut direct, &map, g, &axial, pair, &component);
                }
                assert!(dense.iter().any(|v| *v != 0.0));
                assert_eq!(dense, direct);
            }
        }
    }

    /// The mass assembled on the `(node, tau)` pairs is the whole band's pruned mass, pattern
    /// and values, bit for bit.
    #[test]
    fn the_component_diagonal_mass_is_the_pruned_band_bit_for_bit() {
        let model = BeamModel::build(&ModelSpec::paper_boom(3, 4, Grading::Root)).unwrap();
        let mut band = model.pattern.zeros();
        for e in 0..model.mesh.elements() {
            let map = model.dofs.element_map(&model.mesh, e);
            let axial = AxialIntegrals::new(ElementKind::B4, model.mesh.element_length(e));
            let element = element_product(&model.integrals.mass, &axial, 0, &Matrix3::identity());
            model.pattern.add(&mut band, &map, &element);
        }
        let pruned = model.pattern.to_sparse_pruned(&band);
        let direct =
            assemble_component_diagonal(&model.mesh, &model.dofs, &model.integrals.mass).whole;
        assert_eq!(pruned.symbolic().col_ptr(), direct.symbolic().col_ptr());
        assert_eq!(pruned.symbolic().row_idx(), direct.symbolic().row_idx());
        assert_eq!(pruned.val(), direct.val());
    }
}
