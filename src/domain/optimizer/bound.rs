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

/// The lower bound: the maximum of
/// (a) per robot, the work of the welds only it may do plus the least travel
///     to each of them (and home, if it returns);
/// (b) the least total work of all welds divided by the number of robots;
/// (c) the least work of the longest single weld.
pub fn lower_bound(layout: &Layout, proxy: &Proxy) -> f64 {
    let robots = layout.robots.len();
    let least_work =
        |w: WeldIndex| layout.welds[w].candidates().iter().map(|&r| proxy.fixed(r, w)).fold(f64::INFINITY, f64::min);
    let mut bound: f64 = 0.0;
    for r in 0..robots {
        let doable: Vec<WeldIndex> =
            (0..layout.welds.len()).filter(|&w| layout.welds[w].candidates().contains(&r)).collect();
        let own: Vec<WeldIndex> = doable.iter().copied().filter(|&w| layout.welds[w].candidates() == [r]).collect();
        if own.is_empty() {
            continue;
        }
        let with_travel = own.len().saturating_mul(doable.len()) <= TRAVEL_PAIRS_LIMIT;
        let mut total = 0.0;
        for &w in &own {
            total += proxy.fixed(r, w);
            if with_travel {
                total += least_approach(layout, proxy, r, w, &doable);
            }
        }
        if layout.robots[r].return_home && with_travel {
            let home = layout.robots[r].home;
            let back = doable.iter().map(|&p| distance(proxy.after(r, p), home)).fold(f64::INFINITY, f64::min);
            total += back / layout.robots[r].params.travel_speed;
        }
        bound = bound.max(total);
    }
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
