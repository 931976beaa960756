//! End-to-end tests of [`super::write_deck`]: what the decks contain.

use super::deck::num;
use super::*;
use crate::analysis::paper_preset;
use crate::analysis::request::{SectionInput, SpinInput, TipLoadInput};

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
    assert!(spin.contains(
        "EALL,CENTRIF,1.000000000000e2,0.,0.,0.,1.000000000000e0,0.000000000000e0,0.000000000000e0"
    ));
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
