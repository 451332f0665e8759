//! A lower bound on the makespan that holds under any assignment of the
//! shared welds, and the optimality gap it gives.

use super::proxy::Proxy;
use crate::domain::geometry::distance;
use crate::domain::layout::{Layout, WeldIndex};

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

/// Per weld, the robots that may do it as a bit mask (cells of up to 64
/// robots), and the least chained and home-inclusive costs over them.
struct WeldCosts {
    masks: Vec<u64>,
    with_home: Vec<f64>,
    chained: Vec<f64>,
}

fn weld_costs(layout: &Layout, c: &Costs) -> WeldCosts {
    let mut wc = WeldCosts { masks: Vec::new(), with_home: Vec::new(), chained: Vec::new() };
    for (w, weld) in layout.welds.iter().enumerate() {
        wc.masks.push(weld.candidates().iter().fold(0u64, |m, &r| if r < 64 { m | (1 << r) } else { m }));
        wc.with_home.push(weld.candidates().iter().map(|&r| c.with_home[r][w]).fold(f64::INFINITY, f64::min));
        wc.chained.push(weld.candidates().iter().map(|&r| c.chained[r][w]).fold(f64::INFINITY, f64::min));
    }
    wc
}

/// The least time the robots of `group` (a bit mask) need, together, for
/// the welds that only they may do: the larger of two valid sums, one
/// letting every weld start from home, one chaining welds and crediting each
/// robot its one home start. `None` when no weld is theirs alone.
fn group_work(wc: &WeldCosts, c: &Costs, group: u64) -> Option<f64> {
    let (mut with_home, mut chained, mut any) = (0.0, 0.0, false);
    for (w, &mask) in wc.masks.iter().enumerate() {
        if mask & !group == 0 {
            any = true;
            with_home += wc.with_home[w];
            chained += wc.chained[w];
        }
    }
    let credit: f64 = (0..64).filter(|r| group & (1 << r) != 0).map(|r| c.bonus.get(r).copied().unwrap_or(0.0)).sum();
    any.then(|| with_home.max(chained - credit))
}

/// The groups the bound tries: every subset on cells of up to
/// [`ALL_SUBSETS_UP_TO`] robots; otherwise every pair, every triple up to
/// [`TRIPLES_UP_TO`] robots, and each connected component of the graph of
/// robots that share welds.
fn groups(layout: &Layout, wc: &WeldCosts) -> Vec<u64> {
    let n = layout.robots.len();
    if n > 64 {
        return Vec::new();
    }
    if n <= ALL_SUBSETS_UP_TO {
        return (1u64..(1 << n)).collect();
    }
    let mut out = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            out.push((1 << a) | (1 << b));
            if n <= TRIPLES_UP_TO {
                out.extend((b + 1..n).map(|d| (1 << a) | (1 << b) | (1 << d)));
            }
        }
    }
    // Connected components: merge the masks of welds until stable.
    let mut components: Vec<u64> = (0..n).map(|r| 1u64 << r).collect();
    for &m in &wc.masks {
        let mut merged = m;
        components.retain(|&c| {
            if c & m != 0 {
                merged |= c;
                false
            } else {
                true
            }
        });
        components.push(merged);
    }
    out.extend(components.into_iter().filter(|c| c.count_ones() > 1));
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
    for r in 0..n.min(64) {
        let Some(mut total) = group_work(&wc, &c, 1 << r) else { continue };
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
        if let Some(work) = group_work(&wc, &c, group) {
            bound = bound.max(work / f64::from(group.count_ones()));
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
}
