//! The satellite's modal model as a flexible-body input file of NASA Goddard's 42 simulator
//! (github ericstoneking/42, read by `InitFlexModes` in `Source/42init.c`; its example is
//! `InOut/Flex_Simple.txt`), for `format=42` of the modal-model endpoint and
//! `boomcuf export modal --format 42`.
//!
//! What is written (docs/satellite.md section 13): the whole satellite as one flexible body
//! whose frame is the satellite frame with its origin at the centre of mass, the modes of all
//! booms stacked (boom 0's first, `Nf` in all); the modal mass matrix (unit modal mass, 1 kg on
//! the diagonal), the stiffness `diag(w^2)` [N/m] (the clamped modes at the model's spin rate:
//! `Kq + Omega^2 K2q`, so the centrifugal stiffening at that rate is in it), the damping
//! `Phi^T D Phi` [kg/s]; the momentum modal integrals `Pf` (the translation participation [kg])
//! and `Hf` (the rotation participation about the centre of mass [kg m]), which 42 uses with its
//! reference point at the body's origin (`REFPT_JOINT`; with `REFPT_CM` it sets them to zero);
//! analysis node `b` is the tip of boom `b` (its translation shape `PSI`, and the tip body's
//! rotation `THETA` where the boom has one). Not written (counts of zero): the joint nodes' shapes (the booms are clamped to the
//! hub, which is part of this body) and the second-order modal integrals `L` and `N` (42 forms
//! its modal Coriolis and centrifugal terms from them; this model keeps their products with
//! the spin only), so in 42 the modes have no spin coupling beyond `Pf` and `Hf`.
//!
//! Every heading and comment is shorter than 80 characters and every data line ends in a `!`
//! comment: 42 reads each line as `fscanf("... %[^\n] %[\n]")`, the rest of the line into an
//! 80-character buffer, and the blank before `%[^\n]` skips newlines, so a data line without a
//! comment would make it take the next line as the comment.
//! Invariant: a pure function of the modal model; no I/O.

use crate::analysis::modal::ModalModel;
use std::fmt::Write as _;

/// Why a 42 file cannot be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Flex42Error {
    /// A mode is divergent (42 takes `sqrt(Kf / Mf)` as its frequency).
    #[error(
        "boom {boom} mode {mode} is divergent at this spin rate (w^2 = {w2:e} rad^2/s^2): \
         42 needs every mode's stiffness positive; choose a lower `spin`"
    )]
    Divergent {
        /// 0-based boom.
        boom: usize,
        /// 1-based mode.
        mode: usize,
        /// `w^2` [rad^2/s^2].
        w2: f64,
    },
}

fn heading(out: &mut String, text: &str) {
    let _ = writeln!(out, "{text}");
}

/// The 42 flexible-body file of `model` (module doc).
pub fn flex_file_42(model: &ModalModel) -> Result<String, Flex42Error> {
    // The stacked modes: (boom, mode) per flex coordinate.
    let mut coords = Vec::new();
    for b in &model.booms {
        for m in &b.modes {
            if m.eigenvalue_rad2_per_s2 <= 0.0 {
                return Err(Flex42Error::Divergent {
                    boom: b.index,
                    mode: m.index,
                    w2: m.eigenvalue_rad2_per_s2,
                });
            }
            coords.push((b.index, m));
        }
    }
    let nf = coords.len();
    let mut out = String::new();
    heading(
        &mut out,
        "<<<<<<<<<<<<<<  Flexible Body Inputs for 42  >>>>>>>>>>>>>>>>>>>",
    );
    let _ = writeln!(
        out,
        "boomcuf satellite at {} rad/s          ! Description",
        model.spin_rad_s
    );
    let _ = writeln!(
        out,
        "{nf}                                   ! Number of Flex Modes"
    );
    heading(
        &mut out,
        "****************** Initial Modal States x, u  ******************",
    );
    for k in 0..nf {
        let _ = writeln!(out, "0.0  0.0                          ! Mode {k}  x, u");
    }
    heading(
        &mut out,
        "****************** Joint Node Mode Shapes *********************",
    );
    heading(
        &mut out,
        "*******  Non-zero Translation Mode Shape (PSI) Elements ********",
    );
    let _ = writeln!(
        out,
        "0                                  ! Number of non-zero elements"
    );
    heading(
        &mut out,
        "*******  Non-zero Rotation Mode Shape (THETA) Elements ********",
    );
    let _ = writeln!(
        out,
        "0                                  ! Number of non-zero elements"
    );
    heading(
        &mut out,
        "**************** Analysis Node Mode Shapes *********************",
    );
    heading(
        &mut out,
        "*******  Non-zero Translation Mode Shape (PSI) Elements ********",
    );
    let mut psi = Vec::new();
    for (k, (b, m)) in coords.iter().enumerate() {
        for (axis, v) in m.tip_shape_m_per_m.iter().enumerate() {
            if *v != 0.0 {
                psi.push((k, *b, axis, *v));
            }
        }
    }
    let _ = writeln!(
        out,
        "{}                                 ! Number of non-zero elements",
        psi.len()
    );
    for (k, node, axis, v) in &psi {
        let _ = writeln!(out, "{k} {node} {axis} {v:e}  ! [Mode] [Node] [Axis] Value");
    }
    heading(
        &mut out,
        "*******  Non-zero Rotation Mode Shape (THETA) Elements ********",
    );
    let mut theta = Vec::new();
    for (k, (b, m)) in coords.iter().enumerate() {
        for (axis, v) in m.tip_rotation_rad_per_m.iter().flatten().enumerate() {
            if *v != 0.0 {
                theta.push((k, *b, axis, *v));
            }
        }
    }
    let _ = writeln!(
        out,
        "{}                                 ! Number of non-zero elements",
        theta.len()
    );
    for (k, node, axis, v) in &theta {
        let _ = writeln!(out, "{k} {node} {axis} {v:e}  ! [Mode] [Node] [Axis] Value");
    }
    // Block-diagonal matrices over the booms: (row, col, value) of the non-zeros.
    let blocks = |pick: &dyn Fn(usize, usize, usize) -> f64| -> Vec<(usize, usize, f64)> {
        let mut entries = Vec::new();
        let mut start = 0;
        for b in &model.booms {
            let n = b.modes.len();
            for i in 0..n {
                for j in 0..n {
                    let v = pick(b.index, i, j);
                    if v != 0.0 {
                        entries.push((start + i, start + j, v));
                    }
                }
            }
            start += n;
        }
        entries
    };
    let mass = blocks(&|_, i, j| if i == j { 1.0 } else { 0.0 });
    let stiffness = blocks(&|b, i, j| {
        if i == j {
            model.booms[b].modes[i].eigenvalue_rad2_per_s2
        } else {
            0.0
        }
    });
    let damping = blocks(&|b, i, j| {
        model.booms[b]
            .damping_kg_per_s
            .as_ref()
            .and_then(|d| d.get(i).and_then(|r| r.get(j)))
            .copied()
            .unwrap_or(0.0)
    });
    for (title, entries) in [
        (
            "****************  Non-zero Mass Matrix Elements ******************",
            &mass,
        ),
        (
            "*************  Non-zero Stiffness Matrix Elements ****************",
            &stiffness,
        ),
        (
            "*************  Non-zero Damping Matrix Elements ****************",
            &damping,
        ),
    ] {
        heading(&mut out, title);
        let _ = writeln!(
            out,
            "{}                                  ! Number of non-zero elements",
            entries.len()
        );
        for (i, j, v) in entries {
            let _ = writeln!(out, "{i} {j} {v:e}  ! [Row] [Col] Value");
        }
    }
    heading(
        &mut out,
        "*********  Linear Momentum Modal Integral, Pf, 3 x Nf  *********",
    );
    for (k, (_, m)) in coords.iter().enumerate() {
        let [x, y, z] = m.participation_translation_kg;
        let _ = writeln!(out, "{x:e} {y:e} {z:e}  ! Mode {k}, [x y z]");
    }
    heading(
        &mut out,
        "********  Angular Momentum Modal Integral, Hf, 3 x Nf  *********",
    );
    for (k, (_, m)) in coords.iter().enumerate() {
        let [x, y, z] = m.participation_rotation_kg_m;
        let _ = writeln!(out, "{x:e} {y:e} {z:e}  ! Mode {k}, [x y z]");
    }
    heading(
        &mut out,
        "**********  Linear Modal Integral, L, 3 x 3 x Nf  **************",
    );
    let _ = writeln!(
        out,
        "0                                  ! Number of non-zero elements"
    );
    heading(
        &mut out,
        "*********  Angular Modal Integral, N, 3 x 3 x Nf x Nf  *********",
    );
    let _ = writeln!(
        out,
        "0                                  ! Number of non-zero elements"
    );
    heading(&mut out, "[EOF]");
    Ok(out)
}
