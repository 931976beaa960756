//! The tip body's rigid joint and the two-pass correction: ccx's `*RIGID BODY` has no geometric
//! stiffness of its own, so a static pass prints the joint's constraint forces and the second
//! pass adds the stiffness they imply as springs (docs/calculix.md, "The tip body").

use super::deck::num;
use super::{err, DeckFile, ExportError};
use std::fmt::Write as _;

/// The `*RIGID BODY` that joins the tip body to the tip section: its nodes and coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidJoint {
    /// The `*RIGID BODY`'s reference node (translations) and rotation node (its rotations as
    /// the translations of this node).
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
    let mut inp = deck.inp[..cut].to_string();
    inp.push_str(&springs_text(joint, k));
    inp.push_str(&deck.inp[cut..]);
    Some(DeckFile {
        job_name: format!("{}_joint", deck.job_name),
        inp,
        ..deck.clone()
    })
}

/// The springs of [`with_rigid_joint_stiffness`], with the extra node and its `*EQUATION`s
/// when `k` couples the axes.
fn springs_text(joint: &RigidJoint, k: &[[f64; 3]; 3]) -> String {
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
    add
}

#[cfg(test)]
mod tests {
    use super::super::dat::parse_node_forces;
    use super::*;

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
}
