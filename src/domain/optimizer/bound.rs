//! A lower bound on the makespan that holds under any assignment of the
//! shared welds, and the optimality gap it gives.

use super::proxy::Proxy;
use crate::domain::geometry::distance;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};

/// Above this many (weld, predecessor) pairs per robot, travel is left out
/// of the bound (it stays valid, only weaker) to keep it cheap.
const TRAVEL_PAIRS_LIMIT: usize = 4_000_000;

/// Robots up to which groups of three are tried.
const TRIPLES_UP_TO: usize = 24;

/// Robots up to which every subset of robots is tried as a group.
const ALL_SUBSETS_UP_TO: usize = 12;

/// Per robot and weld, the least time of that weld's cycle.
struct Costs {
    /// `with_home[r][w]`: fixed work plus the least approach from home or from
    /// where the robot stands after any other weld it may do.
    with_home: Vec<Vec<f64>>,
    /// `chained[r][w]`: fixed work plus the least approach from another weld only.
    chained: Vec<Vec<f64>>,
    /// `bonus[r]`: the most that starting from home instead can save on one
    /// weld. Only a robot's first weld is approached from home, so a sum of
    /// `chained` costs overstates a robot's time by at most this.
    bonus: Vec<f64>,
}

fn costs(layout: &Layout, proxy: &Proxy) -> Costs {
    let n = layout.robots.len();
    let m = layout.welds.len();
    let mut c = Costs {
        with_home: vec![vec![f64::INFINITY; m]; n],
        chained: vec![vec![f64::INFINITY; m]; n],
        bonus: vec![0.0; n],
    };
    for r in 0..n {
        let doable: Vec<WeldIndex> = (0..m).filter(|&w| layout.welds[w].candidates().contains(&r)).collect();
        let travel = doable.len().saturating_mul(doable.len()) <= TRAVEL_PAIRS_LIMIT;
        let speed = layout.robots[r].params.travel_speed;
        for &w in &doable {
            let fixed = proxy.fixed(r, w);
            if !travel {
                c.with_home[r][w] = fixed;
                c.chained[r][w] = fixed;
                continue;
            }
            let start = layout.welds[w].start;
            let from_home = distance(layout.robots[r].home, start) / speed;
            let chained = doable
                .iter()
                .filter(|&&p| p != w)
                .map(|&p| distance(proxy.after(r, p), start) / speed)
                .fold(f64::INFINITY, f64::min);
            let chained = if chained.is_finite() { chained } else { from_home };
            c.with_home[r][w] = fixed + from_home.min(chained);
            c.chained[r][w] = fixed + chained;
            c.bonus[r] = c.bonus[r].max(chained - from_home);
        }
    }
    c
}

/// A set of robots as a bit set of any size.
#[derive(Debug, Clone, PartialEq, Eq)]
struct RobotSet(Vec<u64>);

impl RobotSet {
    /// The empty set of a cell of `n` robots.
    fn empty(n: usize) -> RobotSet {
        RobotSet(vec![0; n.div_ceil(64).max(1)])
    }

    /// The set of these robots.
    fn of(n: usize, robots: impl IntoIterator<Item = RobotIndex>) -> RobotSet {
        let mut s = RobotSet::empty(n);
        for r in robots {
            s.0[r / 64] |= 1 << (r % 64);
        }
        s
    }

    /// Whether every robot of `self` is in `other`.
    fn is_subset(&self, other: &RobotSet) -> bool {
        self.0.iter().zip(&other.0).all(|(a, b)| a & !b == 0)
    }

    /// Whether the sets share a robot.
    fn meets(&self, other: &RobotSet) -> bool {
        self.0.iter().zip(&other.0).any(|(a, b)| a & b != 0)
    }

    /// Adds every robot of `other`.
    fn merge(&mut self, other: &RobotSet) {
        self.0.iter_mut().zip(&other.0).for_each(|(a, b)| *a |= b);
    }

    /// The number of robots.
    fn len(&self) -> u32 {
        self.0.iter().map(|w| w.count_ones()).sum()
    }

    /// The robots, in order.
    fn robots(&self) -> impl Iterator<Item = RobotIndex> + '_ {
        self.0
            .iter()
            .enumerate()
            .flat_map(|(i, &w)| (0..64).filter(move |b| w & (1 << b) != 0).map(move |b| i * 64 + b))
    }
}

/// Per weld, the robots that may do it, and the least chained and
/// home-inclusive costs over them.
struct WeldCosts {
    sets: Vec<RobotSet>,
    with_home: Vec<f64>,
    chained: Vec<f64>,
}

fn weld_costs(layout: &Layout, c: &Costs) -> WeldCosts {
    let n = layout.robots.len();
    let mut wc = WeldCosts { sets: Vec::new(), with_home: Vec::new(), chained: Vec::new() };
    for (w, weld) in layout.welds.iter().enumerate() {
        wc.sets.push(RobotSet::of(n, weld.candidates().iter().copied()));
        wc.with_home.push(weld.candidates().iter().map(|&r| c.with_home[r][w]).fold(f64::INFINITY, f64::min));
        wc.chained.push(weld.candidates().iter().map(|&r| c.chained[r][w]).fold(f64::INFINITY, f64::min));
    }
    wc
}

/// The least time the robots of `group` need, together, for the welds that
/// only they may do: the larger of two valid sums, one letting every weld
/// start from home, one chaining welds and crediting each robot its one home
/// start. `None` when no weld is theirs alone.
fn group_work(wc: &WeldCosts, c: &Costs, group: &RobotSet) -> Option<f64> {
    let (mut with_home, mut chained, mut any) = (0.0, 0.0, false);
    for (w, set) in wc.sets.iter().enumerate() {
        if set.is_subset(group) {
            any = true;
            with_home += wc.with_home[w];
            chained += wc.chained[w];
        }
    }
    let credit: f64 = group.robots().map(|r| c.bonus.get(r).copied().unwrap_or(0.0)).sum();
    any.then(|| with_home.max(chained - credit))
}

/// Cells of up to this many robots try every pair of robots as a group.
const PAIRS_UP_TO: usize = 128;

/// The groups the bound tries: every subset on cells of up to
/// [`ALL_SUBSETS_UP_TO`] robots; otherwise every pair up to [`PAIRS_UP_TO`]
/// robots, every triple up to [`TRIPLES_UP_TO`] robots, and each connected
/// component of the graph of robots that share welds.
fn groups(layout: &Layout, wc: &WeldCosts) -> Vec<RobotSet> {
    let n = layout.robots.len();
    if n <= ALL_SUBSETS_UP_TO {
        return (1u64..(1 << n)).map(|m| RobotSet::of(n, (0..n).filter(|r| m & (1 << r) != 0))).collect();
    }
    let mut out = Vec::new();
    if n <= PAIRS_UP_TO {
        for a in 0..n {
            for b in a + 1..n {
                out.push(RobotSet::of(n, [a, b]));
                if n <= TRIPLES_UP_TO {
                    out.extend((b + 1..n).map(|d| RobotSet::of(n, [a, b, d])));
                }
            }
        }
    }
    // Connected components: merge the sets of welds until stable.
    let mut components: Vec<RobotSet> = (0..n).map(|r| RobotSet::of(n, [r])).collect();
    for set in &wc.sets {
        let mut merged = set.clone();
        components.retain(|c| {
            if c.meets(set) {
                merged.merge(c);
                false
            } else {
                true
            }
        });
        components.push(merged);
    }
    out.extend(components.into_iter().filter(|c| c.len() > 1));
    out
}

/// The lower bound: the maximum of
/// (a) per robot, the work of the welds only it may do plus the least travel
///     to each of them (and home, if it returns);
/// (a') the same for groups of robots ([`groups`]): the welds only the group
///     may do are shared among it, so one of them works at least 1/|S| of it;
/// (b) the least total work of all welds divided by the number of robots;
/// (c) the least work of the longest single weld.
pub fn lower_bound(layout: &Layout, proxy: &Proxy) -> f64 {
    let n = layout.robots.len();
    let c = costs(layout, proxy);
    let wc = weld_costs(layout, &c);
    let mut bound: f64 = 0.0;
    for r in 0..n {
        let Some(mut total) = group_work(&wc, &c, &RobotSet::of(n, [r])) else { continue };
        if layout.robots[r].return_home {
            let home = layout.robots[r].home;
            let back = (0..layout.welds.len())
                .filter(|&w| layout.welds[w].candidates().contains(&r))
                .map(|p| distance(proxy.after(r, p), home))
                .fold(f64::INFINITY, f64::min);
            if back.is_finite() {
                total += back / layout.robots[r].params.travel_speed;
            }
        }
        bound = bound.max(total);
    }
    for group in groups(layout, &wc) {
        if let Some(work) = group_work(&wc, &c, &group) {
            bound = bound.max(work / f64::from(group.len()));
        }
    }
    let least_work =
        |w: WeldIndex| layout.welds[w].candidates().iter().map(|&r| proxy.fixed(r, w)).fold(f64::INFINITY, f64::min);
    let works: Vec<f64> = (0..layout.welds.len()).map(least_work).collect();
    if n > 0 {
        bound = bound.max(works.iter().sum::<f64>() / n as f64);
    }
    bound.max(works.iter().copied().fold(0.0, f64::max))
}

/// `(makespan - bound) / bound`, or `None` when the bound is 0.
pub fn gap(makespan: f64, bound: f64) -> Option<f64> {
    (bound > 0.0).then(|| (makespan - bound) / bound)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::naive::naive_plan;
    use crate::domain::simulator::Simulator;

    #[test]
    fn bound_is_below_the_naive_makespan_on_the_example() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.json")).unwrap();
        let layout = Layout::from_json_str(&text).unwrap();
        let proxy = Proxy::new(&layout);
        let lb = lower_bound(&layout, &proxy);
        let out = Simulator::new(&layout, 0.0).evaluate(&naive_plan(&layout)).unwrap();
        assert!(lb > 0.0 && lb <= out.makespan, "{lb} vs {}", out.makespan);
        assert_eq!(gap(10.0, 0.0), None);
        assert_eq!(gap(12.0, 10.0), Some(0.2));
    }

    /// A line of `n` one-weld robots, each weld only its own robot's, the last
    /// robot's weld ten times longer: the bound is that robot's work, for any
    /// robot count (before the fix, robots from the 65th on got an empty
    /// mask, so their welds counted against every group and the bound
    /// exceeded the optimum).
    fn line_of_robots(n: usize) -> Layout {
        let robots: Vec<_> = (0..n)
            .map(|i| {
                let x = i as f64 * 1000.0;
                serde_json::json!({"id": format!("R{i}"), "home": [x + 100.0, 100.0],
                    "reach": {"min": [x, 0.0], "max": [x + 900.0, 900.0]}})
            })
            .collect();
        let welds: Vec<_> = (0..n)
            .map(|i| {
                let x = i as f64 * 1000.0 + 100.0;
                let len = if i == n - 1 { 500.0 } else { 50.0 };
                serde_json::json!({"id": format!("W{i}"), "start": [x, 100.0], "end": [x, 100.0 + len]})
            })
            .collect();
        let doc = serde_json::json!({
            "table": {"width": n as f64 * 1000.0, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 0, "sense_time": 0, "ascend_time": 0, "service_time": 0},
            "interference": {"delta_along": 10, "delta_across": 10},
            "robots": robots,
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}],
        });
        let limits = crate::domain::layout::LayoutLimits { max_robots: 200, ..Default::default() };
        Layout::from_value_within(&doc, &limits).unwrap()
    }

    #[test]
    fn bound_is_sound_at_64_robots_and_more() {
        for n in [10, 64, 65, 130] {
            let layout = line_of_robots(n);
            let proxy = Proxy::new(&layout);
            let lb = lower_bound(&layout, &proxy);
            let out = Simulator::new(&layout, 0.0).evaluate(&naive_plan(&layout)).unwrap();
            // The naive plan is optimal here: every robot does its own weld.
            assert!(lb <= out.makespan + 1e-9, "n = {n}: bound {lb} above the optimum {}", out.makespan);
            assert!(lb >= 50.0, "n = {n}: the last robot's weld alone takes 50 s, bound {lb}");
        }
    }
}
