//! Pareto machinery for two minimised objectives: dominance, non-dominated
//! sorting with crowding distance (NSGA-II), the external archive and the
//! hypervolume.

use serde::{Deserialize, Serialize};

/// A point to minimise in both coordinates.
pub type Point = [f64; 2];

/// `a` dominates `b`: no worse in both, better in one.
#[inline]
pub fn dominates(a: Point, b: Point) -> bool {
    a[0] <= b[0] && a[1] <= b[1] && (a[0] < b[0] || a[1] < b[1])
}

/// Fronts of a non-dominated sort: indices into `points`, front 0 first.
pub fn non_dominated_fronts(points: &[Point]) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut dominated_by = vec![0usize; n];
    let mut dominates_list: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in 0..n {
            if i != j && dominates(points[i], points[j]) {
                dominates_list[i].push(j);
            } else if i != j && dominates(points[j], points[i]) {
                dominated_by[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominates_list[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Crowding distance of each point of one front (same order as `front`);
/// boundary points get infinity.
pub fn crowding_distances(points: &[Point], front: &[usize]) -> Vec<f64> {
    let mut distance = vec![0.0; front.len()];
    if front.len() <= 2 {
        return vec![f64::INFINITY; front.len()];
    }
    #[allow(clippy::needless_range_loop)] // k picks the coordinate of every point, not one element
    for k in 0..2 {
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| points[front[a]][k].total_cmp(&points[front[b]][k]).then(a.cmp(&b)));
        let lo = points[front[order[0]]][k];
        let hi = points[front[order[order.len() - 1]]][k];
        distance[order[0]] = f64::INFINITY;
        distance[order[order.len() - 1]] = f64::INFINITY;
        if hi > lo {
            for w in 1..order.len() - 1 {
                let gap = points[front[order[w + 1]]][k] - points[front[order[w - 1]]][k];
                distance[order[w]] += gap / (hi - lo);
            }
        }
    }
    distance
}

/// The hypervolume dominated by `front` up to `reference` (both minimised).
/// Points not strictly better than the reference in both coordinates add nothing.
pub fn hypervolume(front: &[Point], reference: Point) -> f64 {
    let mut pts: Vec<Point> = front.iter().copied().filter(|p| p[0] < reference[0] && p[1] < reference[1]).collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut volume = 0.0;
    let mut ceiling = reference[1];
    for p in pts {
        if p[1] < ceiling {
            volume += (reference[0] - p[0]) * (ceiling - p[1]);
            ceiling = p[1];
        }
    }
    volume
}

/// An entry of the archive: a plan and its two objectives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArchiveEntry<T> {
    /// The minimised objectives.
    pub point: Point,
    /// The schedule and its figures.
    pub item: T,
}

/// The external archive: every non-dominated schedule found, identical plans
/// once, pruned by crowding distance beyond its capacity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Archive<T> {
    /// Capacity.
    pub capacity: usize,
    /// The non-dominated entries, sorted by the first objective.
    pub entries: Vec<ArchiveEntry<T>>,
}

impl<T: Clone + PartialEq> Archive<T> {
    /// An empty archive.
    pub fn new(capacity: usize) -> Archive<T> {
        Archive { capacity: capacity.max(1), entries: Vec::new() }
    }

    /// Offers a schedule; `same_plan` tells whether two items hold the same plan.
    /// A point equal to one already held adds nothing a planner could tell
    /// apart, so it is refused like a dominated one. Returns whether it was added.
    pub fn offer(&mut self, point: Point, item: T, same_plan: impl Fn(&T, &T) -> bool) -> bool {
        if self.entries.iter().any(|e| dominates(e.point, point) || e.point == point || same_plan(&e.item, &item)) {
            return false;
        }
        self.entries.retain(|e| !dominates(point, e.point));
        self.entries.push(ArchiveEntry { point, item });
        while self.entries.len() > self.capacity {
            let points: Vec<Point> = self.entries.iter().map(|e| e.point).collect();
            let front: Vec<usize> = (0..points.len()).collect();
            let d = crowding_distances(&points, &front);
            let worst = (0..d.len()).min_by(|&a, &b| d[a].total_cmp(&d[b]).then(b.cmp(&a))).unwrap_or(0);
            self.entries.remove(worst);
        }
        self.entries.sort_by(|a, b| a.point[0].total_cmp(&b.point[0]).then(a.point[1].total_cmp(&b.point[1])));
        true
    }

    /// The archive's points.
    pub fn points(&self) -> Vec<Point> {
        self.entries.iter().map(|e| e.point).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn fronts_and_crowding_follow_nsga_ii() {
        let pts = [[1.0, 5.0], [2.0, 3.0], [3.0, 1.0], [3.0, 4.0], [4.0, 4.0]];
        let fronts = non_dominated_fronts(&pts);
        assert_eq!(fronts, vec![vec![0, 1, 2], vec![3], vec![4]]);
        let d = crowding_distances(&pts, &fronts[0]);
        assert!(d[0].is_infinite() && d[2].is_infinite());
        assert!((d[1] - (2.0 / 2.0 + 4.0 / 4.0)).abs() < 1e-12);
    }

    #[test]
    fn hypervolume_of_a_staircase() {
        // Reference (4,4): rectangles 3x1 + 2x1 ... = (4-1)(4-3) + (4-2)(3-2) + (4-3)(2-1) = 3 + 2 + 1.
        let hv = hypervolume(&[[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [5.0, 0.0]], [4.0, 4.0]);
        assert!((hv - 6.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn the_archive_never_holds_a_dominated_point_or_a_duplicate(
            pts in proptest::collection::vec((0u8..20, 0u8..20, 0u8..6), 1..80),
            cap in 1usize..10,
        ) {
            let mut a: Archive<u8> = Archive::new(cap);
            for (x, y, plan) in pts {
                a.offer([f64::from(x), f64::from(y)], plan, |p, q| p == q);
            }
            prop_assert!(!a.entries.is_empty());
            prop_assert!(a.entries.len() <= cap);
            for (i, e) in a.entries.iter().enumerate() {
                for (j, f) in a.entries.iter().enumerate() {
                    if i != j {
                        prop_assert!(!dominates(e.point, f.point));
                        prop_assert!(e.point != f.point);
                        prop_assert!(e.item != f.item);
                    }
                }
            }
            prop_assert!(a.entries.windows(2).all(|w| w[0].point[0] <= w[1].point[0]));
        }
    }
}
