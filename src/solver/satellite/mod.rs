//! The satellite: a rigid hub of finite mass and inertia, free in its six rigid degrees of
//! freedom, carrying one or more booms, linearized about steady spin in the frame spinning
//! with it (docs/satellite.md).
//!
//! In data-flow order: [`hub`] (mass properties, the rigid satellite's matrices about its
//! centre of mass) -> [`coupling`] (each boom's root tied rigidly to the hub: six coupling
//! columns per matrix, once per distinct boom) -> [`assembly`] (the component models of the
//! booms and the hub in one gyroscopic system; centre of mass held, spin angle eliminated)
//! -> [`rigid_roots`] (which roots are the rigid satellite's, symmetry families, whirl, the
//! undamped and energy-sink stability verdicts) -> [`classes`] (a coupled mode's class on
//! the boom that moves most, in the clamped boom's names) -> [`reactions`] (what a coupled
//! mode asks of each boom's root and of the hub). [`cyclic`]: equal booms in a
//! rotationally symmetric pattern solved family by family instead of as one dense problem.
//! [`modal_model`]: the satellite as hybrid-coordinate modal data for attitude simulators.
//!
//! Invariant: depends on `spinning`, `qep`, `post` (the classifier) and `linalg`; the booms' clamped systems and
//! reduced bases are built by the caller exactly as for a prescribed spin.

pub(crate) mod assembly;
pub(crate) mod build;
pub(crate) mod classes;
pub(crate) mod coupling;
pub(crate) mod cyclic;
pub(crate) mod cyclic_solve;
pub(crate) mod hub;
pub(crate) mod modal_model;
pub(crate) mod reactions;
pub(crate) mod rigid_roots;

pub use assembly::{
    BoomMount, Component, Layout, Routh, SatelliteError, SatelliteMode, SatelliteModes,
    SatelliteSystem, SpinModel, PRINCIPAL_AXIS_TOLERANCE, RADIAL_TOLERANCE,
};
pub use build::{
    build_satellite, build_satellite_with_coarser, BoomKind, CoarserSatellite, ComponentBasis,
    Satellite, ShapeBasis,
};
pub use classes::{boom_class, BoomClass};
pub use coupling::{
    affine_load, boom_properties, boom_properties_of_spec, root_mass, BoomCoupling,
};
pub use cyclic::{is_rotational_pattern, CyclicSymmetry, CYCLIC_TOLERANCE};
pub use hub::{root_map, MassProperties, RigidMatrices};
pub use modal_model::{component_modes, modal_model, BoomModes, HybridMatrices, ModalModel};
pub use reactions::{boom_root_reactions, CoupledModeLoads};
pub use rigid_roots::{
    damping_matrix, first_order_real_part, general_roots, identify, inertial_frequency,
    lowest_with_rigid_roots, stability, symmetry_family, whirl, Damping, RigidRoots, Stability,
    Whirl,
};
