//! An axial boom added to a satellite request (`boomcuf preset cubesat
//! --axial-boom-length-m L`): a boom along the spin axis, its root on the axis (a magnetometer
//! boom, docs/theory.md section 4.8, docs/satellite.md section 11). No I/O.

use super::request::{AnalysisRequest, SatelliteBoomInput};
use super::satellite::{booms, spin_axis};

/// Adds to `req`'s satellite a boom of `length_m` along the spin axis (the request's boom
/// section, material and tip load), its root on the axis through the hub's centre of mass as
/// far from it as the radial booms' roots are from the axis (the cubesat's hub face). A
/// `boom_pattern` is written out as the equivalent `booms` list first (a mixed set is no
/// pattern). An error, for the command line to print, when there is no satellite, no radial
/// boom or the length is not positive; the result is validated like any request.
pub fn add_axial_boom(req: &mut AnalysisRequest, length_m: f64) -> Result<(), String> {
    if !(length_m.is_finite() && length_m > 0.0) {
        return Err(format!(
            "--axial-boom-length-m {length_m}: must be a positive length [m]"
        ));
    }
    let Some(sat) = req.satellite.as_ref() else {
        return Err("--axial-boom-length-m needs a preset with a satellite (cubesat)".to_string());
    };
    let n = spin_axis(sat);
    let mounted = booms(req, sat);
    let centre = nalgebra::Vector3::from(sat.hub.centre_of_mass_m);
    let reach = mounted
        .iter()
        .map(|b| {
            let r = b.mount.root_m - centre;
            (r - n * n.dot(&r)).norm()
        })
        .fold(0.0f64, f64::max);
    if mounted.is_empty() || reach == 0.0 {
        return Err("--axial-boom-length-m needs radial booms to place the hub's face".to_string());
    }
    let mut list: Vec<SatelliteBoomInput> = match &sat.booms {
        Some(list) => list.clone(),
        None => mounted
            .iter()
            .map(|b| SatelliteBoomInput {
                root_m: b.mount.root_m.into(),
                direction: b.mount.frame.column(1).into_owned().into(),
                boom: None,
                material: None,
                tip_load: None,
                expansion: None,
                elements: None,
            })
            .collect(),
    };
    let mut boom = req.boom.clone();
    boom.length_m = length_m;
    list.push(SatelliteBoomInput {
        root_m: (centre + n * reach).into(),
        direction: n.into(),
        boom: Some(boom),
        material: None,
        tip_load: None,
        expansion: None,
        elements: None,
    });
    if let Some(sat) = req.satellite.as_mut() {
        sat.boom_pattern = None;
        sat.booms = Some(list);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{cubesat_preset, paper_preset, validate, Limits};

    #[test]
    fn the_cubesat_with_an_axial_boom_is_a_valid_mixed_satellite() {
        let mut r = cubesat_preset();
        add_axial_boom(&mut r, 1.0).expect("added");
        let sat = r.satellite.as_ref().expect("satellite");
        let list = sat.booms.as_ref().expect("booms written out");
        assert_eq!(list.len(), 3);
        assert!(sat.boom_pattern.is_none());
        assert_eq!(list[2].direction, sat.spin_axis);
        assert_eq!(list[2].boom.as_ref().map(|b| b.length_m), Some(1.0));
        validate(&r, &Limits::default()).expect("valid");
        assert!(add_axial_boom(&mut paper_preset(), 1.0).is_err());
        assert!(add_axial_boom(&mut cubesat_preset(), -1.0).is_err());
    }
}
