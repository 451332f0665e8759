//! Memetic local search on the interference-free proxy: 2-opt and Or-opt
//! inside each robot's sequence, relocate and swap between robots.
//!
//! Moves are accepted when they make the robots' proxy times smaller in the
//! leximax order (the largest time first, then the next): that is the
//! min-max objective with a tie-break that keeps improving the other robots,
//! and it strictly decreases with every accepted move, so the search ends.
//! The proxy only proposes; the caller re-evaluates the result on the
//! simulator.

use super::proxy::Proxy;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::plan::Plan;

/// Smallest improvement, in seconds, that counts.
const IMPROVEMENT: f64 = 1e-9;

/// A relocation candidate: the pair's new key, the target robot, the
/// position there, and both robots' new times.
type Relocation = ((f64, f64), RobotIndex, usize, f64, f64);

/// Maximum Or-opt block length.
const OR_OPT_MAX: usize = 3;

/// Local search over one plan.
pub struct LocalSearch<'a> {
    layout: &'a Layout,
    proxy: &'a Proxy,
    times: Vec<f64>,
    scratch: Vec<WeldIndex>,
    fwd: Vec<f64>,
    rev: Vec<f64>,
    /// Whether the order moves of a robot that leaves every weld from its
    /// service position try only the moves that change its first weld
    /// ([`Proxy::leaves_from_service`]). Every other such move leaves its
    /// time as it was, up to rounding far below [`IMPROVEMENT`], so it is
    /// never accepted; off only in the test that shows the two agree.
    first_weld_only: bool,
}

/// `(max, min)` of a pair, the leximax key of two robots' times.
#[inline]
fn pair_key(a: f64, b: f64) -> (f64, f64) {
    if a >= b { (a, b) } else { (b, a) }
}

/// `new` is strictly better than `old` in the leximax order of a pair.
#[inline]
fn pair_improves(new: (f64, f64), old: (f64, f64)) -> bool {
    new.0 < old.0 - IMPROVEMENT || (new.0 <= old.0 + IMPROVEMENT && new.1 < old.1 - IMPROVEMENT)
}

impl<'a> LocalSearch<'a> {
    /// A local search for plans of `layout`.
    pub fn new(layout: &'a Layout, proxy: &'a Proxy) -> LocalSearch<'a> {
        LocalSearch {
            layout,
            proxy,
            times: Vec::new(),
            scratch: Vec::new(),
            fwd: Vec::new(),
            rev: Vec::new(),
            first_weld_only: true,
        }
    }

    /// Improves `plan` until no move helps or `max_passes` passes are done.
    /// Returns whether anything changed.
    pub fn improve(&mut self, plan: &mut Plan, max_passes: usize) -> bool {
        let proxy = self.proxy;
        self.times = (0..plan.sequences.len()).map(|r| proxy.route_time(r, &plan.sequences[r])).collect();
        let mut changed = false;
        for _ in 0..max_passes {
            let mut improved = false;
            for r in 0..plan.sequences.len() {
                improved |= self.two_opt(r, &mut plan.sequences[r]);
                improved |= self.or_opt(r, &mut plan.sequences[r]);
            }
            improved |= self.relocate(plan);
            improved |= self.exchange(plan);
            changed |= improved;
            if !improved {
                break;
            }
        }
        changed
    }

    /// Travel into position `i` of `seq` from its predecessor (or home).
    #[inline]
    fn leg_into(&self, r: RobotIndex, seq: &[WeldIndex], i: usize, w: WeldIndex) -> f64 {
        self.proxy.edge(r, if i == 0 { None } else { Some(seq[i - 1]) }, w)
    }

    /// Travel out of weld `w` to `next` (or home-closing when `None`).
    #[inline]
    fn out(&self, r: RobotIndex, w: WeldIndex, next: Option<WeldIndex>) -> f64 {
        match next {
            Some(n) => self.proxy.edge(r, Some(w), n),
            None => self.proxy.closing(r, w),
        }
    }

    /// 2-opt: reverses a segment while that shortens the route. Welds keep
    /// their direction, so the reversed segment's legs are recomputed from
    /// prefix sums of the backward legs. For a robot that leaves every weld
    /// from its service position only a segment from the first weld can.
    fn two_opt(&mut self, r: RobotIndex, seq: &mut [WeldIndex]) -> bool {
        let n = seq.len();
        if n < 2 {
            return false;
        }
        let starts = if self.first_weld_only && self.proxy.leaves_from_service(r) { 1 } else { n - 1 };
        let mut changed = false;
        'restart: loop {
            self.fwd.clear();
            self.rev.clear();
            self.fwd.push(0.0);
            self.rev.push(0.0);
            for m in 0..n - 1 {
                let f = self.fwd[m] + self.proxy.edge(r, Some(seq[m]), seq[m + 1]);
                let b = self.rev[m] + self.proxy.edge(r, Some(seq[m + 1]), seq[m]);
                self.fwd.push(f);
                self.rev.push(b);
            }
            for i in 0..starts {
                let prev = if i == 0 { None } else { Some(seq[i - 1]) };
                let into_i = self.proxy.edge(r, prev, seq[i]);
                for j in i + 1..n {
                    let next = (j + 1 < n).then(|| seq[j + 1]);
                    let old = into_i + (self.fwd[j] - self.fwd[i]) + self.out(r, seq[j], next);
                    let new =
                        self.proxy.edge(r, prev, seq[j]) + (self.rev[j] - self.rev[i]) + self.out(r, seq[i], next);
                    if new < old - IMPROVEMENT {
                        seq[i..=j].reverse();
                        self.times[r] += new - old;
                        changed = true;
                        continue 'restart;
                    }
                }
            }
            return changed;
        }
    }

    /// Or-opt: moves a block of one to three welds elsewhere in the
    /// sequence. For a robot that leaves every weld from its service position
    /// only a move from or to the front can shorten the route.
    fn or_opt(&mut self, r: RobotIndex, seq: &mut Vec<WeldIndex>) -> bool {
        let front_only = self.first_weld_only && self.proxy.leaves_from_service(r);
        let mut changed = false;
        'restart: loop {
            let n = seq.len();
            for len in 1..=OR_OPT_MAX.min(n.saturating_sub(1)) {
                for i in 0..=n - len {
                    let first = seq[i];
                    let last = seq[i + len - 1];
                    let prev = if i == 0 { None } else { Some(seq[i - 1]) };
                    let next = (i + len < n).then(|| seq[i + len]);
                    let bridge = match (prev, next) {
                        (_, Some(nx)) => self.proxy.edge(r, prev, nx),
                        (Some(p), None) => self.proxy.closing(r, p),
                        (None, None) => 0.0,
                    };
                    let removed = self.leg_into(r, seq, i, first) + self.out(r, last, next) - bridge;
                    self.scratch.clear();
                    self.scratch.extend_from_slice(&seq[..i]);
                    self.scratch.extend_from_slice(&seq[i + len..]);
                    let rest = &self.scratch;
                    let last_place = if front_only && i > 0 { 0 } else { rest.len() };
                    for g in 0..=last_place {
                        if g == i {
                            continue; // the block's own place
                        }
                        let a = if g == 0 { None } else { Some(rest[g - 1]) };
                        let b = rest.get(g).copied();
                        let old_leg = match (a, b) {
                            (_, Some(b)) => self.proxy.edge(r, a, b),
                            (Some(a), None) => self.proxy.closing(r, a),
                            (None, None) => 0.0,
                        };
                        let added = self.proxy.edge(r, a, first) + self.out(r, last, b) - old_leg;
                        if added - removed < -IMPROVEMENT {
                            let block: Vec<WeldIndex> = seq.drain(i..i + len).collect();
                            seq.splice(g..g, block);
                            self.times[r] += added - removed;
                            changed = true;
                            continue 'restart;
                        }
                    }
                }
            }
            return changed;
        }
    }

    /// Relocate: moves one weld to another robot that may do it, at its
    /// cheapest position there, when that improves the pair.
    fn relocate(&mut self, plan: &mut Plan) -> bool {
        let mut changed = false;
        let robots = plan.sequences.len();
        for a in 0..robots {
            let mut i = 0;
            while i < plan.sequences[a].len() {
                let w = plan.sequences[a][i];
                // Among the robots that improve their pair with `a`, the one whose pair ends best.
                let mut best: Option<Relocation> = None;
                let saving = self.proxy.removal_saving(a, &plan.sequences[a], i);
                for &b in self.layout.welds[w].candidates() {
                    if b == a {
                        continue;
                    }
                    let (pos, cost) = self.proxy.cheapest_insertion(b, &plan.sequences[b], w);
                    let (ta, tb) = (self.times[a] - saving, self.times[b] + cost);
                    let new = pair_key(ta, tb);
                    if pair_improves(new, pair_key(self.times[a], self.times[b]))
                        && best.is_none_or(|(key, ..)| pair_improves(new, key))
                    {
                        best = Some((new, b, pos, ta, tb));
                    }
                }
                if let Some((_, b, pos, ta, tb)) = best {
                    plan.sequences[a].remove(i);
                    plan.sequences[b].insert(pos, w);
                    self.times[a] = ta;
                    self.times[b] = tb;
                    changed = true;
                } else {
                    i += 1;
                }
            }
        }
        changed
    }

    /// The change in robot `r`'s time when the weld at position `i` of its
    /// sequence is replaced by `w`.
    fn replace_delta(&self, r: RobotIndex, seq: &[WeldIndex], i: usize, w: WeldIndex) -> f64 {
        let old = seq[i];
        let next = seq.get(i + 1).copied();
        let before = self.leg_into(r, seq, i, old) + self.proxy.fixed(r, old) + self.out(r, old, next);
        let after = self.leg_into(r, seq, i, w) + self.proxy.fixed(r, w) + self.out(r, w, next);
        after - before
    }

    /// Exchange: swaps two welds between robots, each taking the other's
    /// place, when both may do the other's weld and the pair improves.
    fn exchange(&mut self, plan: &mut Plan) -> bool {
        let mut changed = false;
        let robots = plan.sequences.len();
        for a in 0..robots {
            for b in a + 1..robots {
                let mut i = 0;
                while i < plan.sequences[a].len() {
                    let wa = plan.sequences[a][i];
                    if !self.layout.welds[wa].candidates().contains(&b) {
                        i += 1;
                        continue;
                    }
                    let mut swapped = false;
                    for j in 0..plan.sequences[b].len() {
                        let wb = plan.sequences[b][j];
                        if !self.layout.welds[wb].candidates().contains(&a) {
                            continue;
                        }
                        let da = self.replace_delta(a, &plan.sequences[a], i, wb);
                        let db = self.replace_delta(b, &plan.sequences[b], j, wa);
                        let new = pair_key(self.times[a] + da, self.times[b] + db);
                        if pair_improves(new, pair_key(self.times[a], self.times[b])) {
                            plan.sequences[a][i] = wb;
                            plan.sequences[b][j] = wa;
                            self.times[a] += da;
                            self.times[b] += db;
                            changed = true;
                            swapped = true;
                            break;
                        }
                    }
                    if !swapped {
                        i += 1;
                    }
                }
            }
        }
        changed
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::domain::optimizer::operators::{GaRng, random_plan};
    use rand::SeedableRng;
    use serde_json::json;

    /// Point welds at `points`, `robots` robots at the origin, no interference.
    pub(crate) fn tsp_layout(points: &[(f64, f64)], robots: usize) -> Layout {
        let welds: Vec<_> = points
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| json!({"id": format!("C{i}"), "start": [x, y], "end": [x, y]}))
            .collect();
        let robots: Vec<_> = (0..robots)
            .map(|r| json!({"id": format!("R{r}"), "home": [0, 0], "reach": {"min": [0, 0], "max": [1000, 1000]}, "return_home": true}))
            .collect();
        Layout::from_value(&json!({
            "table": {"width": 1000, "height": 1000},
            "defaults": {"travel_speed": 1, "weld_speed": 1, "descend_time": 0, "sense_time": 0, "ascend_time": 0, "service_time": 0},
            "interference": {"enabled": false},
            "robots": robots,
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}]
        }))
        .unwrap()
    }

    /// On trans-panel, where every robot leaves each weld from its service
    /// position, trying only the order moves that change a robot's first weld
    /// gives the plan that trying them all gives, bit for bit.
    #[test]
    fn first_weld_moves_alone_give_the_full_search_plan() {
        let (layout, _) = crate::domain::examples::example("trans-panel.json", "trans-panel.plan.json");
        assert!(layout.robots.iter().all(|r| r.service_position.is_some()));
        let proxy = Proxy::new(&layout);
        let mut quick = LocalSearch::new(&layout, &proxy);
        let mut full = LocalSearch::new(&layout, &proxy);
        full.first_weld_only = false;
        let mut rng = GaRng::seed_from_u64(11);
        let mut moved = 0;
        for _ in 0..20 {
            let start = random_plan(&layout, &mut rng);
            let (mut a, mut b) = (start.clone(), start.clone());
            let changed = quick.improve(&mut a, 50);
            assert_eq!(changed, full.improve(&mut b, 50));
            assert_eq!(a, b);
            assert_eq!(quick.times, full.times);
            moved += usize::from(a.sequences.iter().zip(&start.sequences).any(|(x, y)| x.first() != y.first()));
        }
        // Some first welds changed (by any of the moves), so the plans
        // compared are not all ones the search left alone.
        assert!(moved > 0);
    }

    #[test]
    fn local_search_untangles_a_square_tour() {
        // Corners of a square visited in a crossing order: 2-opt must find the perimeter.
        let layout = tsp_layout(&[(0.0, 100.0), (100.0, 0.0), (100.0, 100.0)], 1);
        let proxy = Proxy::new(&layout);
        let mut plan = Plan { sequences: vec![vec![1, 0, 2]] };
        let before = proxy.route_time(0, &plan.sequences[0]);
        LocalSearch::new(&layout, &proxy).improve(&mut plan, 10);
        let after = proxy.route_time(0, &plan.sequences[0]);
        assert!(after < before);
        assert!((after - 400.0).abs() < 1e-9, "{after}");
        plan.validate(&layout).unwrap();
    }

    #[test]
    fn local_search_balances_robots_and_never_worsens_the_proxy() {
        let pts: Vec<(f64, f64)> = (0..30).map(|i| ((i * 37 % 1000) as f64, (i * 91 % 1000) as f64)).collect();
        let layout = tsp_layout(&pts, 3);
        let proxy = Proxy::new(&layout);
        let mut ls = LocalSearch::new(&layout, &proxy);
        for seed in 0..10 {
            let mut plan = random_plan(&layout, &mut GaRng::seed_from_u64(seed));
            let key = |p: &Plan| {
                let mut t: Vec<f64> = (0..3).map(|r| proxy.route_time(r, &p.sequences[r])).collect();
                t.sort_by(|a, b| b.total_cmp(a));
                t
            };
            let before = key(&plan);
            ls.improve(&mut plan, 50);
            plan.validate(&layout).unwrap();
            let after = key(&plan);
            assert!(after[0] <= before[0] + 1e-9, "{after:?} vs {before:?}");
            // The tracked times match a fresh computation.
            for r in 0..3 {
                assert!((ls.times[r] - proxy.route_time(r, &plan.sequences[r])).abs() < 1e-6);
            }
        }
    }
}
