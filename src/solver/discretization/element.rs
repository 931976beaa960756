//! One-dimensional Lagrange beam elements along the boom axis and the mesh
//! (docs/theory.md sections 2-3).

use super::quadrature::gauss_legendre;

/// Lagrange element with 2, 3 or 4 equally spaced nodes (B2, B3, B4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// Two nodes (linear).
    B2,
    /// Three nodes (quadratic).
    B3,
    /// Four nodes (cubic).
    B4,
}

impl ElementKind {
    /// Nodes per element.
    pub fn nodes(self) -> usize {
        match self {
            ElementKind::B2 => 2,
            ElementKind::B3 => 3,
            ElementKind::B4 => 4,
        }
    }

    /// Reference node positions on `[-1, 1]`.
    pub fn reference_nodes(self) -> Vec<f64> {
        let n = self.nodes();
        (0..n)
            .map(|i| -1.0 + 2.0 * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// Shape functions and their derivatives with respect to the reference coordinate.
    pub fn shape(self, xi: f64) -> (Vec<f64>, Vec<f64>) {
        let nodes = self.reference_nodes();
        let n = nodes.len();
        let mut value = vec![0.0; n];
        let mut deriv = vec![0.0; n];
        for i in 0..n {
            let mut v = 1.0;
            for (j, xj) in nodes.iter().enumerate() {
                if j != i {
                    v *= (xi - xj) / (nodes[i] - xj);
                }
            }
            value[i] = v;
            let mut d = 0.0;
            for (k, xk) in nodes.iter().enumerate() {
                if k == i {
                    continue;
                }
                let mut term = 1.0 / (nodes[i] - xk);
                for (j, xj) in nodes.iter().enumerate() {
                    if j != i && j != k {
                        term *= (xi - xj) / (nodes[i] - xj);
                    }
                }
                d += term;
            }
            deriv[i] = d;
        }
        (value, deriv)
    }
}

/// How element lengths are distributed along the boom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Grading {
    /// Equal lengths.
    Uniform,
    /// Element ends at `y_e = L (e / n_e)^2`: short elements at the clamped root, where the
    /// restrained warping and Poisson contraction make a boundary layer (docs/theory.md section 3).
    Root,
    /// Short elements at both ends, mirrored: `y_e = 2 L s^2` for `s = e / n_e <= 1/2` and
    /// `L (1 - 2 (1 - s)^2)` above. For a tip body: its rigid end section restrains warping
    /// and Poisson contraction as the clamp does, a second boundary layer
    /// (docs/validation.md, "Tip body: convergence with the mesh").
    Ends,
}

/// Element end stations along the boom [m], from 0 (root) to `length_m` (tip).
pub fn element_ends(length_m: f64, elements: usize, grading: Grading) -> Vec<f64> {
    (0..=elements)
        .map(|e| {
            let s = e as f64 / elements as f64;
            match grading {
                Grading::Uniform => length_m * s,
                Grading::Root => length_m * s * s,
                Grading::Ends if 2 * e <= elements => 2.0 * length_m * s * s,
                Grading::Ends => length_m * (1.0 - 2.0 * (1.0 - s) * (1.0 - s)),
            }
        })
        .collect()
}

/// Axial integrals of one element, `I^{ab}_{ij} = int d^a N_i d^b N_j dy`, `a, b in {0, y}`.
/// Index `[a * 2 + b][i * n + j]`.
#[derive(Clone, Debug)]
pub struct AxialIntegrals {
    pub nodes: usize,
    pub ints: [Vec<f64>; 4],
}

impl AxialIntegrals {
    pub fn new(kind: ElementKind, length_m: f64) -> Self {
        let n = kind.nodes();
        // Products of shape functions have degree 2(n - 1); n + 1 points integrate them exactly.
        let (xs, ws) = gauss_legendre(n + 1);
        let jac = 0.5 * length_m;
        let mut ints = [
            vec![0.0; n * n],
            vec![0.0; n * n],
            vec![0.0; n * n],
            vec![0.0; n * n],
        ];
        for (xi, w) in xs.iter().zip(&ws) {
            let (v, d) = kind.shape(*xi);
            let dy: Vec<f64> = d.iter().map(|d| d / jac).collect();
            for i in 0..n {
                for j in 0..n {
                    let wj = w * jac;
                    ints[0][i * n + j] += wj * v[i] * v[j];
                    ints[1][i * n + j] += wj * v[i] * dy[j];
                    ints[2][i * n + j] += wj * dy[i] * v[j];
                    ints[3][i * n + j] += wj * dy[i] * dy[j];
                }
            }
        }
        AxialIntegrals { nodes: n, ints }
    }
}

impl AxialIntegrals {
    /// Only `I^{yy}_{ij} = int w(y) N_i,y N_j,y dy` over `[y_a, y_b]` for a smooth weight
    /// (the axial prestress of docs/theory.md section 4, quadratic in y: integrated exactly).
    pub fn weighted_yy(kind: ElementKind, y_a: f64, y_b: f64, weight: &dyn Fn(f64) -> f64) -> Self {
        let n = kind.nodes();
        let (xs, ws) = gauss_legendre(n + 2);
        let jac = 0.5 * (y_b - y_a);
        let mut yy = vec![0.0; n * n];
        for (xi, w) in xs.iter().zip(&ws) {
            let y = y_a + (xi + 1.0) * jac;
            let (_, d) = kind.shape(*xi);
            let f = weight(y) * w / jac;
            for i in 0..n {
                for j in 0..n {
                    yy[i * n + j] += f * d[i] * d[j];
                }
            }
        }
        AxialIntegrals {
            nodes: n,
            ints: [vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n], yy],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_are_a_partition_of_unity_and_interpolate() {
        for kind in [ElementKind::B2, ElementKind::B3, ElementKind::B4] {
            for xi in [-1.0, -0.3, 0.2, 1.0] {
                let (v, d) = kind.shape(xi);
                assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-14);
                assert!(d.iter().sum::<f64>().abs() < 1e-13);
            }
            for (i, x) in kind.reference_nodes().iter().enumerate() {
                let (v, _) = kind.shape(*x);
                assert!((v[i] - 1.0).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn axial_integrals_reproduce_element_length_and_stiffness() {
        let a = AxialIntegrals::new(ElementKind::B4, 0.5);
        let n = a.nodes;
        let total_mass: f64 = a.ints[0].iter().sum();
        assert!((total_mass - 0.5).abs() < 1e-14);
        // A linear field y has unit slope: sum_ij y_i y_j I^yy_ij = length.
        let y: Vec<f64> = ElementKind::B4
            .reference_nodes()
            .iter()
            .map(|x| 0.25 * (x + 1.0))
            .collect();
        let e: f64 = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| y[i] * y[j] * a.ints[3][i * n + j])
            .sum();
        assert!((e - 0.5).abs() < 1e-13);
    }

    #[test]
    fn graded_mesh_refines_the_root() {
        let ends = element_ends(1.2, 20, Grading::Root);
        assert_eq!(ends.len(), 21);
        assert!((ends[20] - 1.2).abs() < 1e-15);
        assert!(ends[1] - ends[0] < ends[20] - ends[19]);
    }

    #[test]
    fn ends_grading_is_symmetric_and_monotone() {
        for n in [1, 2, 7, 20] {
            let ends = element_ends(1.2, n, Grading::Ends);
            assert_eq!(ends[0], 0.0);
            assert!((ends[n] - 1.2).abs() < 1e-15);
            for e in 0..n {
                assert!(ends[e + 1] > ends[e], "n = {n}: {ends:?}");
                let (a, b) = (ends[e + 1] - ends[e], ends[n - e] - ends[n - e - 1]);
                assert!((a - b).abs() < 1e-12, "n = {n}, e = {e}: {a} vs {b}");
            }
        }
        let ends = element_ends(1.2, 20, Grading::Ends);
        assert!((ends[1] - 2.0 * 1.2 / 400.0).abs() < 1e-15);
    }
}
