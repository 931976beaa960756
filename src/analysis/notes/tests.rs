use super::*;

/// The note's torsional stiffness is the body's own net rotational stiffness about the
/// boom axis (centrifugal stiffening plus softening, `TipBody`), for any axis normal to
/// the boom: with the spin axis along z the edge along z is the one along the axis.
#[test]
fn tip_torsion_follows_the_spin_axis() {
    let (m, ly, lx, lz) = (0.2, 0.02, 0.01, 0.1);
    let body = TipBody::cuboid(m, [ly, lx, lz], [0.0; 3]);
    for (axis, w, h) in [
        (Vector3::x(), lx, lz),
        (Vector3::z(), lz, lx),
        (Vector3::new(0.6, 0.0, 0.8), f64::NAN, f64::NAN),
    ] {
        let t = tip_torsion(&body, &axis);
        let net = body.rotational_stiffening_per_omega2(&axis, 1.5)[(4, 4)]
            + body.softening_per_omega2(&axis)[(4, 4)];
        assert!(
            (t.per_omega2 - net).abs() < 1e-15,
            "{axis:?}: {t:?} vs {net}"
        );
        if w.is_finite() {
            assert!((t.along_axis_m - w).abs() < 1e-12 && (t.across_axis_m - h).abs() < 1e-12);
            assert!((t.per_omega2 - m * (h * h - w * w) / 12.0).abs() < 1e-15);
        }
    }
    // Along the boom (an axial boom) the twist turns the body about the spin axis: no
    // stiffness of its own, whatever the box's shape or offset.
    let offset = TipBody::cuboid(m, [ly, lx, lz], [0.003, 0.0, -0.002]);
    for body in [body, offset] {
        for axis in [Vector3::y(), -Vector3::y()] {
            let t = tip_torsion(&body, &axis);
            assert!(t.axial && t.per_omega2.abs() < 1e-16, "{axis:?}: {t:?}");
            assert!((t.along_axis_m - ly).abs() < 1e-12, "{t:?}");
        }
    }
}
