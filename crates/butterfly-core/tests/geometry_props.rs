//! Property tests of the plate geometry over random points and outlines.

use butterfly_core::geometry::wrap_angle;
use butterfly_core::Plate;
use proptest::prelude::*;
use std::f64::consts::PI;

fn outlines() -> Vec<Plate> {
    vec![Plate::robot(), Plate::measured(), Plate::ellipse(0.13, 0.09).unwrap(), Plate::circle(0.1).unwrap()]
}

/// Squared distance from `(x, y)` to the outline point at `phi`.
fn dist2(o: &Plate, x: f64, y: f64, phi: f64) -> f64 {
    let p = o.frame(phi).point;
    (x - p[0]).powi(2) + (y - p[1]).powi(2)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn closest_point_is_the_minimiser_over_a_dense_scan(which in 0usize..4, angle in -PI..PI, dist in 0.002f64..0.3) {
        let o = &outlines()[which];
        let r = o.radius(angle).r + dist;
        let (x, y) = (r * angle.sin(), r * angle.cos());
        let cp = o.closest_point_global(x, y);
        let best = dist2(o, x, y, cp.phi);
        for i in 0..20_000 {
            let phi = 2.0 * PI * i as f64 / 20_000.0;
            prop_assert!(best <= dist2(o, x, y, phi) + 1e-15, "sample {phi} is closer than {}", cp.phi);
        }
        prop_assert!((cp.distance.powi(2) - best).abs() < 1e-14);
    }

    #[test]
    fn near_search_from_a_nearby_hint_agrees_with_the_global_search(which in 0usize..4, angle in -PI..PI, gap in -0.005f64..0.03, off in -0.05f64..0.05) {
        let o = &outlines()[which];
        let f = o.frame(angle);
        let (x, y) = (f.point[0] + (0.0108 + gap) * f.normal[0], f.point[1] + (0.0108 + gap) * f.normal[1]);
        let near = o.closest_point_near(x, y, angle + off);
        let global = o.closest_point_global(x, y);
        prop_assert!(wrap_angle(near.phi - global.phi).abs() < 1e-12);
        prop_assert!((near.distance - global.distance).abs() < 1e-15);
    }

    #[test]
    fn contact_angle_inverts_center_of_ball(which in 0usize..4, phi in -PI..PI, radius in 0.0f64..0.03) {
        let o = &outlines()[which];
        prop_assume!(o.check_ball_fits(radius).is_ok());
        let (_, varphi) = o.center_of_ball(phi, radius);
        let back = o.contact_angle(varphi, radius);
        prop_assert!((back - phi).abs() < 1e-13, "phi {phi} -> varphi {varphi} -> {back}");
    }
}
