//! Plane geometry for the welding table: points, axis-aligned boxes and the
//! oriented interference rectangles the simulator tests against each other.
//!
//! All lengths are in millimetres. The functions here are small, pure and
//! allocation-free because the simulator calls them millions of times.

use serde::{Deserialize, Serialize};

/// Penetration depth (mm) above which two regions interfere. Touching, or an
/// overlap of at most this much, does not count.
pub const INTERFERENCE_EPSILON: f64 = 1e-6;

/// A point or a vector in table coordinates (mm).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "[f64; 2]", into = "[f64; 2]")]
pub struct Vec2 {
    /// The x coordinate (along the table's width).
    pub x: f64,
    /// The y coordinate (along the table's height).
    pub y: f64,
}

impl From<[f64; 2]> for Vec2 {
    fn from([x, y]: [f64; 2]) -> Self {
        Vec2 { x, y }
    }
}

impl From<Vec2> for [f64; 2] {
    fn from(v: Vec2) -> Self {
        [v.x, v.y]
    }
}

impl Vec2 {
    /// The unit vector along +x, every robot's initial heading.
    pub const UNIT_X: Vec2 = Vec2 { x: 1.0, y: 0.0 };

    /// Builds a vector from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }

    /// The sum `self + o`.
    #[inline]
    pub fn plus(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }

    /// The difference `self - o`.
    #[inline]
    pub fn minus(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }

    /// The vector scaled by `s`.
    #[inline]
    pub fn scale(self, s: f64) -> Vec2 {
        Vec2::new(self.x * s, self.y * s)
    }

    /// The dot product.
    #[inline]
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// The z component of the cross product, `self.x * o.y - self.y * o.x`.
    #[inline]
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    /// The Euclidean length. Table coordinates are far from overflow, so the
    /// plain square root is used rather than the slower, overflow-safe `hypot`.
    #[inline]
    pub fn length(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    /// The vector rotated by +90° (counter-clockwise).
    #[inline]
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }

    /// Both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// The point `self + (to - self) * t`.
    #[inline]
    pub fn lerp(self, to: Vec2, t: f64) -> Vec2 {
        Vec2::new(self.x + (to.x - self.x) * t, self.y + (to.y - self.y) * t)
    }

    /// The vector rotated counter-clockwise by `degrees`.
    pub fn rotated_deg(self, degrees: f64) -> Vec2 {
        let (s, c) = exact_sin_cos_deg(degrees);
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
}

/// Euclidean distance between two points.
#[inline]
pub fn distance(a: Vec2, b: Vec2) -> f64 {
    b.minus(a).length()
}

/// Sine and cosine of an angle in degrees, exact for multiples of 90° so that
/// a workpiece rotated by 90° keeps integral coordinates.
pub fn exact_sin_cos_deg(degrees: f64) -> (f64, f64) {
    let r = degrees.rem_euclid(360.0);
    if r == 0.0 {
        (0.0, 1.0)
    } else if r == 90.0 {
        (1.0, 0.0)
    } else if r == 180.0 {
        (0.0, -1.0)
    } else if r == 270.0 {
        (-1.0, 0.0)
    } else {
        r.to_radians().sin_cos()
    }
}

/// An axis-aligned rectangle, closed, from `min` to `max`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// The lower-left corner.
    pub min: Vec2,
    /// The upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// The point lies inside the closed box, allowing `tolerance` mm outside.
    pub fn contains(&self, p: Vec2, tolerance: f64) -> bool {
        p.x >= self.min.x - tolerance
            && p.x <= self.max.x + tolerance
            && p.y >= self.min.y - tolerance
            && p.y <= self.max.y + tolerance
    }

    /// The box grown by `margin` on every side.
    pub fn grown(&self, margin: f64) -> Aabb {
        Aabb {
            min: Vec2::new(self.min.x - margin, self.min.y - margin),
            max: Vec2::new(self.max.x + margin, self.max.y + margin),
        }
    }

    /// The two boxes share a region of positive area.
    pub fn overlaps_with_area(&self, o: &Aabb) -> bool {
        self.min.x < o.max.x && o.min.x < self.max.x && self.min.y < o.max.y && o.min.y < self.max.y
    }

    /// The two closed boxes share at least one point.
    pub fn touches(&self, o: &Aabb) -> bool {
        self.min.x <= o.max.x && o.min.x <= self.max.x && self.min.y <= o.max.y && o.min.y <= self.max.y
    }

    /// The two boxes are apart or only touch: rectangles inside them cannot
    /// have a positive penetration depth.
    #[inline]
    pub fn disjoint(&self, o: &Aabb) -> bool {
        self.max.x <= o.min.x || o.max.x <= self.min.x || self.max.y <= o.min.y || o.max.y <= self.min.y
    }

    /// The intersection of the two boxes, if it has positive area.
    pub fn intersection(&self, o: &Aabb) -> Option<Aabb> {
        self.overlaps_with_area(o).then(|| Aabb {
            min: Vec2::new(self.min.x.max(o.min.x), self.min.y.max(o.min.y)),
            max: Vec2::new(self.max.x.min(o.max.x), self.max.y.min(o.max.y)),
        })
    }
}

/// An oriented rectangle: the interference region of a robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// The centre.
    pub center: Vec2,
    /// The unit direction of the long (along) axis.
    pub axis: Vec2,
    /// Half the extent along `axis`.
    pub half_along: f64,
    /// Half the extent across `axis`.
    pub half_across: f64,
}

impl Region {
    /// The region of a robot standing at `position` with heading `heading`:
    /// ±`delta_along` along the heading and ±`delta_across` across it.
    #[inline]
    pub fn stationary(position: Vec2, heading: Vec2, delta_along: f64, delta_across: f64) -> Region {
        Region { center: position, axis: heading, half_along: delta_along, half_across: delta_across }
    }

    /// The region of a robot at `current` on a move towards `target` along the
    /// unit direction `axis`: from `current - delta_along·axis` to
    /// `target + delta_along·axis`, ±`delta_across` across.
    #[inline]
    pub fn sweep(current: Vec2, target: Vec2, axis: Vec2, delta_along: f64, delta_across: f64) -> Region {
        let remaining = target.minus(current).dot(axis).max(0.0);
        Region {
            center: current.plus(target).scale(0.5),
            axis,
            half_along: 0.5 * remaining + delta_along,
            half_across: delta_across,
        }
    }

    /// The axis-aligned bounding box.
    #[inline]
    pub fn aabb(&self) -> Aabb {
        let ex = self.half_along * self.axis.x.abs() + self.half_across * self.axis.y.abs();
        let ey = self.half_along * self.axis.y.abs() + self.half_across * self.axis.x.abs();
        Aabb {
            min: Vec2::new(self.center.x - ex, self.center.y - ey),
            max: Vec2::new(self.center.x + ex, self.center.y + ey),
        }
    }

    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Vec2; 4] {
        let u = self.axis.scale(self.half_along);
        let v = self.axis.perp().scale(self.half_across);
        [
            self.center.minus(u).minus(v),
            self.center.plus(u).minus(v),
            self.center.plus(u).plus(v),
            self.center.minus(u).plus(v),
        ]
    }
}

/// The separating-axis penetration depth of two oriented rectangles: the
/// minimum, over the four edge normals, of how far the two projections would
/// have to move apart to separate. Zero or negative means touching or apart.
#[inline]
pub fn penetration_depth(a: &Region, b: &Region) -> f64 {
    let ua = a.axis;
    let va = ua.perp();
    let ub = b.axis;
    let vb = ub.perp();
    let d = b.center.minus(a.center);
    // |ua·ub| = |va·vb| and |ua·vb| = |va·ub|.
    let c = ua.dot(ub).abs();
    let s = ua.cross(ub).abs();
    let on_ua = a.half_along + b.half_along * c + b.half_across * s - ua.dot(d).abs();
    let on_va = a.half_across + b.half_along * s + b.half_across * c - va.dot(d).abs();
    let on_ub = b.half_along + a.half_along * c + a.half_across * s - ub.dot(d).abs();
    let on_vb = b.half_across + a.half_along * s + a.half_across * c - vb.dot(d).abs();
    on_ua.min(on_va).min(on_ub).min(on_vb)
}

/// The two regions interfere: their penetration depth exceeds
/// [`INTERFERENCE_EPSILON`].
#[inline]
pub fn regions_interfere(a: &Region, b: &Region) -> bool {
    penetration_depth(a, b) > INTERFERENCE_EPSILON
}

/// The earliest fraction of a move from `from` to `to` (unit direction
/// `axis`, margins `delta_along` and `delta_across`) at which the robot's
/// shrinking region stops interfering with `other`, in closed form: per
/// separating axis, the rear edge's projection moves linearly, and the axis
/// separates once the penetration on it falls to [`INTERFERENCE_EPSILON`].
///
/// The result is at least 0 and may exceed 1 (or be +∞) when the region
/// never clears during the move. It is an estimate to the last few ulps:
/// callers that need the test itself to agree verify it with
/// [`regions_interfere`].
pub fn sweep_clear_fraction(
    from: Vec2,
    to: Vec2,
    axis: Vec2,
    delta_along: f64,
    delta_across: f64,
    other: &Region,
) -> f64 {
    let u = axis;
    let v = u.perp();
    let ku = other.axis;
    let kv = ku.perp();
    let length = to.minus(from).length();
    let rear0 = from.minus(u.scale(delta_along));
    let mut best = f64::INFINITY;
    for n in [u, v, ku, kv] {
        let nu = n.dot(u);
        if nu.abs() < 1e-12 || length == 0.0 {
            continue;
        }
        let centre = n.dot(other.center);
        let radius = other.half_along * n.dot(ku).abs() + other.half_across * n.dot(kv).abs();
        let half_width = delta_across * n.dot(v).abs();
        let p0 = n.dot(rear0);
        let fraction = if nu > 0.0 {
            (centre + radius - INTERFERENCE_EPSILON + half_width - p0) / (nu * length)
        } else {
            (centre - radius + INTERFERENCE_EPSILON - half_width - p0) / (nu * length)
        };
        if fraction.is_finite() {
            best = best.min(fraction.max(0.0));
        }
    }
    best
}

/// The parameter interval `[t0, t1]` ⊂ `[0, 1]` during which the segment
/// `a + t·(b − a)` lies inside the closed box, if it meets it at all.
pub fn clip_segment_to_aabb(a: Vec2, b: Vec2, aabb: &Aabb) -> Option<(f64, f64)> {
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    let d = b.minus(a);
    for (p, dp, lo, hi) in [(a.x, d.x, aabb.min.x, aabb.max.x), (a.y, d.y, aabb.min.y, aabb.max.y)] {
        if dp == 0.0 {
            if p < lo || p > hi {
                return None;
            }
        } else {
            let mut ta = (lo - p) / dp;
            let mut tb = (hi - p) / dp;
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(cx: f64, cy: f64, half: f64) -> Region {
        Region::stationary(Vec2::new(cx, cy), Vec2::UNIT_X, half, half)
    }

    #[test]
    fn separated_squares_have_negative_depth() {
        let d = penetration_depth(&square(0.0, 0.0, 1.0), &square(3.0, 0.0, 1.0));
        assert!((d - -1.0).abs() < 1e-12);
    }

    #[test]
    fn touching_squares_do_not_interfere() {
        let a = square(0.0, 0.0, 1.0);
        let b = square(2.0, 0.0, 1.0);
        assert!(penetration_depth(&a, &b).abs() < 1e-12);
        assert!(!regions_interfere(&a, &b));
    }

    #[test]
    fn overlapping_squares_report_overlap_on_the_shallowest_axis() {
        let a = square(0.0, 0.0, 1.0);
        let b = square(1.5, 0.2, 1.0);
        assert!((penetration_depth(&a, &b) - 0.5).abs() < 1e-12);
        assert!(regions_interfere(&a, &b));
    }

    #[test]
    fn rotated_square_corner_clearance_uses_its_own_normals() {
        // A square rotated by 45° whose corner points at an axis-aligned
        // square. The corner reaches x = 2 - sqrt(2) ≈ 0.586 < 1, so they overlap.
        let a = square(0.0, 0.0, 1.0);
        let axis = Vec2::new(1.0, 1.0).scale(1.0 / 2f64.sqrt());
        let b = Region::stationary(Vec2::new(2.0, 0.0), axis, 1.0, 1.0);
        let depth = penetration_depth(&a, &b);
        assert!((depth - (1.0 - (2.0 - 2f64.sqrt()))).abs() < 1e-9, "{depth}");
        // Moved to x = 1 + sqrt(2) the corner just touches.
        let c = Region::stationary(Vec2::new(1.0 + 2f64.sqrt(), 0.0), axis, 1.0, 1.0);
        assert!(!regions_interfere(&a, &c));
    }

    #[test]
    fn sweep_spans_from_behind_current_to_beyond_target() {
        let r = Region::sweep(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::UNIT_X, 2.0, 1.0);
        let xs: Vec<f64> = r.corners().iter().map(|c| c.x).collect();
        let min = xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((min - -2.0).abs() < 1e-12 && (max - 12.0).abs() < 1e-12);
    }

    #[test]
    fn zero_sized_regions_never_interfere() {
        let a = Region::stationary(Vec2::new(0.0, 0.0), Vec2::UNIT_X, 0.0, 0.0);
        assert!(!regions_interfere(&a, &a));
    }

    #[test]
    fn rotation_by_quarter_turns_is_exact() {
        let p = Vec2::new(3.0, 4.0).rotated_deg(90.0);
        assert_eq!(p, Vec2::new(-4.0, 3.0));
        let q = Vec2::new(3.0, 4.0).rotated_deg(-90.0);
        assert_eq!(q, Vec2::new(4.0, -3.0));
    }

    #[test]
    fn segment_clipping_gives_entry_and_exit() {
        let aabb = Aabb { min: Vec2::new(1.0, -1.0), max: Vec2::new(3.0, 1.0) };
        let (t0, t1) = clip_segment_to_aabb(Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), &aabb).unwrap();
        assert!((t0 - 0.25).abs() < 1e-12 && (t1 - 0.75).abs() < 1e-12);
        assert!(clip_segment_to_aabb(Vec2::new(0.0, 2.0), Vec2::new(4.0, 2.0), &aabb).is_none());
    }
}
