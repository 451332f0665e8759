//! parry2d-f64 is the oracle of the simulator's hand-written separating-axis
//! geometry: on random oriented rectangles (generic, touching, corner-touching,
//! rotated, just apart and just overlapping) `penetration_depth` equals the
//! depth of parry's contact query, and `regions_interfere` gives parry's answer
//! to "deeper than `INTERFERENCE_EPSILON`".

use parry2d_f64::math::{Pose, Rotation, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::Cuboid;
use proptest::prelude::*;
use weldpath::domain::geometry::{INTERFERENCE_EPSILON, Region, Vec2, penetration_depth, regions_interfere};

/// A region as a parry cuboid and its pose (the rotation taken from the unit
/// axis itself, not through an angle, so nothing is rounded on the way).
fn parry(r: &Region) -> (Pose, Cuboid) {
    let pose =
        Pose::from_parts(Vector::new(r.center.x, r.center.y), Rotation::from_cos_sin_unchecked(r.axis.x, r.axis.y));
    (pose, Cuboid::new(Vector::new(r.half_along, r.half_across)))
}

/// parry's penetration depth: minus the signed distance of its contact, or
/// −∞ when the rectangles are apart (no contact at prediction 0).
fn parry_depth(a: &Region, b: &Region) -> f64 {
    let ((pa, sa), (pb, sb)) = (parry(a), parry(b));
    match query::contact(&pa, &sa, &pb, &sb, 0.0).expect("cuboids are supported") {
        Some(contact) => -contact.dist,
        None => f64::NEG_INFINITY,
    }
}

/// parry's intersection test (touching counts as intersecting).
fn parry_intersects(a: &Region, b: &Region) -> bool {
    let ((pa, sa), (pb, sb)) = (parry(a), parry(b));
    query::intersection_test(&pa, &sa, &pb, &sb).expect("cuboids are supported").intersecting
}

/// Rounding allowed between the two computations, relative to the layout's scale.
fn tolerance(a: &Region, b: &Region) -> f64 {
    let scale = [a.center.x, a.center.y, b.center.x, b.center.y, a.half_along, b.half_along]
        .iter()
        .fold(1.0f64, |m, v| m.max(v.abs()));
    1e-12 * scale
}

/// Checks one pair against parry and returns the SAT depth.
fn agree(a: &Region, b: &Region) -> Result<f64, TestCaseError> {
    let depth = penetration_depth(a, b);
    let oracle = parry_depth(a, b);
    let tol = tolerance(a, b);
    if depth > tol {
        // Overlapping: parry's contact depth is the same minimum translation.
        prop_assert!((oracle - depth).abs() <= tol, "SAT {depth} against parry {oracle}");
    } else if depth < -tol {
        // Apart: parry finds no contact (or one at a positive distance).
        prop_assert!(oracle <= tol, "SAT {depth} (apart) against parry {oracle}");
        prop_assert!(!parry_intersects(a, b), "SAT {depth} (apart) but parry intersects");
    } else {
        // Touching: parry sees the contact at distance ~0.
        prop_assert!(oracle.abs() <= tol || oracle == f64::NEG_INFINITY, "touching: parry {oracle}");
    }
    // The interference decision, away from the threshold's own rounding band.
    if (depth - INTERFERENCE_EPSILON).abs() > tol {
        prop_assert_eq!(regions_interfere(a, b), oracle > INTERFERENCE_EPSILON, "SAT {} parry {}", depth, oracle);
    }
    Ok(depth)
}

/// A unit axis: quarter turns, the diagonals and arbitrary angles.
fn axis() -> impl Strategy<Value = Vec2> {
    prop_oneof![
        prop::sample::select(vec![0.0, 90.0, 180.0, 270.0, 45.0, 135.0, -45.0])
            .prop_map(|d| Vec2::UNIT_X.rotated_deg(d)),
        (-180.0f64..180.0).prop_map(|d| Vec2::UNIT_X.rotated_deg(d)),
    ]
}

fn region() -> impl Strategy<Value = Region> {
    ((-3000.0f64..3000.0, -3000.0f64..3000.0), axis(), 0.5f64..900.0, 0.5f64..900.0)
        .prop_map(|((x, y), axis, along, across)| Region::stationary(Vec2::new(x, y), axis, along, across))
}

/// `b` moved so that its corner furthest towards `a` (along `a`'s face
/// normal, side `side` of four) lies at the point `slide` (a fraction of the
/// half face) along that face, `gap` off it (negative: an overlap).
fn placed(a: &Region, b: &Region, side: usize, gap: f64, slide: f64) -> Region {
    let normals = [a.axis, a.axis.perp(), a.axis.scale(-1.0), a.axis.perp().scale(-1.0)];
    let n = normals[side % 4];
    let (own, along_face) =
        if side.is_multiple_of(2) { (a.half_along, a.half_across) } else { (a.half_across, a.half_along) };
    let on_face = a.center.plus(n.scale(own)).plus(n.perp().scale(slide * along_face));
    // b's support point along −n, relative to its centre.
    let (u, v) = (b.axis, b.axis.perp());
    let corner = u.scale(-b.half_along * u.dot(n).signum()).plus(v.scale(-b.half_across * v.dot(n).signum()));
    Region { center: on_face.minus(corner).plus(n.scale(gap)), ..*b }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_rectangles_agree_with_parry(a in region(), b in region()) {
        agree(&a, &b)?;
        agree(&b, &a)?;
    }

    #[test]
    fn near_rectangles_agree_with_parry(a in region(), b in region(), dx in -1.0f64..1.0, dy in -1.0f64..1.0) {
        // b's centre within reach of a, so most pairs overlap.
        let b = Region { center: a.center.plus(Vec2::new(dx * a.half_along, dy * a.half_along)), ..b };
        agree(&a, &b)?;
    }

    #[test]
    fn touching_rectangles_do_not_interfere(a in region(), b in region(), side in 0usize..4, slide in -0.9f64..0.9) {
        // Face to face when b is aligned with a, b's corner on a's face when rotated.
        let b = placed(&a, &b, side, 0.0, slide);
        let depth = agree(&a, &b)?;
        prop_assert!(depth.abs() <= tolerance(&a, &b), "touching: SAT depth {depth}");
        prop_assert!(!regions_interfere(&a, &b));
        // Rounded to within `tolerance`, parry finds them touching or just apart.
        prop_assert!(parry_depth(&a, &b) <= tolerance(&a, &b));
    }

    #[test]
    fn just_apart_and_just_overlapping_rectangles_agree_with_parry(
        a in region(),
        b in region(),
        side in 0usize..4,
        slide in -0.9f64..0.9,
        gap in prop::sample::select(vec![-1e-3, -1e-5, 1e-5, 1e-3, 0.5]),
    ) {
        let b = placed(&a, &b, side, gap, slide);
        let depth = agree(&a, &b)?;
        if gap < 0.0 {
            // An overlap on a's normal; b's own normals may separate it less.
            prop_assert!(depth <= -gap + tolerance(&a, &b), "overlap {gap}: depth {depth}");
        } else {
            prop_assert!(depth < 0.0 && !regions_interfere(&a, &b), "gap {gap}: depth {depth}");
        }
    }
}

#[test]
fn rotated_corner_cases_agree_with_parry() {
    let a = Region::stationary(Vec2::new(0.0, 0.0), Vec2::UNIT_X, 1.0, 1.0);
    let diagonal = Vec2::new(1.0, 1.0).scale(1.0 / 2f64.sqrt());
    // A 45° square whose corner reaches into a: depth 1 − (2 − √2).
    let b = Region::stationary(Vec2::new(2.0, 0.0), diagonal, 1.0, 1.0);
    assert!((parry_depth(&a, &b) - (2f64.sqrt() - 1.0)).abs() < 1e-12);
    assert!(agree(&a, &b).is_ok());
    // Moved out until its corner just touches a's face.
    let c = Region::stationary(Vec2::new(1.0 + 2f64.sqrt(), 0.0), diagonal, 1.0, 1.0);
    assert!(agree(&a, &c).is_ok());
    assert!(!regions_interfere(&a, &c));
    assert!(parry_intersects(&a, &c));
}
