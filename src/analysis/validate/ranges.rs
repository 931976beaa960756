//! The allowed range of every number of a request: one table that the validator checks and
//! the OpenAPI document states (`service::openapi` writes each into its schema), so the
//! schema is the contract. Each bound's reason is beside it; the physical and numerical
//! limits that involve several fields are in `physics`.

use std::f64::consts::PI;

/// Largest Taylor order offered (the double-double basis stays reliable on thin arcs).
pub const MAX_ORDER: usize = 10;

/// Largest spin rate accepted [rad/s] (about 95,000 rpm).
pub const MAX_SPIN_RAD_S: f64 = 1e4;

/// Most engine orders and the largest one.
pub const MAX_ENGINE_ORDERS: usize = 20;
/// The largest engine order.
pub const MAX_ENGINE_ORDER: u32 = 100;
/// Mode-shape mesh resolution: stations along the boom, points across the section, spins.
pub const MAX_STATIONS: usize = 1001;
/// Points across the section of a mode-shape mesh.
pub const MAX_SECTION_POINTS: usize = 201;
/// Spin rates of the mode shapes in one request.
pub const MAX_SHAPE_SPINS: usize = 50;
/// A spin axis shorter than this cannot be normalized reliably.
pub const MIN_AXIS_NORM: f64 = 1e-6;
/// Lowest expansion order that resolves open-section (open arc) torsion: on the paper's arc the
/// first torsion frequency is +0.10 % off the converged N = 10 at N = 5, +10.7 % at N = 4 and
/// missing below 21 Hz at N <= 3 (`cargo run --release --example convergence`,
/// docs/validation.md, "Open-section torsion against the expansion order"). Lower orders are
/// accepted with `torsion_resolved: false` and a note in the result, not refused.
pub const MIN_OPEN_SECTION_TORSION_ORDER: usize = 5;
/// Largest component of the spin axis along the boom (y), relative to the axis' length, for
/// an axis normal to the boom (a radial boom: the base radius along the boom, the analytic
/// tension `T(y)` of the radial load, the undeformed boom an equilibrium). `1e-9` admits an
/// axis computed in floating point (a rotation's round-off is about 1e-16) and refuses any
/// tilt a user means (1e-9 rad is far below any mounting tolerance). An axis along the boom
/// is the other allowed case ([`MAX_TRANSVERSE_AXIS_COMPONENT`]); anything between is oblique
/// and refused (docs/theory.md section 1).
pub const MAX_AXIAL_AXIS_COMPONENT: f64 = 1e-9;
/// Largest component of the spin axis normal to the boom, `|(n_x, n_z)| / |n|`, for an axis
/// along the boom (an axial boom, its root on the axis: docs/theory.md section 4.8). The
/// same round-off argument as [`MAX_AXIAL_AXIS_COMPONENT`].
pub const MAX_TRANSVERSE_AXIS_COMPONENT: f64 = 1e-9;

/// An interval of allowed values with its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldRange {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// The lower bound itself is not allowed.
    pub lo_open: bool,
    /// The upper bound itself is not allowed.
    pub hi_open: bool,
    /// The unit, as written after the range (`m`, `Pa`, ``).
    pub unit: &'static str,
}

const fn closed(lo: f64, hi: f64, unit: &'static str) -> FieldRange {
    FieldRange {
        lo,
        hi,
        lo_open: false,
        hi_open: false,
        unit,
    }
}

impl FieldRange {
    /// Is `v` allowed (finite and inside)?
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.lo_open {
                v > self.lo
            } else {
                v >= self.lo
            })
            && (if self.hi_open {
                v < self.hi
            } else {
                v <= self.hi
            })
    }

    /// `(0, 1000) m`, `[0.0001, 0.4999]`.
    pub fn describe(&self) -> String {
        let (l, r) = (
            if self.lo_open { "(" } else { "[" },
            if self.hi_open { ")" } else { "]" },
        );
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{l}{:?}, {:?}{r}{unit}", self.lo, self.hi)
    }
}

/// Boom length [m]: a boom is at least a millimetre and at most a kilometre; its slenderness
/// is checked against the section in `physics`.
pub const BOOM_LENGTH: FieldRange = closed(1e-3, 1e3, "m");
/// Arc angle [rad]: below 1 mrad the tape is a wire (the expansion basis is then checked
/// too); a full circle is a `closed_tube`.
pub const ARC_ANGLE: FieldRange = FieldRange {
    lo: 1e-3,
    hi: 2.0 * PI,
    lo_open: false,
    hi_open: true,
    unit: "rad (an open arc; use closed_tube for a full circle)",
};
/// Mid-surface radius of an arc or tube [m].
pub const WALL_RADIUS: FieldRange = closed(1e-4, 10.0, "m");
/// Wall thickness [m] (its ratio to the radius is checked in `physics`).
pub const WALL_THICKNESS: FieldRange = closed(1e-7, 1.0, "m");
/// Side of a solid rectangle [m].
pub const RECTANGLE_SIDE: FieldRange = closed(1e-5, 10.0, "m");
/// Turn of the section about the boom axis [rad].
pub const SECTION_ROTATION: FieldRange = closed(-2.0 * PI, 2.0 * PI, "rad");
/// Young's modulus [Pa]: from soft polymers (1 MPa) to diamond (1.2e12 Pa), with margin.
pub const YOUNGS_MODULUS: FieldRange = closed(1e5, 1e13, "Pa");
/// Poisson's ratio: above 0.4999 the volumetric stiffness overwhelms the model's round-off
/// (0.4999999999 made the factorization fail, 0.49999 still solves; measured with TE 6 on
/// 10 B4, docs/reliability.md); below -0.999 the shear modulus diverges.
pub const POISSON_RATIO: FieldRange = closed(-0.999, 0.4999, "");
/// Density [kg/m^3]: from aerogels (1) to beyond osmium (22,600), with margin.
pub const DENSITY: FieldRange = closed(1.0, 1e5, "kg/m^3");
/// Base radius [m].
pub const BASE_RADIUS: FieldRange = closed(0.0, 1e4, "m");
/// Base radius ratio `r0 / L`.
pub const BASE_RADIUS_RATIO: FieldRange = closed(0.0, 1e3, "");
/// A component of the spin axis (it is normalized).
pub const AXIS_COMPONENT: FieldRange = closed(-1e6, 1e6, "");
/// A spin rate [rad/s].
pub const SPIN: FieldRange = closed(0.0, MAX_SPIN_RAD_S, "rad/s");
/// Tip mass [kg] (its ratio to the boom is checked in `physics`).
pub const TIP_MASS: FieldRange = FieldRange {
    lo: 0.0,
    hi: 1e6,
    lo_open: true,
    hi_open: false,
    unit: "kg",
};
/// Tip mass as a ratio of the boom mass: at most 10,000 (beyond, the boom is a massless
/// spring under a point mass; its own modes are lost to round-off).
pub const TIP_MASS_RATIO: FieldRange = FieldRange {
    lo: 0.0,
    hi: 1e4,
    lo_open: true,
    hi_open: false,
    unit: "",
};
/// An edge of the tip cuboid [m].
pub const TIP_EDGE: FieldRange = closed(1e-4, 100.0, "m");
/// A component of the tip body's offset [m].
pub const TIP_OFFSET: FieldRange = closed(-100.0, 100.0, "m");

/// Hub mass [kg]: positive; up to a million tonnes (a hub of 1e9 kg is the infinite hub of
/// the prescribed spin to 1e-6, `tests/validation_satellite.rs`).
pub const HUB_MASS: FieldRange = FieldRange {
    lo: 0.0,
    hi: 1e9,
    lo_open: true,
    hi_open: false,
    unit: "kg",
};
/// A component of the hub's inertia tensor [kg m^2] (checked as a whole in
/// `validate::satellite`).
pub const HUB_INERTIA: FieldRange = closed(-1e12, 1e12, "kg m^2");
/// A position on the satellite (hub centre of mass, boom root) [m].
pub const SATELLITE_POSITION: FieldRange = closed(-1e3, 1e3, "m");
/// Radius of a boom pattern's roots [m].
pub const BOOM_RADIUS: FieldRange = closed(0.0, 1e3, "m");
/// Modal damping ratio of the booms: 0 (none) to critical.
pub const MODAL_DAMPING: FieldRange = closed(0.0, 1.0, "");
/// Rayleigh mass coefficient [1/s].
pub const RAYLEIGH_MASS: FieldRange = closed(0.0, 1e3, "1/s");
/// Rayleigh stiffness coefficient [s].
pub const RAYLEIGH_STIFFNESS: FieldRange = closed(0.0, 1.0, "s");

/// Where each range appears in the OpenAPI document: `(schema, property, range)`; an array
/// property's range applies to its items.
pub const SCHEMA_RANGES: &[(&str, &str, FieldRange)] = &[
    ("BoomInput", "length_m", BOOM_LENGTH),
    ("SectionInput::open_arc", "angle_rad", ARC_ANGLE),
    ("SectionInput::open_arc", "radius_m", WALL_RADIUS),
    ("SectionInput::open_arc", "thickness_m", WALL_THICKNESS),
    ("SectionInput::open_arc", "rotation_rad", SECTION_ROTATION),
    ("SectionInput::closed_tube", "radius_m", WALL_RADIUS),
    ("SectionInput::closed_tube", "thickness_m", WALL_THICKNESS),
    (
        "SectionInput::closed_tube",
        "rotation_rad",
        SECTION_ROTATION,
    ),
    ("SectionInput::rectangle", "width_m", RECTANGLE_SIDE),
    ("SectionInput::rectangle", "height_m", RECTANGLE_SIDE),
    ("SectionInput::rectangle", "rotation_rad", SECTION_ROTATION),
    ("MaterialInput", "youngs_modulus_pa", YOUNGS_MODULUS),
    ("MaterialInput", "poisson_ratio", POISSON_RATIO),
    ("MaterialInput", "density_kg_m3", DENSITY),
    ("HubInput", "base_radius_m", BASE_RADIUS),
    ("HubInput", "base_radius_ratio", BASE_RADIUS_RATIO),
    ("HubInput", "spin_axis", AXIS_COMPONENT),
    ("SpinInput", "from_rad_s", SPIN),
    ("SpinInput", "to_rad_s", SPIN),
    ("SpinInput", "values_rad_s", SPIN),
    ("TipLoadInput", "mass_kg", TIP_MASS),
    ("TipLoadInput", "mass_ratio", TIP_MASS_RATIO),
    ("TipLoadInput", "offset_m", TIP_OFFSET),
    ("TipSizeInput", "along_y_m", TIP_EDGE),
    ("TipSizeInput", "along_x_m", TIP_EDGE),
    ("TipSizeInput", "along_z_m", TIP_EDGE),
    ("ModeShapeOutput", "spins_rad_s", SPIN),
    ("HubBodyInput", "mass_kg", HUB_MASS),
    ("HubBodyInput", "centre_of_mass_m", SATELLITE_POSITION),
    ("SatelliteInput", "spin_axis", AXIS_COMPONENT),
    ("SatelliteBoomInput", "root_m", SATELLITE_POSITION),
    ("SatelliteBoomInput", "direction", AXIS_COMPONENT),
    ("BoomPatternInput", "radius_m", BOOM_RADIUS),
    ("BoomPatternInput", "first_direction", AXIS_COMPONENT),
    ("DampingInput", "modal_ratio", MODAL_DAMPING),
    ("DampingInput", "rayleigh_mass_per_s", RAYLEIGH_MASS),
    ("DampingInput", "rayleigh_stiffness_s", RAYLEIGH_STIFFNESS),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_describe_their_bounds_and_refuse_non_finite_values() {
        assert_eq!(BOOM_LENGTH.describe(), "[0.001, 1000.0] m");
        assert!(BOOM_LENGTH.contains(1.2) && !BOOM_LENGTH.contains(f64::NAN));
        assert!(!TIP_MASS.contains(0.0) && TIP_MASS.contains(1e6));
        assert!(ARC_ANGLE.contains(1e-3) && !ARC_ANGLE.contains(2.0 * PI));
        // Shortest round-trip spelling, no 309-digit numbers.
        assert_eq!(format!("{:?}", 1e308), "1e308");
    }
}
