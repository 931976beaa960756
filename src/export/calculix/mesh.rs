//! The mesh of one request, shared by all spin rates: the boom's grid placed along `y` from the
//! clamp at `r0`, graded along, and the tip body's block with its rigid joint.

use super::grid::Grid;
use super::options::{DeckOptions, ElementFamily, MeshCounts};
use super::rigid::RigidJoint;
use super::section::Section;
use super::MeshFacts;
use crate::analysis::request::{AnalysisRequest, TipLoadInput};
use std::collections::BTreeSet;

/// The boom and tip body of a request, before meshing.
pub(super) struct Body {
    pub(super) length_m: f64,
    pub(super) base_radius_m: f64,
    pub(super) area_m2: f64,
    pub(super) boom_mass_kg: f64,
    pub(super) tip: Option<Tip>,
}

/// The tip body: a homogeneous cuboid flush against the tip section.
pub(super) struct Tip {
    pub(super) mass_kg: f64,
    pub(super) edges_yxz_m: [f64; 3],
    /// Centre of mass in the hub frame [m].
    pub(super) centre_m: [f64; 3],
    /// About the centre of mass, axes x, y, z [kg m^2].
    pub(super) inertia_kg_m2: [f64; 3],
}

impl Body {
    pub(super) fn new(req: &AnalysisRequest, section: &Section) -> Body {
        let length_m = req.boom.length_m;
        let r0 = base_radius_m(req);
        let area_m2 = section.area_m2();
        let boom_mass_kg = req.material.density_kg_m3 * area_m2 * length_m;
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
        Body {
            length_m,
            base_radius_m: r0,
            area_m2,
            boom_mass_kg,
            tip,
        }
    }
}

/// Base radius `r0` [m] of a request.
fn base_radius_m(req: &AnalysisRequest) -> f64 {
    match (req.hub.base_radius_m, req.hub.base_radius_ratio) {
        (Some(r0), _) => r0,
        (None, Some(delta)) => delta * req.boom.length_m,
        (None, None) => 0.0,
    }
}

/// The tip body's mass [kg] (`mass_kg`, or `mass_ratio` times the boom mass), if positive.
fn tip_mass_kg(tip: &TipLoadInput, boom_mass_kg: f64) -> Option<f64> {
    let m = match (tip.mass_kg, tip.mass_ratio) {
        (Some(m), _) => m,
        (None, Some(r)) => r * boom_mass_kg,
        (None, None) => return None,
    };
    (m > 0.0).then_some(m)
}

/// Inertia of a homogeneous cuboid about its centre, axes x, y, z, for edges along y, x, z.
fn cuboid_inertia_kg_m2(mass_kg: f64, along_y_m: f64, along_x_m: f64, along_z_m: f64) -> [f64; 3] {
    let k = mass_kg / 12.0;
    let (ly, lx, lz) = (along_y_m, along_x_m, along_z_m);
    [
        k * (ly * ly + lz * lz),
        k * (lx * lx + lz * lz),
        k * (lx * lx + ly * ly),
    ]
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

/// The mesh of one request (shared by all spin rates). Node ids are 1-based: node `id` is at
/// `nodes[id - 1]`.
pub(super) struct Mesh {
    pub(super) nodes: Vec<[f64; 3]>,
    pub(super) boom_elements: Vec<Vec<usize>>,
    pub(super) boom_type: &'static str,
    pub(super) tip_elements: Vec<Vec<usize>>,
    pub(super) root: Vec<usize>,
    /// Nodes tied into the rigid tip body (tip section plus block face or whole block).
    pub(super) rigid: Vec<usize>,
    pub(super) ref_node: Option<usize>,
    pub(super) rot_node: Option<usize>,
    boom_node_count: usize,
    /// Element ends along the boom, from the root [m].
    element_ends_m: Vec<f64>,
}

impl Mesh {
    /// The boom's mesh, and the tip body's block when the request has one.
    pub(super) fn new(
        section: &Section,
        body: &Body,
        counts: MeshCounts,
        opts: &DeckOptions,
    ) -> Mesh {
        let ends = element_ends_m(
            body.length_m,
            counts.along,
            opts.root_grading_exponent,
            body.tip.is_some(),
        );
        let (mut mesh, tip_section) =
            boom_mesh(section, counts, opts.element, body.base_radius_m, ends);
        if let Some(tip) = &body.tip {
            let y_plane = body.base_radius_m + body.length_m;
            mesh.add_tip_block(tip, opts.tip_block_elements, tip_section, y_plane);
        }
        mesh
    }

    /// The block of `nb`^3 C3D20R of the tip body, its near face and the tip section
    /// (`tip_section`) as one rigid set, and the reference and rotation nodes of the joint at
    /// the tip-section centroid `(0, y_plane, 0)`.
    fn add_tip_block(&mut self, tip: &Tip, nb: usize, tip_section: Vec<usize>, y_plane: f64) {
        let [ly, lx, lz] = tip.edges_yxz_m;
        let [cx, cy, cz] = tip.centre_m;
        let (bgrid, border) = Grid::new(nb, nb, nb, false, self.nodes.len() + 1);
        let h = (2 * nb) as f64;
        for &(iu, it, iw) in &border {
            self.nodes.push([
                cx + lx * (iu as f64 / h - 0.5),
                cy + ly * (iw as f64 / h - 0.5),
                cz + lz * (it as f64 / h - 0.5),
            ]);
        }
        let nodes = &self.nodes;
        self.tip_elements = bgrid.bricks(&|id: usize| nodes[id - 1]);
        let mut rigid: BTreeSet<usize> = tip_section.into_iter().collect();
        // The block's near face and the tip section form one rigid body.
        for (k, &(_, _, iw)) in border.iter().enumerate() {
            if iw == 0 {
                rigid.insert(self.boom_node_count + k + 1);
            }
        }
        self.rigid = rigid.into_iter().collect();
        self.nodes.push([0.0, y_plane, 0.0]);
        self.ref_node = Some(self.nodes.len());
        self.nodes.push([0.0, y_plane, 0.0]);
        self.rot_node = Some(self.nodes.len());
    }

    /// What the deck contains, for [`super::Deck::mesh`].
    pub(super) fn facts(&self, body: &Body, counts: MeshCounts) -> MeshFacts {
        let lens: Vec<f64> = self
            .element_ends_m
            .windows(2)
            .map(|w| w[1] - w[0])
            .collect();
        let tip = body.tip.as_ref();
        MeshFacts {
            element_type: self.boom_type,
            counts,
            boom_nodes: self.boom_node_count,
            boom_elements: self.boom_elements.len(),
            tip_nodes: self.nodes.len() - self.boom_node_count,
            tip_elements: self.tip_elements.len(),
            shortest_along_m: lens.iter().copied().fold(f64::INFINITY, f64::min),
            longest_along_m: lens.iter().copied().fold(0.0, f64::max),
            area_m2: body.area_m2,
            boom_mass_kg: body.boom_mass_kg,
            base_radius_m: body.base_radius_m,
            tip_mass_kg: tip.map(|t| t.mass_kg),
            tip_inertia_kg_m2: tip.map(|t| t.inertia_kg_m2),
            tip_centre_m: tip.map(|t| t.centre_m),
        }
    }

    /// The tip body's `*RIGID BODY`, when the mesh has one.
    pub(super) fn rigid_joint(&self) -> Option<RigidJoint> {
        let (ref_node, rot_node) = self.ref_node.zip(self.rot_node)?;
        Some(RigidJoint {
            ref_node,
            rot_node,
            ref_m: self.nodes[ref_node - 1],
            nodes: self.rigid.iter().map(|&n| (n, self.nodes[n - 1])).collect(),
            next_node: self.nodes.len() + 1,
            next_element: self.boom_elements.len() + self.tip_elements.len() + 1,
        })
    }
}

/// The boom alone (nodes from 1, along-major; elements from 1) with element ends `ends` [m]
/// from the clamp at `y = r0`; also the nodes of the tip section.
fn boom_mesh(
    section: &Section,
    counts: MeshCounts,
    element: ElementFamily,
    r0: f64,
    ends: Vec<f64>,
) -> (Mesh, Vec<usize>) {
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
        ElementFamily::Solid => (grid.bricks(&|id: usize| nodes[id - 1]), "C3D20R"),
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
    let mesh = Mesh {
        nodes,
        boom_elements,
        boom_type,
        tip_elements: Vec::new(),
        root,
        rigid: Vec::new(),
        ref_node: None,
        rot_node: None,
        boom_node_count,
        element_ends_m: ends,
    };
    (mesh, tip_section)
}

#[cfg(test)]
mod tests {
    use super::super::grid::orientation;
    use super::*;
    use crate::analysis::paper_preset;
    use crate::analysis::request::SectionInput;

    #[test]
    fn every_brick_has_a_positive_jacobian() {
        for input in [
            SectionInput::Rectangle {
                width_m: 0.02,
                height_m: 0.01,
                rotation_rad: 0.0,
            },
            paper_preset().boom.section,
            SectionInput::ClosedTube {
                radius_m: 0.01,
                thickness_m: 0.001,
                rotation_rad: 0.3,
            },
        ] {
            let section = Section::new(&input);
            let counts = MeshCounts {
                along: 3,
                across: 6,
                through: 2,
            };
            let ends = element_ends_m(1.0, counts.along, 1.5, false);
            let (mesh, _) = boom_mesh(&section, counts, ElementFamily::Solid, 0.5, ends);
            let pos = |id: usize| mesh.nodes[id - 1];
            for el in &mesh.boom_elements {
                assert_eq!(el.len(), 20);
                assert!(orientation(el, &pos) > 0.0);
            }
        }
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
}
