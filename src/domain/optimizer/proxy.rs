//! The interference-free travel-time model: how long a robot's sequence
//! takes if nobody is in its way. Local search and cheapest insertion use it
//! as a fast proxy; the simulator always has the final word.

use crate::domain::geometry::{Vec2, distance};
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};

/// Per-robot constants of the travel-time model.
#[derive(Debug, Clone)]
pub struct Proxy {
    /// `fixed[r][w]`: the time robot `r` spends on weld `w` apart from its
    /// approach: descend, sense, weld, ascend, retreat and service. NaN when
    /// `r` may not do `w`.
    fixed: Vec<Vec<f64>>,
    homes: Vec<Vec2>,
    travel_speed: Vec<f64>,
    return_home: Vec<bool>,
    service: Vec<Option<Vec2>>,
    /// `from_service[r][w]`: for a robot with a service position, the leg
    /// from there to weld `w` ([`Proxy::approach_from`], computed once), which
    /// is every leg from a weld; empty for a robot without one.
    from_service: Vec<Vec<f64>>,
    starts: Vec<Vec2>,
    ends: Vec<Vec2>,
}

/// The legs of one robot's sequence, kept while welds are inserted into it
/// so that each insertion's cost needs only the legs into and out of the new
/// weld ([`Proxy::insertion`]).
#[derive(Debug, Clone, Default)]
pub struct Legs {
    /// `replaced[i]`: the leg into position `i`, the way home at the end
    /// (see [`Proxy::leg`]).
    replaced: Vec<f64>,
    /// For a robot with a service position, which it leaves every weld
    /// from: the leg from there to position 0 (home for an empty sequence).
    /// A weld inserted at 0 leaves on it, and one inserted at `i > 0` on
    /// `replaced[i]`, which starts there too.
    first_onward: Option<f64>,
}

/// The costs of inserting one weld into one sequence ([`Proxy::insertion`]).
#[derive(Debug, Clone, Copy)]
pub struct Insertion<'p> {
    proxy: &'p Proxy,
    r: RobotIndex,
    w: WeldIndex,
    seq: &'p [WeldIndex],
    legs: &'p Legs,
    fixed: f64,
    /// The leg into `w` from home, at position 0.
    from_home: f64,
    /// The leg into `w` from the service position, at every later position.
    from_service: Option<f64>,
}

impl Insertion<'_> {
    /// The time added by inserting the weld at position `i`: bit for bit
    /// [`Proxy::insertion_cost`], from the same legs computed the same way.
    #[inline]
    pub fn cost(&self, i: usize) -> f64 {
        let Insertion { proxy, r, w, seq, legs, .. } = *self;
        let (into, out) = match (self.from_service, legs.first_onward) {
            // Every leg from a weld starts at the service position.
            (Some(_), Some(first_onward)) if i == 0 => (self.from_home, first_onward),
            (Some(from_service), Some(_)) => (from_service, legs.replaced[i]),
            _ => (
                if i == 0 { self.from_home } else { proxy.edge(r, Some(seq[i - 1]), w) },
                if i < seq.len() { proxy.edge(r, Some(w), seq[i]) } else { proxy.closing(r, w) },
            ),
        };
        into + self.fixed + out - legs.replaced[i]
    }

    /// For a robot that leaves every weld from its service position, and a
    /// sequence that is not empty: what the weld adds at position 0, bit for
    /// bit [`Insertion::cost`]`(0)`, and what it adds at every later
    /// position, which is the same at each: the leg from the service position
    /// and the fixed work, for the leg out of it starts at the service
    /// position as the replaced one did. [`Insertion::cost`] there differs from
    /// it only by the rounding of adding and taking away that replaced leg,
    /// which must not pick the position. `None` for other robots.
    #[inline]
    pub fn front_and_later(&self) -> Option<(f64, f64)> {
        let (from_service, first_onward) = (self.from_service?, self.legs.first_onward?);
        if self.seq.is_empty() {
            return None;
        }
        Some((self.from_home + self.fixed + first_onward - self.legs.replaced[0], from_service + self.fixed))
    }

    /// The cheapest position and what it adds (the first of equals), among
    /// those that `skip`, asked once per position in order, keeps; `(0, ∞)`
    /// when it keeps none. The same as comparing [`Insertion::cost`] at each.
    #[inline]
    pub fn cheapest(&self, mut skip: impl FnMut() -> bool) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        let (Some(from_service), Some(first_onward)) = (self.from_service, self.legs.first_onward) else {
            for i in 0..=self.seq.len() {
                if !skip() {
                    let c = self.cost(i);
                    if c < best.1 {
                        best = (i, c);
                    }
                }
            }
            return best;
        };
        // `cost`, with the legs read in order.
        let mut into = self.from_home;
        for (i, &old) in self.legs.replaced.iter().enumerate() {
            if !skip() {
                let out = if i == 0 { first_onward } else { old };
                let c = into + self.fixed + out - old;
                if c < best.1 {
                    best = (i, c);
                }
            }
            into = from_service;
        }
        best
    }
}

impl Proxy {
    /// Precomputes the model for `layout`.
    pub fn new(layout: &Layout) -> Proxy {
        let fixed = (0..layout.robots.len())
            .map(|r| {
                let robot = &layout.robots[r];
                (0..layout.welds.len())
                    .map(|w| {
                        if !layout.welds[w].candidates().contains(&r) {
                            return f64::NAN;
                        }
                        let retreat = robot
                            .service_position
                            .map_or(0.0, |s| distance(layout.welds[w].end, s) / robot.params.travel_speed);
                        layout.fixed_work(r, w) + retreat
                    })
                    .collect()
            })
            .collect();
        let mut proxy = Proxy {
            fixed,
            homes: layout.robots.iter().map(|r| r.home).collect(),
            travel_speed: layout.robots.iter().map(|r| r.params.travel_speed).collect(),
            return_home: layout.robots.iter().map(|r| r.return_home).collect(),
            service: layout.robots.iter().map(|r| r.service_position).collect(),
            from_service: Vec::new(),
            starts: layout.welds.iter().map(|w| w.start).collect(),
            ends: layout.welds.iter().map(|w| w.end).collect(),
        };
        proxy.from_service = (0..layout.robots.len())
            .map(|r| match proxy.service[r] {
                Some(service) => (0..layout.welds.len()).map(|w| proxy.approach_from(r, service, w)).collect(),
                None => Vec::new(),
            })
            .collect();
        proxy
    }

    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.homes.len()
    }

    /// Time robot `r` spends on weld `w` apart from its approach.
    #[inline]
    pub fn fixed(&self, r: RobotIndex, w: WeldIndex) -> f64 {
        self.fixed[r][w]
    }

    /// Whether robot `r` leaves every weld from its service position. Then a
    /// leg from a weld depends only on the weld it goes to, and of the order
    /// of its welds only the first one changes the robot's proxy time.
    #[inline]
    pub fn leaves_from_service(&self, r: RobotIndex) -> bool {
        self.service[r].is_some()
    }

    /// Where robot `r` stands after weld `w`.
    #[inline]
    pub fn after(&self, r: RobotIndex, w: WeldIndex) -> Vec2 {
        self.service[r].unwrap_or(self.ends[w])
    }

    /// Travel time of robot `r` from `from` to the start of weld `w`.
    #[inline]
    pub fn approach_from(&self, r: RobotIndex, from: Vec2, w: WeldIndex) -> f64 {
        distance(from, self.starts[w]) / self.travel_speed[r]
    }

    /// Travel time of robot `r` from weld `a` (or home when `None`) to weld `b`.
    #[inline]
    pub fn edge(&self, r: RobotIndex, a: Option<WeldIndex>, b: WeldIndex) -> f64 {
        match a {
            Some(_) if self.leaves_from_service(r) => self.from_service[r][b],
            Some(a) => self.approach_from(r, self.ends[a], b),
            None => self.approach_from(r, self.homes[r], b),
        }
    }

    /// Travel time of robot `r` home after weld `last`, if it returns home.
    #[inline]
    pub fn closing(&self, r: RobotIndex, last: WeldIndex) -> f64 {
        self.closing_from(r, self.after(r, last))
    }

    /// Travel time of robot `r` home from `from`, if it returns home.
    #[inline]
    fn closing_from(&self, r: RobotIndex, from: Vec2) -> f64 {
        if self.return_home[r] { distance(from, self.homes[r]) / self.travel_speed[r] } else { 0.0 }
    }

    /// The time robot `r` needs for `seq` without interference.
    pub fn route_time(&self, r: RobotIndex, seq: &[WeldIndex]) -> f64 {
        let mut total = 0.0;
        let mut prev = None;
        for &w in seq {
            total += self.edge(r, prev, w) + self.fixed(r, w);
            prev = Some(w);
        }
        if let Some(last) = prev {
            total += self.closing(r, last);
        }
        total
    }

    /// Travel time of the legs into and out of position `i` of `seq`, where
    /// position `seq.len()` stands for the end of the route.
    #[inline]
    fn link(&self, r: RobotIndex, seq: &[WeldIndex], i: usize, w: WeldIndex) -> (f64, f64) {
        let prev = if i == 0 { None } else { Some(seq[i - 1]) };
        let into = self.edge(r, prev, w);
        let out = if i < seq.len() { self.edge(r, Some(w), seq[i]) } else { self.closing(r, w) };
        (into, out)
    }

    /// Travel time of the leg into position `i` of `seq`, where position
    /// `seq.len()` stands for the way home (none for an empty sequence): the
    /// leg an insertion at `i` replaces.
    #[inline]
    fn leg(&self, r: RobotIndex, seq: &[WeldIndex], i: usize) -> f64 {
        if i < seq.len() {
            let prev = if i == 0 { None } else { Some(seq[i - 1]) };
            self.edge(r, prev, seq[i])
        } else if let Some(&last) = seq.last() {
            self.closing(r, last)
        } else {
            0.0
        }
    }

    /// The time added by inserting `w` at position `i` of robot `r`'s `seq`.
    pub fn insertion_cost(&self, r: RobotIndex, seq: &[WeldIndex], i: usize, w: WeldIndex) -> f64 {
        let (into, out) = self.link(r, seq, i, w);
        into + self.fixed(r, w) + out - self.leg(r, seq, i)
    }

    /// Fills `legs` with the legs of robot `r`'s `seq`.
    pub fn legs(&self, r: RobotIndex, seq: &[WeldIndex], legs: &mut Legs) {
        legs.replaced.clear();
        legs.replaced.extend((0..=seq.len()).map(|i| self.leg(r, seq, i)));
        legs.first_onward = self.first_onward(r, seq);
    }

    /// The leg from robot `r`'s service position, if it has one, to the
    /// first weld of `seq` (home when it is empty).
    fn first_onward(&self, r: RobotIndex, seq: &[WeldIndex]) -> Option<f64> {
        let service = self.service[r]?;
        Some(seq.first().map_or_else(|| self.closing_from(r, service), |&x| self.approach_from(r, service, x)))
    }

    /// [`Proxy::route_time`] of robot `r`'s `seq` from its legs, bit for bit.
    pub fn route_time_from_legs(&self, r: RobotIndex, seq: &[WeldIndex], legs: &Legs) -> f64 {
        let mut total = 0.0;
        for (&w, &leg) in seq.iter().zip(&legs.replaced) {
            total += leg + self.fixed(r, w);
        }
        if !seq.is_empty() {
            total += legs.replaced[seq.len()];
        }
        total
    }

    /// Updates `legs`, the legs of robot `r`'s sequence, after `seq[i]` was
    /// inserted into it: the same as [`Proxy::legs`] on `seq`.
    pub fn legs_after_insertion(&self, r: RobotIndex, seq: &[WeldIndex], i: usize, legs: &mut Legs) {
        legs.replaced.insert(i, self.leg(r, seq, i));
        legs.replaced[i + 1] = self.leg(r, seq, i + 1);
        if i == 0 {
            legs.first_onward = self.first_onward(r, seq);
        }
    }

    /// The costs of inserting `w` into robot `r`'s `seq`, whose legs are
    /// `legs`: each position then computes only the legs into and out of `w`,
    /// and none at all between welds of a robot that leaves every weld from
    /// its service position.
    pub fn insertion<'p>(&'p self, r: RobotIndex, seq: &'p [WeldIndex], legs: &'p Legs, w: WeldIndex) -> Insertion<'p> {
        debug_assert_eq!(legs.replaced.len(), seq.len() + 1);
        Insertion {
            proxy: self,
            r,
            w,
            seq,
            legs,
            fixed: self.fixed(r, w),
            from_home: self.edge(r, None, w),
            from_service: self.leaves_from_service(r).then(|| self.from_service[r][w]),
        }
    }

    /// The cheapest position to insert `w` into `seq`, and the time it adds.
    pub fn cheapest_insertion(&self, r: RobotIndex, seq: &[WeldIndex], w: WeldIndex) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for i in 0..=seq.len() {
            let c = self.insertion_cost(r, seq, i, w);
            if c < best.1 {
                best = (i, c);
            }
        }
        best
    }

    /// The time saved by removing position `i` from robot `r`'s `seq`.
    pub fn removal_saving(&self, r: RobotIndex, seq: &[WeldIndex], i: usize) -> f64 {
        let w = seq[i];
        let prev = if i == 0 { None } else { Some(seq[i - 1]) };
        let into = self.edge(r, prev, w);
        let (out, bridge) = if i + 1 < seq.len() {
            (self.edge(r, Some(w), seq[i + 1]), self.edge(r, prev, seq[i + 1]))
        } else {
            (self.closing(r, w), prev.map_or(0.0, |p| self.closing(r, p)))
        };
        into + self.fixed(r, w) + out - bridge
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::layout::tests::two_robot_doc;
    use crate::domain::simulator::Simulator;
    use serde_json::json;

    fn solo_layout() -> Layout {
        let mut doc = two_robot_doc();
        doc["interference"] = json!({"enabled": false});
        doc["robots"][0]["return_home"] = json!(true);
        Layout::from_value(&doc).unwrap()
    }

    #[test]
    fn route_time_matches_the_simulator_without_interference() {
        let layout = solo_layout();
        let proxy = Proxy::new(&layout);
        let plan = crate::domain::plan::Plan { sequences: vec![vec![0], vec![2, 1]] };
        let mut sim = Simulator::new(&layout, 0.0);
        sim.evaluate(&plan).unwrap();
        for r in 0..2 {
            let got = proxy.route_time(r, &plan.sequences[r]);
            let want = sim.robot_outcomes()[r].completion;
            assert!((got - want).abs() < 1e-9, "robot {r}: {got} vs {want}");
        }
    }

    /// Every edge, from home or a weld, of every robot of trans-panel (all
    /// with service positions) and of a cell without them, is the travel
    /// time from where the robot stands to the weld's start, bit for bit.
    #[test]
    fn every_edge_is_the_travel_time_from_where_the_robot_stands() {
        let (panel, _) = crate::domain::examples::example("trans-panel.json", "trans-panel.plan.json");
        for layout in [panel, solo_layout()] {
            let proxy = Proxy::new(&layout);
            for r in 0..layout.robots.len() {
                for b in 0..layout.welds.len() {
                    let home = distance(layout.robots[r].home, layout.welds[b].start) / proxy.travel_speed[r];
                    assert_eq!(proxy.edge(r, None, b).to_bits(), home.to_bits());
                    for a in 0..layout.welds.len() {
                        let at = layout.robots[r].service_position.unwrap_or(layout.welds[a].end);
                        let want = distance(at, layout.welds[b].start) / proxy.travel_speed[r];
                        assert_eq!(proxy.edge(r, Some(a), b).to_bits(), want.to_bits(), "robot {r}, {a} → {b}");
                    }
                }
            }
        }
    }

    #[test]
    fn insertion_and_removal_are_consistent_with_route_time() {
        let layout = solo_layout();
        let proxy = Proxy::new(&layout);
        let seq = vec![2];
        for i in 0..=1 {
            let mut with = seq.clone();
            with.insert(i, 1);
            let added = proxy.insertion_cost(1, &seq, i, 1);
            let diff = proxy.route_time(1, &with) - proxy.route_time(1, &seq);
            assert!((added - diff).abs() < 1e-9);
            let saved = proxy.removal_saving(1, &with, i);
            assert!((saved - diff).abs() < 1e-9);
        }
        let (pos, cost) = proxy.cheapest_insertion(1, &seq, 1);
        assert!(pos <= 1 && cost.is_finite());
    }

    fn same_legs(a: &Legs, b: &Legs) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        bits(&a.replaced) == bits(&b.replaced) && a.first_onward.map(f64::to_bits) == b.first_onward.map(f64::to_bits)
    }

    /// On random plans of `layout`, every cost from kept legs is bit for bit
    /// `insertion_cost`, [`Insertion::front_and_later`] gives the cost at the
    /// front and (up to rounding) at every later position, and legs updated
    /// after an insertion are those computed afresh. Returns how many costs
    /// it compared, and for how many insertions it had a front and a later.
    fn insertion_from_legs_is_insertion_cost(layout: &Layout, seed: u64) -> (usize, usize) {
        use crate::domain::optimizer::operators::{GaRng, random_plan};
        use rand::{RngExt, SeedableRng};
        let proxy = Proxy::new(layout);
        let mut rng = GaRng::seed_from_u64(seed);
        let (mut compared, mut fronts) = (0, 0);
        for _ in 0..4 {
            let mut plan = random_plan(layout, &mut rng);
            for r in 0..layout.robots.len() {
                let seq = &mut plan.sequences[r];
                // Short sequences too, down to empty ones.
                seq.truncate(rng.random_range(0..=seq.len()));
                let mut legs = Legs::default();
                proxy.legs(r, seq, &mut legs);
                let (got, want) = (proxy.route_time_from_legs(r, seq, &legs), proxy.route_time(r, seq));
                assert_eq!(got.to_bits(), want.to_bits(), "robot {r}'s route time: {got} vs {want}");
                for w in (0..layout.welds.len()).filter(|&w| layout.welds[w].candidates().contains(&r)) {
                    let insertion = proxy.insertion(r, seq, &legs, w);
                    for i in 0..=seq.len() {
                        let (got, want) = (insertion.cost(i), proxy.insertion_cost(r, seq, i, w));
                        assert_eq!(got.to_bits(), want.to_bits(), "robot {r}, weld {w} at {i}: {got} vs {want}");
                        compared += 1;
                    }
                    // Some positions skipped, at times all of them.
                    let keep = rng.random_range(0.0..1.0);
                    let skipped: Vec<bool> = (0..=seq.len()).map(|_| !rng.random_bool(keep)).collect();
                    let mut want = (0, f64::INFINITY);
                    for i in (0..=seq.len()).filter(|&i| !skipped[i]) {
                        let c = proxy.insertion_cost(r, seq, i, w);
                        if c < want.1 {
                            want = (i, c);
                        }
                    }
                    if let Some((front, later)) = insertion.front_and_later() {
                        assert_eq!(front.to_bits(), insertion.cost(0).to_bits(), "robot {r}, weld {w} at the front");
                        for i in 1..=seq.len() {
                            let c = insertion.cost(i);
                            assert!((c - later).abs() <= 1e-9 * later, "robot {r}, weld {w} at {i}: {c} vs {later}");
                        }
                        fronts += 1;
                    } else {
                        assert!(!proxy.leaves_from_service(r) || seq.is_empty());
                    }
                    let mut asked = skipped.iter();
                    let got = insertion.cheapest(|| *asked.next().expect("asked once per position"));
                    assert!(asked.next().is_none(), "a position went unasked");
                    assert_eq!((got.0, got.1.to_bits()), (want.0, want.1.to_bits()), "robot {r}, weld {w}");
                    if !seq.contains(&w) && rng.random_bool(0.2) {
                        let i = rng.random_range(0..=seq.len());
                        seq.insert(i, w);
                        proxy.legs_after_insertion(r, seq, i, &mut legs);
                        let mut fresh = Legs::default();
                        proxy.legs(r, seq, &mut fresh);
                        assert!(same_legs(&legs, &fresh), "robot {r} after inserting {w} at {i}");
                    }
                }
            }
        }
        (compared, fronts)
    }

    #[test]
    fn costs_from_kept_legs_are_exactly_insertion_cost() {
        let (mut layout, _) = crate::domain::examples::example("trans-panel.json", "trans-panel.plan.json");
        assert!(layout.robots.iter().all(|r| r.service_position.is_some() && r.return_home));
        let (compared, fronts) = insertion_from_legs_is_insertion_cost(&layout, 1);
        assert!(compared > 10_000 && fronts > 500, "{compared} costs, {fronts} fronts");
        // Without service positions every leg depends on the welds at both
        // ends, and some robots stay where they end.
        for (r, robot) in layout.robots.iter_mut().enumerate() {
            robot.service_position = None;
            robot.return_home = r % 2 == 0;
        }
        assert_eq!(insertion_from_legs_is_insertion_cost(&layout, 2).1, 0);
        assert!(insertion_from_legs_is_insertion_cost(&layout, 2).0 > 10_000);
        // R1 has no service position, R2 has one.
        assert!(insertion_from_legs_is_insertion_cost(&solo_layout(), 3).0 > 0);
    }
}
