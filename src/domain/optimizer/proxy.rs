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
    starts: Vec<Vec2>,
    ends: Vec<Vec2>,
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
        Proxy {
            fixed,
            homes: layout.robots.iter().map(|r| r.home).collect(),
            travel_speed: layout.robots.iter().map(|r| r.params.travel_speed).collect(),
            return_home: layout.robots.iter().map(|r| r.return_home).collect(),
            service: layout.robots.iter().map(|r| r.service_position).collect(),
            starts: layout.welds.iter().map(|w| w.start).collect(),
            ends: layout.welds.iter().map(|w| w.end).collect(),
        }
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
        let from = a.map_or(self.homes[r], |a| self.after(r, a));
        self.approach_from(r, from, b)
    }

    /// Travel time of robot `r` home after weld `last`, if it returns home.
    #[inline]
    pub fn closing(&self, r: RobotIndex, last: WeldIndex) -> f64 {
        if self.return_home[r] { distance(self.after(r, last), self.homes[r]) / self.travel_speed[r] } else { 0.0 }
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

    /// The time added by inserting `w` at position `i` of robot `r`'s `seq`.
    pub fn insertion_cost(&self, r: RobotIndex, seq: &[WeldIndex], i: usize, w: WeldIndex) -> f64 {
        let (into, out) = self.link(r, seq, i, w);
        let old = if i < seq.len() {
            let prev = if i == 0 { None } else { Some(seq[i - 1]) };
            self.edge(r, prev, seq[i])
        } else if let Some(&last) = seq.last() {
            self.closing(r, last)
        } else {
            0.0
        };
        into + self.fixed(r, w) + out - old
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
}
