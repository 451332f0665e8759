//! Heuristic initial plans: regret insertion and a longest-first greedy that
//! assign the shared welds so the robots' loads balance, with nearest-neighbour
//! orders for the welds each robot must do anyway.

use rand::RngExt;

use super::operators::GaRng;
use super::proxy::Proxy;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::naive::nearest_neighbour_order;
use crate::domain::plan::Plan;

/// Above this many shared welds, regret insertion (quadratic in them) gives
/// way to the greedy.
const REGRET_LIMIT: usize = 400;

/// The plan with only the welds that have a single allowed robot, each robot
/// in nearest-neighbour order.
fn fixed_part(layout: &Layout) -> Plan {
    let mut own: Vec<Vec<WeldIndex>> = vec![Vec::new(); layout.robots.len()];
    for (w, weld) in layout.welds.iter().enumerate() {
        if let [r] = weld.candidates() {
            own[*r].push(w);
        }
    }
    Plan { sequences: own.iter().enumerate().map(|(r, ws)| nearest_neighbour_order(layout, r, ws)).collect() }
}

/// A multiplicative noise factor in [1 - amplitude, 1 + amplitude], or 1.
fn jitter(rng: &mut Option<&mut GaRng>, amplitude: f64) -> f64 {
    match rng {
        Some(rng) => 1.0 + amplitude * (2.0 * rng.random::<f64>() - 1.0),
        None => 1.0,
    }
}

/// Regret-2 insertion of the shared welds: repeatedly place the weld whose
/// best robot (the one that would finish earliest with it, at its cheapest
/// position) beats its second best by the most. With `rng`, the scores are
/// jittered by ±`noise` for diverse variants.
pub fn regret_insertion(layout: &Layout, proxy: &Proxy, mut rng: Option<&mut GaRng>, noise: f64) -> Plan {
    let mut plan = fixed_part(layout);
    let mut times: Vec<f64> = (0..plan.sequences.len()).map(|r| proxy.route_time(r, &plan.sequences[r])).collect();
    let mut left: Vec<WeldIndex> =
        (0..layout.welds.len()).filter(|&w| layout.welds[w].candidates().len() > 1).collect();
    if left.len() > REGRET_LIMIT {
        return greedy_from(layout, proxy, plan, times, left, rng, noise);
    }
    while !left.is_empty() {
        let mut pick: Option<(usize, RobotIndex, usize, f64, f64)> = None; // (index in left, robot, pos, cost, regret)
        for (li, &w) in left.iter().enumerate() {
            let mut best = (f64::INFINITY, 0, 0, 0.0);
            let mut second = f64::INFINITY;
            for &r in layout.welds[w].candidates() {
                let (pos, cost) = proxy.cheapest_insertion(r, &plan.sequences[r], w);
                let score = (times[r] + cost) * jitter(&mut rng, noise);
                if score < best.0 {
                    second = best.0;
                    best = (score, r, pos, cost);
                } else if score < second {
                    second = score;
                }
            }
            let regret = second - best.0;
            if pick.is_none_or(|p| regret > p.4) {
                pick = Some((li, best.1, best.2, best.3, regret));
            }
        }
        let Some((li, r, pos, cost, _)) = pick else { break };
        let w = left.swap_remove(li);
        plan.sequences[r].insert(pos, w);
        times[r] += cost;
    }
    plan
}

/// Longest-first greedy: shared welds in decreasing order of their work,
/// each to the robot that would finish earliest with it.
pub fn greedy_balance(layout: &Layout, proxy: &Proxy, rng: Option<&mut GaRng>, noise: f64) -> Plan {
    let plan = fixed_part(layout);
    let times: Vec<f64> = (0..plan.sequences.len()).map(|r| proxy.route_time(r, &plan.sequences[r])).collect();
    let left: Vec<WeldIndex> = (0..layout.welds.len()).filter(|&w| layout.welds[w].candidates().len() > 1).collect();
    greedy_from(layout, proxy, plan, times, left, rng, noise)
}

fn greedy_from(
    layout: &Layout,
    proxy: &Proxy,
    mut plan: Plan,
    mut times: Vec<f64>,
    mut left: Vec<WeldIndex>,
    mut rng: Option<&mut GaRng>,
    noise: f64,
) -> Plan {
    let work =
        |w: WeldIndex| layout.welds[w].candidates().iter().map(|&r| proxy.fixed(r, w)).fold(f64::INFINITY, f64::min);
    left.sort_by(|&a, &b| work(b).total_cmp(&work(a)).then(a.cmp(&b)));
    for w in left {
        let mut best = (f64::INFINITY, 0, 0, 0.0);
        for &r in layout.welds[w].candidates() {
            let (pos, cost) = proxy.cheapest_insertion(r, &plan.sequences[r], w);
            let score = (times[r] + cost) * jitter(&mut rng, noise);
            if score < best.0 {
                best = (score, r, pos, cost);
            }
        }
        plan.sequences[best.1].insert(best.2, w);
        times[best.1] += best.3;
    }
    plan
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::naive::naive_plan;
    use rand::SeedableRng;

    fn example() -> Layout {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.json")).unwrap();
        Layout::from_json_str(&text).unwrap()
    }

    fn proxy_makespan(proxy: &Proxy, plan: &Plan) -> f64 {
        (0..plan.sequences.len()).map(|r| proxy.route_time(r, &plan.sequences[r])).fold(0.0, f64::max)
    }

    #[test]
    fn seeds_are_valid_and_balance_better_than_the_naive_plan() {
        let layout = example();
        let proxy = Proxy::new(&layout);
        let naive = proxy_makespan(&proxy, &naive_plan(&layout));
        let regret = regret_insertion(&layout, &proxy, None, 0.0);
        let greedy = greedy_balance(&layout, &proxy, None, 0.0);
        regret.validate(&layout).unwrap();
        greedy.validate(&layout).unwrap();
        assert!(
            proxy_makespan(&proxy, &regret) <= naive,
            "regret {} vs naive {naive}",
            proxy_makespan(&proxy, &regret)
        );
        assert!(proxy_makespan(&proxy, &greedy) <= naive);
        let mut rng = GaRng::seed_from_u64(3);
        let noisy = regret_insertion(&layout, &proxy, Some(&mut rng), 0.1);
        noisy.validate(&layout).unwrap();
    }
}
