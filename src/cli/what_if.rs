//! The overrides of `boomcuf preset` (`--tip-mass-ratio`, `--spin`, `--booms`, ...) and the
//! parsers of their values.

use boomcuf::analysis;
use boomcuf::analysis::request::{SpinInput, TipLoadInput, TipSizeInput};

/// Overrides of a preset, for quick what-if studies.
#[derive(clap::Args)]
pub(super) struct WhatIf {
    /// Tip load mass as a ratio of the boom mass (`omega = m_t / m_B`); 0 removes the load
    /// (also when `--tip-size` is given).
    #[arg(long, value_name = "R")]
    tip_mass_ratio: Option<f64>,
    /// Tip load cuboid edges [m]: along the boom (y), out of plane (x), in plane (z); without
    /// `--tip-mass-ratio` on a preset without a tip load it adds one of ratio 1.
    #[arg(long, value_name = "L,W,H", value_parser = parse_triple)]
    tip_size: Option<[f64; 3]>,
    /// Base radius as a ratio of the boom length (`delta = r0 / L`).
    #[arg(long, value_name = "D")]
    base_radius_ratio: Option<f64>,
    /// Spin rates [rad/s]: `FROM:TO:STEPS` (STEPS points, both ends included) or a list `a,b,c`.
    #[arg(long, value_name = "FROM:TO:STEPS|LIST", value_parser = parse_spin)]
    spin: Option<SpinInput>,
    /// Satellite presets: the hub's mass [kg].
    #[arg(long, value_name = "KG")]
    hub_mass_kg: Option<f64>,
    /// Satellite presets: the hub's inertia about its centre of mass [kg m^2], principal
    /// moments along the satellite axes `Ixx,Iyy,Izz`.
    #[arg(long, value_name = "IXX,IYY,IZZ", value_parser = parse_inertia)]
    hub_inertia_kg_m2: Option<[f64; 3]>,
    /// Satellite presets: the number of equal booms (at equal angles about the spin axis).
    #[arg(long, value_name = "N")]
    booms: Option<usize>,
    /// Satellite presets: `free` (the hub's rigid DOFs join the model) or `prescribed`.
    #[arg(long, value_name = "MODEL", value_parser = parse_spin_model)]
    spin_model: Option<analysis::request::SpinModelInput>,
    /// Satellite presets: add a boom of this length [m] along the spin axis (an axial boom:
    /// the request's boom and tip load, its root on the axis at the hub's face; the pattern
    /// is written out as `booms`; docs/theory.md section 4.8).
    #[arg(long, value_name = "M")]
    axial_boom_length_m: Option<f64>,
}

fn parse_inertia(s: &str) -> Result<[f64; 3], String> {
    let v = parse_list(s)?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("`{s}`: expected three numbers IXX,IYY,IZZ"))
}

fn parse_spin_model(s: &str) -> Result<analysis::request::SpinModelInput, String> {
    match s {
        "free" => Ok(analysis::request::SpinModelInput::Free),
        "prescribed" => Ok(analysis::request::SpinModelInput::Prescribed),
        _ => Err(format!("`{s}`: expected `free` or `prescribed`")),
    }
}

fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    let v = parse_list(s)?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("`{s}`: expected three numbers L,W,H"))
}

fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .map_err(|e| format!("`{t}` is not a number: {e}"))
        })
        .collect()
}

fn parse_spin(s: &str) -> Result<SpinInput, String> {
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [from, to, steps] => {
            let num = |t: &str| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|e| format!("`{t}` is not a number: {e}"))
            };
            Ok(SpinInput {
                from_rad_s: Some(num(from)?),
                to_rad_s: Some(num(to)?),
                steps: Some(
                    steps
                        .trim()
                        .parse::<usize>()
                        .map_err(|e| format!("`{steps}` is not a point count: {e}"))?,
                ),
                values_rad_s: None,
            })
        }
        [list] => Ok(SpinInput {
            values_rad_s: Some(parse_list(list)?),
            ..SpinInput::default()
        }),
        _ => Err(format!(
            "`{s}`: expected FROM:TO:STEPS or a comma-separated list"
        )),
    }
}

impl WhatIf {
    /// The overrides on a preset. `--tip-mass-ratio 0` removes the tip load whatever
    /// `--tip-size` says (a sweep over the ratio starts at the bare boom, never at a silent
    /// ratio of 1); `--tip-size` alone sizes the preset's tip load, or adds one of ratio 1.
    pub(super) fn apply(&self, request: &mut analysis::AnalysisRequest) -> Result<(), String> {
        if let Some([l, w, h]) = self.tip_size {
            let tip = request.tip_load.get_or_insert_with(TipLoadInput::default);
            tip.size = TipSizeInput {
                along_y_m: l,
                along_x_m: w,
                along_z_m: h,
            };
        }
        if let Some(ratio) = self.tip_mass_ratio {
            if ratio == 0.0 {
                request.tip_load = None;
            } else {
                let tip = request.tip_load.get_or_insert_with(TipLoadInput::default);
                tip.mass_kg = None;
                tip.mass_ratio = Some(ratio);
            }
        }
        if let Some(delta) = self.base_radius_ratio {
            request.hub.base_radius_m = None;
            request.hub.base_radius_ratio = Some(delta);
        }
        if let Some(spin) = &self.spin {
            request.spin = spin.clone();
        }
        let satellite_asked = self.hub_mass_kg.is_some()
            || self.hub_inertia_kg_m2.is_some()
            || self.booms.is_some()
            || self.spin_model.is_some()
            || self.axial_boom_length_m.is_some();
        if !satellite_asked {
            return Ok(());
        }
        let Some(sat) = request.satellite.as_mut() else {
            return Err(
                "--hub-mass-kg, --hub-inertia-kg-m2, --booms, --spin-model and \
                        --axial-boom-length-m need a preset with a satellite (cubesat)"
                    .to_string(),
            );
        };
        if let Some(m) = self.hub_mass_kg {
            sat.hub.mass_kg = m;
        }
        if let Some([a, b, c]) = self.hub_inertia_kg_m2 {
            sat.hub.inertia_kg_m2 = [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
        }
        if let Some(model) = self.spin_model {
            sat.spin = model;
        }
        if let Some(n) = self.booms {
            let Some(pattern) = sat.boom_pattern.as_mut() else {
                return Err("--booms needs a preset whose booms are a pattern".to_string());
            };
            pattern.count = n;
        }
        if let Some(l) = self.axial_boom_length_m {
            analysis::axial::add_axial_boom(request, l)?;
        }
        Ok(())
    }
}
