//! Which of many closed boxes touch one another, without comparing every pair.
//!
//! A uniform grid sized by the boxes themselves: each box is entered in every
//! cell it covers, and a touching pair is reported only by the cell that holds
//! the lower-left corner of the pair's intersection, so each pair comes out
//! exactly once and nothing needs de-duplicating. Work and memory are the
//! cells the boxes cover plus the pairs that share a cell; with boxes of
//! similar size, most pairs that share a cell do touch, so the cost is close
//! to O(n log n + k) for n boxes and k touching pairs.
//!
//! Every step has a budget linear in n. Where the boxes are so crowded that
//! listing who touches whom would exceed it (thousands of robots whose reaches
//! all overlap), [`Neighbours`] says "everyone" instead of storing lists, so
//! memory stays linear in n whatever the layout.

use super::geometry::Aabb;

/// At most this many touching pairs per box (plus [`BUDGET_BASE`]) are listed.
pub const PAIRS_PER_BOX: usize = 32;

/// Added to every budget, so that small sets of boxes are always listed: 64
/// boxes that all touch make 2 016 pairs.
pub const BUDGET_BASE: usize = 4096;

/// The budget of a step for `n` boxes and `per_box` units per box.
fn budget(n: usize, per_box: usize) -> usize {
    n.saturating_mul(per_box).saturating_add(BUDGET_BASE)
}

/// For each of a set of boxes, the others it touches.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Neighbours {
    /// Box `k` touches `members[offsets[k]..offsets[k + 1]]`, ascending.
    Lists {
        /// Where each box's list starts in `members`, and its end.
        offsets: Vec<usize>,
        /// Every list, one after another.
        members: Vec<usize>,
    },
    /// Too many pairs touch to list them: treat every box as touching every
    /// other of these many.
    Everyone(usize),
}

impl Neighbours {
    /// The neighbours of `boxes`: lists within the budget of
    /// [`PAIRS_PER_BOX`] pairs per box, else [`Neighbours::Everyone`].
    pub fn of_boxes(boxes: &[Aabb]) -> Neighbours {
        let Some(pairs) = touching_pairs(boxes, budget(boxes.len(), PAIRS_PER_BOX)) else {
            return Neighbours::Everyone(boxes.len());
        };
        let mut offsets = vec![0usize; boxes.len() + 1];
        for &(a, b) in &pairs {
            offsets[a + 1] += 1;
            offsets[b + 1] += 1;
        }
        for k in 1..offsets.len() {
            offsets[k] += offsets[k - 1];
        }
        let mut fill = offsets.clone();
        let mut members = vec![0usize; 2 * pairs.len()];
        // The pairs are sorted by (a, b): each box first receives its smaller
        // neighbours in ascending order (as the b of a pair), then its larger.
        for &(a, b) in &pairs {
            members[fill[b]] = a;
            fill[b] += 1;
        }
        for &(a, b) in &pairs {
            members[fill[a]] = b;
            fill[a] += 1;
        }
        Neighbours::Lists { offsets, members }
    }

    /// No box has a neighbour.
    pub fn none(n: usize) -> Neighbours {
        Neighbours::Lists { offsets: vec![0; n + 1], members: Vec::new() }
    }

    /// The neighbours of box `k`, ascending.
    pub fn of(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let (listed, everyone) = match self {
            Neighbours::Lists { offsets, members } => (&members[offsets[k]..offsets[k + 1]], 0..0),
            Neighbours::Everyone(n) => (&[][..], 0..*n),
        };
        listed.iter().copied().chain(everyone.filter(move |&j| j != k))
    }

    /// The number of (box, neighbour) entries stored: what the lists cost.
    pub fn stored_entries(&self) -> usize {
        match self {
            Neighbours::Lists { members, .. } => members.len(),
            Neighbours::Everyone(_) => 0,
        }
    }
}

/// Every pair `(a, b)`, `a < b`, of boxes that share at least one point
/// ([`Aabb::touches`]), sorted; `None` when there are more than `max_pairs`,
/// or when finding them would take more than a budget linear in the boxes.
pub fn touching_pairs(boxes: &[Aabb], max_pairs: usize) -> Option<Vec<(usize, usize)>> {
    let mut pairs = Vec::new();
    if boxes.len() < 2 {
        return Some(pairs);
    }
    let grid = Grid::new(boxes);
    // Compressed rows: cell c holds members[start[c]..start[c + 1]].
    let mut start = vec![0usize; grid.cells() + 1];
    let mut entries = 0usize;
    let max_entries = budget(boxes.len(), 64);
    for b in boxes {
        let (x0, x1, y0, y1) = grid.span(b);
        entries = entries.saturating_add((x1 - x0 + 1).saturating_mul(y1 - y0 + 1));
        if entries > max_entries {
            // A few boxes far larger than most: the grid would not pay.
            return None;
        }
        for y in y0..=y1 {
            for x in x0..=x1 {
                start[grid.cell(x, y) + 1] += 1;
            }
        }
    }
    for c in 1..start.len() {
        start[c] += start[c - 1];
    }
    let mut fill = start.clone();
    let mut members = vec![0usize; start[grid.cells()]];
    for (i, b) in boxes.iter().enumerate() {
        let (x0, x1, y0, y1) = grid.span(b);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = grid.cell(x, y);
                members[fill[c]] = i;
                fill[c] += 1;
            }
        }
    }
    // Comparisons of boxes that share a cell but do not touch are the only
    // work not paid for by a pair; they get a budget of their own.
    let mut misses = 0usize;
    let max_misses = budget(boxes.len(), 8 * PAIRS_PER_BOX);
    for y in 0..grid.ny {
        for x in 0..grid.nx {
            let c = grid.cell(x, y);
            let cell = &members[start[c]..start[c + 1]];
            for (i, &a) in cell.iter().enumerate() {
                for &b in &cell[i + 1..] {
                    let (p, q) = (&boxes[a], &boxes[b]);
                    if !p.touches(q) {
                        misses += 1;
                        if misses > max_misses {
                            return None;
                        }
                        continue;
                    }
                    // The intersection's lower-left corner lies in both boxes,
                    // hence in exactly one cell that both cover.
                    if grid.column(p.min.x.max(q.min.x)) == x && grid.row(p.min.y.max(q.min.y)) == y {
                        if pairs.len() == max_pairs {
                            return None;
                        }
                        pairs.push((a.min(b), a.max(b)));
                    }
                }
            }
        }
    }
    pairs.sort_unstable();
    Some(pairs)
}

/// A uniform grid over the boxes' extent.
struct Grid {
    min_x: f64,
    min_y: f64,
    inverse_size: f64,
    nx: usize,
    ny: usize,
}

impl Grid {
    /// A grid whose cells are about as large as the median box, with at most
    /// about four cells per box.
    fn new(boxes: &[Aabb]) -> Grid {
        let (mut min_x, mut min_y, mut max_x, mut max_y) =
            (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for b in boxes {
            min_x = min_x.min(b.min.x);
            min_y = min_y.min(b.min.y);
            max_x = max_x.max(b.max.x);
            max_y = max_y.max(b.max.y);
        }
        let (width, height) = (max_x - min_x, max_y - min_y);
        let mut sizes: Vec<f64> = boxes.iter().map(|b| (b.max.x - b.min.x).max(b.max.y - b.min.y)).collect();
        let middle = sizes.len() / 2;
        let median = *sizes.select_nth_unstable_by(middle, f64::total_cmp).1;
        let budget = (4 * boxes.len()) as f64;
        // Never more cells than the budget, and never cells smaller than the median box.
        let mut size = median.max(width.max(height) / budget).max(f64::MIN_POSITIVE);
        if !(size.is_finite() && width.is_finite() && height.is_finite()) {
            // Coordinates too far apart for a grid: one cell, every pair compared.
            return Grid { min_x, min_y, inverse_size: 0.0, nx: 1, ny: 1 };
        }
        while (width / size + 1.0) * (height / size + 1.0) > budget {
            size *= 1.5;
        }
        let inverse_size = 1.0 / size;
        // Both counts are below the budget, so the conversions cannot overflow.
        let nx = (width * inverse_size) as usize + 1;
        let ny = (height * inverse_size) as usize + 1;
        Grid { min_x, min_y, inverse_size, nx, ny }
    }

    fn cells(&self) -> usize {
        self.nx * self.ny
    }

    fn cell(&self, x: usize, y: usize) -> usize {
        y * self.nx + x
    }

    /// The column of `x`: monotone in `x`, clamped to the grid.
    fn column(&self, x: f64) -> usize {
        (((x - self.min_x) * self.inverse_size) as usize).min(self.nx - 1)
    }

    /// The row of `y`: monotone in `y`, clamped to the grid.
    fn row(&self, y: f64) -> usize {
        (((y - self.min_y) * self.inverse_size) as usize).min(self.ny - 1)
    }

    /// The columns and rows a box covers, inclusive.
    fn span(&self, b: &Aabb) -> (usize, usize, usize, usize) {
        (self.column(b.min.x), self.column(b.max.x), self.row(b.min.y), self.row(b.max.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::geometry::Vec2;

    fn boxed(x0: f64, y0: f64, x1: f64, y1: f64) -> Aabb {
        Aabb { min: Vec2::new(x0, y0), max: Vec2::new(x1, y1) }
    }

    fn brute_force(boxes: &[Aabb]) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for a in 0..boxes.len() {
            for b in a + 1..boxes.len() {
                if boxes[a].touches(&boxes[b]) {
                    pairs.push((a, b));
                }
            }
        }
        pairs
    }

    /// A deterministic pseudo-random sequence in [0, 1) (a 64-bit LCG).
    fn unit(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn equals_the_brute_force_on_mixed_random_boxes() {
        let mut state = 7;
        for round in 0..40 {
            let n = 1 + round * 7;
            let boxes: Vec<Aabb> = (0..n)
                .map(|i| {
                    let (x, y) = (unit(&mut state) * 20_000.0, unit(&mut state) * 8_000.0);
                    // Every seventh box is huge, some are points, the rest vary.
                    let (w, h) = match i % 7 {
                        0 => (30_000.0, 9_000.0),
                        1 => (0.0, 0.0),
                        _ => (unit(&mut state) * 4_000.0, unit(&mut state) * 4_000.0),
                    };
                    boxed(x, y, x + w, y + h)
                })
                .collect();
            assert_eq!(touching_pairs(&boxes, usize::MAX), Some(brute_force(&boxes)), "round {round}");
        }
    }

    #[test]
    fn boxes_that_only_touch_at_an_edge_or_corner_are_reported() {
        // A 3 × 3 block of unit squares sharing edges and corners: 20 pairs.
        let boxes: Vec<Aabb> = (0..9)
            .map(|i| boxed(f64::from(i % 3), f64::from(i / 3), f64::from(i % 3 + 1), f64::from(i / 3 + 1)))
            .collect();
        let pairs = touching_pairs(&boxes, usize::MAX).unwrap();
        assert_eq!(pairs, brute_force(&boxes));
        assert_eq!(pairs.len(), 20);
    }

    #[test]
    fn identical_boxes_all_touch() {
        let boxes = vec![boxed(0.0, 0.0, 1.0, 1.0); 30];
        assert_eq!(touching_pairs(&boxes, usize::MAX).unwrap().len(), 30 * 29 / 2);
        assert_eq!(touching_pairs(&boxes, 30 * 29 / 2 - 1), None);
    }

    #[test]
    fn far_apart_coordinates_fall_back_to_one_cell() {
        let boxes = vec![boxed(-1e308, 0.0, -1e308, 0.0), boxed(1e308, 0.0, 1e308, 1.0), boxed(1e308, 1.0, 1e308, 2.0)];
        assert_eq!(touching_pairs(&boxes, usize::MAX), Some(vec![(1, 2)]));
    }

    #[test]
    fn lists_are_symmetric_and_ascending() {
        let boxes: Vec<Aabb> = (0..50).map(|i| boxed(f64::from(i), 0.0, f64::from(i) + 2.5, 1.0)).collect();
        let neighbours = Neighbours::of_boxes(&boxes);
        assert!(matches!(neighbours, Neighbours::Lists { .. }));
        for a in 0..50 {
            let list: Vec<usize> = neighbours.of(a).collect();
            let expected: Vec<usize> = (0..50).filter(|&b| b != a && (b as f64 - a as f64).abs() <= 2.5).collect();
            assert_eq!(list, expected);
        }
        assert_eq!(neighbours.stored_entries(), 2 * (49 + 48));
    }

    #[test]
    fn crowds_beyond_the_budget_are_everyone_and_store_nothing() {
        // 20 000 boxes that all touch: 2·10⁸ pairs, far beyond 32 per box.
        let n = 20_000;
        let boxes: Vec<Aabb> =
            (0..n).map(|i| boxed(f64::from(i) * 0.01, 0.0, 1000.0 + f64::from(i) * 0.01, 1000.0)).collect();
        let neighbours = Neighbours::of_boxes(&boxes);
        assert_eq!(neighbours, Neighbours::Everyone(n as usize));
        assert_eq!(neighbours.stored_entries(), 0);
        assert_eq!(neighbours.of(3).count(), n as usize - 1);
        assert!(neighbours.of(3).all(|j| j != 3));
        // Up to 64 boxes are always listed, even when all touch.
        let small = Neighbours::of_boxes(&boxes[..64]);
        assert_eq!(small.stored_entries(), 64 * 63);
    }

    #[test]
    fn a_few_huge_boxes_among_many_small_ones_give_up_the_grid() {
        // Half the boxes span everything, half are points in a 1000 × 1000 grid.
        let n = 40_000;
        let boxes: Vec<Aabb> = (0..n)
            .map(|i| {
                if i % 2 == 0 {
                    boxed(0.0, 0.0, 1e6, 1e6)
                } else {
                    boxed(
                        f64::from(i % 1000) * 1000.0,
                        f64::from(i / 1000) * 1000.0,
                        f64::from(i % 1000) * 1000.0,
                        f64::from(i / 1000) * 1000.0,
                    )
                }
            })
            .collect();
        assert_eq!(touching_pairs(&boxes, budget(boxes.len(), PAIRS_PER_BOX)), None);
    }
}
