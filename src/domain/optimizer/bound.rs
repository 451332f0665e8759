//! A lower bound on the makespan that holds under any assignment of the
//! shared welds, and the optimality gap it gives.

use super::proxy::Proxy;
use crate::domain::geometry::distance;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};

/// Above this many (weld, predecessor) pairs per robot, the travel part of
/// bound (a) is left out (it stays valid, only weaker) to keep it cheap.
const TRAVEL_PAIRS_LIMIT: usize = 4_000_000;

/// The least travel time robot `r` needs to reach weld `w`: from home, or
/// from where it would stand after any other weld it may do.
fn least_approach(layout: &Layout, proxy: &Proxy, r: RobotIndex, w: WeldIndex, doable: &[WeldIndex]) -> f64 {
    let speed = layout.robots[r].params.travel_speed;
    let start = layout.welds[w].start;
    let mut best = distance(layout.robots[r].home, start);
    for &p in doable {
        if p != w {
            best = best.min(distance(proxy.after(r, p), start));
        }
    }
    best / speed
}

/// Robots up to which groups of three are tried in [`group_bound`].
const TRIPLES_UP_TO: usize = 24;

/// The group bound: for a set S of robots, the welds that only robots of S
/// may do must be shared among them, so some robot of S works at least the
/// sum, over those welds, of the least work (and least approach) any robot of
/// S needs for it, divided by |S|. Tried for every pair, and every triple on
/// cells of up to [`TRIPLES_UP_TO`] robots. It generalises bound (a) from one
/// robot to groups that share boundary bands.
fn group_bound(layout: &Layout, cost: &[Vec<f64>]) -> f64 {
    let n = layout.robots.len();
    let mut best: f64 = 0.0;
    let mut groups: Vec<Vec<RobotIndex>> = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            groups.push(vec![a, b]);
            if n <= TRIPLES_UP_TO {
                for c in b + 1..n {
                    groups.push(vec![a, b, c]);
                }
            }
        }
    }
    for group in groups {
        let mut total = 0.0;
        let mut any = false;
        for (w, weld) in layout.welds.iter().enumerate() {
            if weld.candidates().iter().all(|r| group.contains(r)) {
                any = true;
                total += weld.candidates().iter().map(|&r| cost[r][w]).fold(f64::INFINITY, f64::min);
            }
        }
        if any {
            best = best.max(total / group.len() as f64);
        }
    }
    best
}

/// The lower bound: the maximum of
/// (a) per robot, the work of the welds only it may do plus the least travel
///     to each of them (and home, if it returns);
/// (a') the same for groups of two or three robots ([`group_bound`]);
/// (b) the least total work of all welds divided by the number of robots;
/// (c) the least work of the longest single weld.
pub fn lower_bound(layout: &Layout, proxy: &Proxy) -> f64 {
    let robots = layout.robots.len();
    let mut bound: f64 = 0.0;
    // cost[r][w]: the least time robot r spends on weld w, its approach included.
    let mut cost = vec![vec![f64::INFINITY; layout.welds.len()]; robots];
    for (r, cost_r) in cost.iter_mut().enumerate() {
        let doable: Vec<WeldIndex> =
            (0..layout.welds.len()).filter(|&w| layout.welds[w].candidates().contains(&r)).collect();
        let with_travel = doable.len().saturating_mul(doable.len()) <= TRAVEL_PAIRS_LIMIT;
        for &w in &doable {
            let approach = if with_travel { least_approach(layout, proxy, r, w, &doable) } else { 0.0 };
            cost_r[w] = proxy.fixed(r, w) + approach;
        }
        let own: Vec<WeldIndex> = doable.iter().copied().filter(|&w| layout.welds[w].candidates() == [r]).collect();
        if own.is_empty() {
            continue;
        }
        let mut total: f64 = own.iter().map(|&w| cost_r[w]).sum();
        if layout.robots[r].return_home && with_travel {
            let home = layout.robots[r].home;
            let back = doable.iter().map(|&p| distance(proxy.after(r, p), home)).fold(f64::INFINITY, f64::min);
            total += back / layout.robots[r].params.travel_speed;
        }
        bound = bound.max(total);
    }
    bound = bound.max(group_bound(layout, &cost));
    let least_work =
        |w: WeldIndex| layout.welds[w].candidates().iter().map(|&r| proxy.fixed(r, w)).fold(f64::INFINITY, f64::min);
    let works: Vec<f64> = (0..layout.welds.len()).map(least_work).collect();
    if robots > 0 {
        bound = bound.max(works.iter().sum::<f64>() / robots as f64);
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
}
