//! What a coupled mode looks like on the booms: the clamped boom's class names
//! (`bending-z`, `torsion`, ...) for the boom that moves most, read with the component's
//! reduced-basis classifier, and how the modal kinetic energy is spread over the booms.
//!
//! A coupled mode `y` holds each boom's coordinates in the boom's own reduced basis
//! (`SatelliteSystem::blocks`); the component's classifier gives the class energies of
//! `V y_b` exactly as the clamped sweep classifies its own modes. Equal booms in a symmetry
//! family move alike, so the boom with the largest share names the mode.

use super::assembly::{Component, SatelliteSystem};
use crate::solver::linalg::congruence::complex_form;
use crate::solver::post::classify::ModeClass;
use crate::solver::post::reduced_classifier::ReducedClassifier;
use faer::c64;

/// The class of a coupled mode on its most-moving boom.
#[derive(Clone, Debug, PartialEq)]
pub struct BoomClass {
    /// 0-based index of the boom with the largest elastic kinetic energy.
    pub boom: usize,
    /// Its class (shares, dominant motion, nodes).
    pub class: ModeClass,
    /// That boom's share of the elastic energy of all booms (1 for a single boom; `1/N` when
    /// `N` equal booms move alike).
    pub boom_share: f64,
}

/// The class of `y` on its most-moving boom; `None` without a classifier (full-order
/// components), with no elastic motion, or for a vector of another length.
pub fn boom_class(
    sys: &SatelliteSystem,
    components: &[Component],
    classifiers: &[Option<ReducedClassifier>],
    y: &[c64],
) -> Option<BoomClass> {
    if y.len() != sys.dim() {
        return None;
    }
    let energies: Vec<f64> = sys
        .blocks
        .iter()
        .map(|(c, range)| {
            components.get(*c).map_or(0.0, |comp| {
                complex_form(&y[range.clone()], comp.m.as_ref()).re
            })
        })
        .collect();
    let total: f64 = energies.iter().sum();
    let (boom, &most) = energies
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if !(total > 0.0 && most > 0.0) {
        return None;
    }
    let (c, range) = &sys.blocks[boom];
    let class = classifiers
        .get(*c)?
        .as_ref()?
        .classify_vector(&y[range.clone()])?;
    Some(BoomClass {
        boom,
        class,
        boom_share: most / total,
    })
}
