//! Ruin and recreate around one weld: SISR-style string removal
//! (Christiaens & Vanden Berghe, "Slack induction by string removals", 2020)
//! from the sequences that hold the welds nearest to a seed weld, then
//! regret-2 reinsertion on the interference-free proxy, where a shared weld
//! may land on any robot that may do it.
//!
//! The caller picks the seed on the bottleneck robot, so the strings come
//! from it and from the robots whose areas overlap it: the welds nearest to
//! one of its welds are its own and its neighbours'.

use rand::RngExt;
use rand::distr::Bernoulli;

use super::operators::GaRng;
use super::proxy::{Legs, Proxy};
use crate::domain::geometry::distance;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::plan::Plan;

/// How many nearest welds each weld keeps in its list.
const NEAREST: usize = 64;
/// Longest string removed from one sequence.
const MAX_STRING: usize = 10;
/// Weight of the part of a robot's new proxy time above the level of the
/// ruined robots, against the travel an insertion adds: the objective is
/// the makespan, so a robot pushed above the others pays for it.
const OVERLOAD: f64 = 2.0;
/// Probability that recreate skips a position (SISR's blinks).
const BLINK: f64 = 0.01;

/// The nearest-weld lists of a layout, for string removal.
#[derive(Debug, Clone)]
pub struct Ruin {
    /// `near[w]`: up to [`NEAREST`] other welds, nearest first (by the
    /// distance between weld midpoints, ties by index).
    near: Vec<Vec<WeldIndex>>,
}

/// Where a removed weld would go best on one robot.
#[derive(Debug, Clone, Copy)]
struct Slot {
    robot: RobotIndex,
    position: usize,
    /// Proxy time the insertion adds.
    added: f64,
    /// `added` plus the overload penalty: what regret compares.
    score: f64,
}

impl Ruin {
    /// The lists for `layout`.
    pub fn new(layout: &Layout) -> Ruin {
        let mid: Vec<_> = layout.welds.iter().map(|w| w.start.lerp(w.end, 0.5)).collect();
        let near = (0..mid.len())
            .map(|w| {
                let mut others: Vec<(f64, WeldIndex)> =
                    (0..mid.len()).filter(|&o| o != w).map(|o| (distance(mid[w], mid[o]), o)).collect();
                let k = NEAREST.min(others.len());
                if k < others.len() {
                    others.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    others.truncate(k);
                }
                others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                others.into_iter().map(|(_, o)| o).collect()
            })
            .collect();
        Ruin { near }
    }

    /// Removes strings of consecutive welds from `plan`: one through `seed`,
    /// then through the nearest welds whose sequences are not yet ruined,
    /// about `average` welds in all. Puts the removed welds in `removed`, and
    /// the ruined robots in `touched`.
    #[allow(clippy::too_many_arguments)]
    pub fn ruin(
        &self,
        plan: &mut Plan,
        owner: &[RobotIndex],
        seed: WeldIndex,
        average: usize,
        removed: &mut Vec<WeldIndex>,
        touched: &mut Vec<RobotIndex>,
        rng: &mut GaRng,
    ) {
        removed.clear();
        touched.clear();
        let welds: usize = plan.sequences.iter().map(Vec::len).sum();
        let busy = plan.sequences.iter().filter(|s| !s.is_empty()).count().max(1);
        let longest = MAX_STRING.min(welds / busy).max(1);
        let most_strings = (4.0 * average as f64 / (1.0 + longest as f64) - 1.0).max(1.0);
        let strings = rng.random_range(1.0..most_strings + 1.0) as usize;
        for &w in std::iter::once(&seed).chain(&self.near[seed]) {
            if touched.len() >= strings {
                break;
            }
            let r = owner[w];
            if touched.contains(&r) {
                continue;
            }
            let seq = &mut plan.sequences[r];
            let Some(at) = seq.iter().position(|&x| x == w) else { continue };
            let len = rng.random_range(1..=longest.min(seq.len()));
            // A window of `len` welds that holds position `at`.
            let lo = at.saturating_sub(len - 1);
            let hi = at.min(seq.len() - len);
            let start = rng.random_range(lo..=hi);
            removed.extend(seq.drain(start..start + len));
            touched.push(r);
        }
    }

    /// Reinserts `removed` (leaving it empty) into `plan` by regret-2 on the
    /// proxy: each round inserts the weld whose best robot beats its second
    /// best by the most (a weld with one robot first), at its best position
    /// there. `touched` gains the robots that receive welds.
    #[allow(clippy::too_many_arguments)]
    pub fn recreate(
        &self,
        layout: &Layout,
        proxy: &Proxy,
        plan: &mut Plan,
        removed: &mut Vec<WeldIndex>,
        touched: &mut Vec<RobotIndex>,
        work: &mut Recreation,
        rng: &mut GaRng,
    ) {
        let blink = Bernoulli::new(BLINK).expect("BLINK is a probability");
        let robots = plan.sequences.len();
        work.reset(robots);
        let level = touched.iter().map(|&r| work.robot(proxy, plan, r).0).fold(0.0, f64::max);
        // Best slot per (removed weld, candidate robot), refreshed when that robot changes.
        if work.slots.len() < removed.len() {
            work.slots.resize_with(removed.len(), Vec::new);
        }
        for (i, &w) in removed.iter().enumerate() {
            let mut slots = std::mem::take(&mut work.slots[i]);
            slots.clear();
            for &r in layout.welds[w].candidates() {
                let (time, legs) = work.robot(proxy, plan, r);
                slots.push(best_slot(proxy, plan, legs, r, w, time, level, blink, rng));
            }
            work.slots[i] = slots;
        }
        let mut live = removed.len();
        while live > 0 {
            let mut pick = 0;
            let mut pick_key = (f64::NEG_INFINITY, f64::INFINITY);
            for (i, s) in work.slots[..live].iter().enumerate() {
                let (first, second) = two_best(s);
                let regret = second.map_or(f64::INFINITY, |b| b.score - first.score);
                // Largest regret, then the cheapest best insertion.
                if regret > pick_key.0 || (regret == pick_key.0 && first.score < pick_key.1) {
                    pick = i;
                    pick_key = (regret, first.score);
                }
            }
            let w = removed.swap_remove(pick);
            let (slot, _) = two_best(&work.slots[pick]);
            // As `swap_remove`, keeping the removed list for its buffer.
            work.slots.swap(pick, live - 1);
            live -= 1;
            let r = slot.robot;
            plan.sequences[r].insert(slot.position, w);
            proxy.legs_after_insertion(r, &plan.sequences[r], slot.position, &mut work.legs[r]);
            work.times[r] += slot.added;
            if !touched.contains(&r) {
                touched.push(r);
            }
            for (i, s) in work.slots[..live].iter_mut().enumerate() {
                for c in s.iter_mut().filter(|c| c.robot == r) {
                    *c = best_slot(proxy, plan, &work.legs[r], r, removed[i], work.times[r], level, blink, rng);
                }
            }
        }
    }
}

/// Working memory of [`Ruin::recreate`], kept from call to call.
#[derive(Debug, Default)]
pub struct Recreation {
    /// Each robot's proxy time and legs, current where `fresh`.
    times: Vec<f64>,
    legs: Vec<Legs>,
    fresh: Vec<bool>,
    /// The best slots of each weld still to insert; buffers beyond them are kept for reuse.
    slots: Vec<Vec<Slot>>,
}

impl Recreation {
    /// Forgets the last plan, for one with `robots` robots.
    fn reset(&mut self, robots: usize) {
        self.times.resize(robots, 0.0);
        self.fresh.clear();
        self.fresh.resize(robots, false);
        self.legs.resize_with(robots, Legs::default);
    }

    /// Robot `r`'s proxy time and legs in `plan`, computed the first time
    /// they are asked for.
    fn robot(&mut self, proxy: &Proxy, plan: &Plan, r: RobotIndex) -> (f64, &Legs) {
        if !self.fresh[r] {
            let seq = &plan.sequences[r];
            proxy.legs(r, seq, &mut self.legs[r]);
            self.times[r] = proxy.route_time_from_legs(r, seq, &self.legs[r]);
            self.fresh[r] = true;
        }
        (self.times[r], &self.legs[r])
    }
}

/// The best and second-best slots (by score, ties by robot order).
fn two_best(slots: &[Slot]) -> (Slot, Option<Slot>) {
    let mut first = slots[0];
    let mut second: Option<Slot> = None;
    for &s in &slots[1..] {
        if s.score < first.score {
            second = Some(first);
            first = s;
        } else if second.is_none_or(|b| s.score < b.score) {
            second = Some(s);
        }
    }
    (first, second)
}

/// The cheapest position of `w` on robot `r` (whose proxy time is `time` and
/// whose legs are `legs`), skipping each position with probability [`BLINK`].
/// A robot that leaves every weld from its service position pays the same at
/// every position after the first ([`Insertion::front_and_later`]): it takes
/// the front when that is cheaper, else a later position drawn uniformly.
/// (The first of equal costs would leave the pick to the rounding of each
/// position's sum, which favours the early ones.)
///
/// [`Insertion::front_and_later`]: super::proxy::Insertion::front_and_later
#[allow(clippy::too_many_arguments)]
fn best_slot(
    proxy: &Proxy,
    plan: &Plan,
    legs: &Legs,
    r: RobotIndex,
    w: WeldIndex,
    time: f64,
    level: f64,
    blink: Bernoulli,
    rng: &mut GaRng,
) -> Slot {
    let seq = &plan.sequences[r];
    let blinks = seq.len() > 1;
    let insertion = proxy.insertion(r, seq, legs, w);
    let mut best = match insertion.front_and_later() {
        Some((front, later)) if front < later => (0, front),
        Some((_, later)) => (rng.random_range(1..=seq.len()), later),
        None => insertion.cheapest(|| blinks && rng.sample(blink)),
    };
    if !best.1.is_finite() {
        best = proxy.cheapest_insertion(r, seq, w);
    }
    let over = (time + best.1 - level).max(0.0);
    Slot { robot: r, position: best.0, added: best.1, score: best.1 + OVERLOAD * over }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::examples::example;
    use crate::domain::optimizer::operators::{assignment, random_plan};
    use rand::SeedableRng;

    #[test]
    fn ruin_and_recreate_keep_the_plan_valid_and_touch_only_what_they_say() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let mut rng = GaRng::seed_from_u64(4);
        let (mut touched, mut removed, mut work) = (Vec::new(), Vec::new(), Recreation::default());
        for round in 0..200 {
            let base = if round % 2 == 0 { naive.clone() } else { random_plan(&layout, &mut rng) };
            let owner = assignment(&base, layout.welds.len());
            let mut plan = base.clone();
            let seed = rng.random_range(0..layout.welds.len());
            ruin.ruin(&mut plan, &owner, seed, 10, &mut removed, &mut touched, &mut rng);
            assert!(!removed.is_empty() && removed.contains(&seed) || touched.is_empty());
            let ruined = touched.clone();
            for &w in &removed {
                assert!(ruined.contains(&owner[w]), "weld {w} came from an unruined robot");
            }
            ruin.recreate(&layout, &proxy, &mut plan, &mut removed, &mut touched, &mut work, &mut rng);
            assert!(removed.is_empty());
            plan.validate(&layout).unwrap();
            for r in 0..layout.robots.len() {
                if !touched.contains(&r) {
                    assert_eq!(plan.sequences[r], base.sequences[r], "robot {r} changed untouched");
                }
            }
        }
    }

    /// Regret-2 reinsertion as first written: every slot from
    /// `Proxy::insertion_cost`, every buffer new. The kept legs and buffers
    /// of `Ruin::recreate` must not change a single choice or random draw.
    fn recreate_from_scratch(
        layout: &Layout,
        proxy: &Proxy,
        plan: &mut Plan,
        mut removed: Vec<WeldIndex>,
        touched: &mut Vec<RobotIndex>,
        rng: &mut GaRng,
    ) {
        let slot = |plan: &Plan, r: RobotIndex, w: WeldIndex, time: f64, level: f64, rng: &mut GaRng| {
            let seq = &plan.sequences[r];
            let mut best = (0, f64::INFINITY);
            if proxy.leaves_from_service(r) && !seq.is_empty() {
                let front = proxy.insertion_cost(r, seq, 0, w);
                let later = proxy.edge(r, Some(seq[0]), w) + proxy.fixed(r, w);
                best = if front < later { (0, front) } else { (rng.random_range(1..=seq.len()), later) };
            } else {
                for i in 0..=seq.len() {
                    if seq.len() > 1 && rng.random_bool(BLINK) {
                        continue;
                    }
                    let c = proxy.insertion_cost(r, seq, i, w);
                    if c < best.1 {
                        best = (i, c);
                    }
                }
            }
            if !best.1.is_finite() {
                best = proxy.cheapest_insertion(r, seq, w);
            }
            let over = (time + best.1 - level).max(0.0);
            Slot { robot: r, position: best.0, added: best.1, score: best.1 + OVERLOAD * over }
        };
        let mut times: Vec<f64> = (0..plan.sequences.len()).map(|r| proxy.route_time(r, &plan.sequences[r])).collect();
        let level = touched.iter().map(|&r| times[r]).fold(0.0, f64::max);
        let mut slots: Vec<Vec<Slot>> = removed
            .iter()
            .map(|&w| layout.welds[w].candidates().iter().map(|&r| slot(plan, r, w, times[r], level, rng)).collect())
            .collect();
        while !removed.is_empty() {
            let mut pick = (0, f64::NEG_INFINITY, f64::INFINITY);
            for (i, s) in slots.iter().enumerate() {
                let (first, second) = two_best(s);
                let regret = second.map_or(f64::INFINITY, |b| b.score - first.score);
                if regret > pick.1 || (regret == pick.1 && first.score < pick.2) {
                    pick = (i, regret, first.score);
                }
            }
            let w = removed.swap_remove(pick.0);
            let (best, _) = two_best(&slots.swap_remove(pick.0));
            plan.sequences[best.robot].insert(best.position, w);
            times[best.robot] += best.added;
            if !touched.contains(&best.robot) {
                touched.push(best.robot);
            }
            for (i, s) in slots.iter_mut().enumerate() {
                for c in s.iter_mut().filter(|c| c.robot == best.robot) {
                    *c = slot(plan, best.robot, removed[i], times[best.robot], level, rng);
                }
            }
        }
    }

    #[test]
    fn recreate_chooses_exactly_as_from_scratch() {
        // trans-panel's robots leave every weld from a service position; the
        // second layout's do not, so every leg there depends on both welds.
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut bare = layout.clone();
        for (r, robot) in bare.robots.iter_mut().enumerate() {
            robot.service_position = None;
            robot.return_home = r % 3 != 0;
        }
        for layout in [layout, bare] {
            let proxy = Proxy::new(&layout);
            let ruin = Ruin::new(&layout);
            let mut rng = GaRng::seed_from_u64(11);
            let (mut touched, mut removed, mut work) = (Vec::new(), Vec::new(), Recreation::default());
            for round in 0..300 {
                let base = if round % 3 == 0 { naive.clone() } else { random_plan(&layout, &mut rng) };
                let owner = assignment(&base, layout.welds.len());
                let mut plan = base.clone();
                let seed = rng.random_range(0..layout.welds.len());
                ruin.ruin(&mut plan, &owner, seed, 2 + round % 20, &mut removed, &mut touched, &mut rng);
                let (mut want, mut want_touched, mut want_rng) = (plan.clone(), touched.clone(), rng.clone());
                recreate_from_scratch(&layout, &proxy, &mut want, removed.clone(), &mut want_touched, &mut want_rng);
                ruin.recreate(&layout, &proxy, &mut plan, &mut removed, &mut touched, &mut work, &mut rng);
                assert_eq!(plan, want, "round {round}");
                assert_eq!(touched, want_touched, "round {round}");
                assert_eq!(rng, want_rng, "round {round}: another sequence of random draws");
            }
        }
    }

    /// Every position after the first costs a robot that leaves each weld
    /// from its service position the same, so the best slot there must be
    /// spread over those positions, not left to the rounding of each
    /// position's sum (which picked one position nearly every time).
    #[test]
    fn equal_later_positions_are_drawn_uniformly() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let blink = Bernoulli::new(BLINK).unwrap();
        let mut rng = GaRng::seed_from_u64(3);
        let mut tried = 0;
        for r in 0..layout.robots.len() {
            let mut plan = naive.clone();
            if plan.sequences[r].len() < 6 {
                continue;
            }
            let w = plan.sequences[r].remove(2);
            let seq = &plan.sequences[r];
            let mut legs = Legs::default();
            proxy.legs(r, seq, &mut legs);
            let Some((front, later)) = proxy.insertion(r, seq, &legs, w).front_and_later() else {
                panic!("robot {r} leaves its welds from a service position")
            };
            if front < later {
                continue;
            }
            tried += 1;
            let time = proxy.route_time(r, seq);
            let draws = 200 * seq.len();
            let mut chosen = vec![0usize; seq.len() + 1];
            for _ in 0..draws {
                let slot = best_slot(&proxy, &plan, &legs, r, w, time, time, blink, &mut rng);
                assert!((slot.added - later).abs() <= 1e-9 * later, "robot {r}: {} vs {later}", slot.added);
                chosen[slot.position] += 1;
            }
            assert_eq!(chosen[0], 0, "robot {r}: the front costs more");
            // 200 draws expected at each later position.
            assert!(chosen[1..].iter().all(|&n| (120..=300).contains(&n)), "robot {r}: {chosen:?}");
        }
        assert!(tried >= 3, "only {tried} robots had a later position as cheap as the front");
    }

    #[test]
    fn nearest_lists_are_sorted_by_distance() {
        let (layout, _) = example("trans-panel.json", "trans-panel.plan.json");
        let ruin = Ruin::new(&layout);
        let mid = |w: usize| layout.welds[w].start.lerp(layout.welds[w].end, 0.5);
        for w in 0..layout.welds.len() {
            let d: Vec<f64> = ruin.near[w].iter().map(|&o| distance(mid(w), mid(o))).collect();
            assert!(d.windows(2).all(|p| p[0] <= p[1]));
            assert!(!ruin.near[w].contains(&w));
            assert_eq!(ruin.near[w].len(), NEAREST.min(layout.welds.len() - 1));
        }
    }

    #[test]
    fn recreate_puts_removed_welds_back_on_the_shortest_route_of_a_line() {
        // One robot at the origin, welds on a line: every route that visits
        // them out and back is shortest, and cheapest insertion finds one.
        use crate::domain::optimizer::local_search::tests::tsp_layout;
        let points: Vec<(f64, f64)> = (1..=8).map(|i| (100.0 * i as f64, 0.0)).collect();
        let layout = tsp_layout(&points, 1);
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let line = Plan { sequences: vec![(0..8).collect()] };
        let best = proxy.route_time(0, &line.sequences[0]);
        let (mut touched, mut removed, mut work) = (Vec::new(), Vec::new(), Recreation::default());
        for seed in 0..20 {
            let mut rng = GaRng::seed_from_u64(seed);
            let owner = assignment(&line, 8);
            let mut plan = line.clone();
            ruin.ruin(&mut plan, &owner, (seed % 8) as usize, 4, &mut removed, &mut touched, &mut rng);
            assert!(!removed.is_empty() && plan.sequences[0].len() + removed.len() == 8);
            ruin.recreate(&layout, &proxy, &mut plan, &mut removed, &mut touched, &mut work, &mut rng);
            plan.validate(&layout).unwrap();
            let got = proxy.route_time(0, &plan.sequences[0]);
            assert!((got - best).abs() < 1e-9, "seed {seed}: {got} vs {best}, {:?}", plan.sequences[0]);
        }
    }
}
