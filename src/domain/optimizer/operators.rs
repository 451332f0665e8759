//! Genetic operators on plans. A chromosome is a [`Plan`]: one weld sequence
//! per robot, where the sequence that holds a shared weld is the robot chosen
//! for it. Every operator maps valid plans to valid plans.

use rand::RngExt;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::proxy::Proxy;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::plan::Plan;

/// The generator every operator draws from.
pub type GaRng = Xoshiro256PlusPlus;

/// The welds with a choice of robot: reachable by more than one and not pinned.
pub fn shared_welds(layout: &Layout) -> Vec<WeldIndex> {
    (0..layout.welds.len()).filter(|&w| layout.welds[w].candidates().len() > 1).collect()
}

/// For each weld, the robot whose sequence holds it.
pub fn assignment(plan: &Plan, welds: usize) -> Vec<RobotIndex> {
    let mut owner = vec![0; welds];
    for (r, seq) in plan.sequences.iter().enumerate() {
        for &w in seq {
            owner[w] = r;
        }
    }
    owner
}

/// A uniformly random plan: each weld on a random allowed robot, in random order.
pub fn random_plan(layout: &Layout, rng: &mut GaRng) -> Plan {
    let mut plan = Plan::empty(layout.robots.len());
    for (w, weld) in layout.welds.iter().enumerate() {
        let c = weld.candidates();
        plan.sequences[c[rng.random_range(0..c.len())]].push(w);
    }
    for seq in &mut plan.sequences {
        shuffle(seq, rng);
    }
    plan
}

/// Fisher–Yates shuffle.
pub fn shuffle<T>(items: &mut [T], rng: &mut GaRng) {
    for i in (1..items.len()).rev() {
        items.swap(i, rng.random_range(0..=i));
    }
}

/// Order crossover generalised to assignments. Each shared weld takes the
/// robot of parent `a` or `b` at random. Then, per robot, a random slice of
/// `a`'s order (restricted to the child's welds) keeps its place, and the
/// remaining welds fill around it in `b`'s order, then in `a`'s.
pub fn order_crossover(layout: &Layout, shared: &[WeldIndex], a: &Plan, b: &Plan, rng: &mut GaRng) -> Plan {
    let n = layout.welds.len();
    let mut owner = assignment(a, n);
    let owner_b = assignment(b, n);
    for &w in shared {
        if rng.random_bool(0.5) {
            owner[w] = owner_b[w];
        }
    }
    let mut placed = vec![false; n];
    let mut child = Plan::empty(layout.robots.len());
    for r in 0..layout.robots.len() {
        let from_a: Vec<WeldIndex> = a.sequences[r].iter().copied().filter(|&w| owner[w] == r).collect();
        let (i, j) = if from_a.is_empty() {
            (0, 0)
        } else {
            let i = rng.random_range(0..from_a.len());
            (i, rng.random_range(i..=from_a.len()))
        };
        for &w in &from_a[i..j] {
            placed[w] = true;
        }
        let mut rest: Vec<WeldIndex> = Vec::new();
        for &w in b.sequences[r].iter().chain(&from_a) {
            if owner[w] == r && !placed[w] {
                placed[w] = true;
                rest.push(w);
            }
        }
        let cut = i.min(rest.len());
        let seq = &mut child.sequences[r];
        seq.extend_from_slice(&rest[..cut]);
        seq.extend_from_slice(&from_a[i..j]);
        seq.extend_from_slice(&rest[cut..]);
    }
    child
}

/// A random robot with at least `min` welds, if any.
fn robot_with(plan: &Plan, min: usize, rng: &mut GaRng) -> Option<RobotIndex> {
    let eligible: Vec<RobotIndex> = (0..plan.sequences.len()).filter(|&r| plan.sequences[r].len() >= min).collect();
    (!eligible.is_empty()).then(|| eligible[rng.random_range(0..eligible.len())])
}

/// Swaps two welds in one robot's sequence.
pub fn swap_mutation(plan: &mut Plan, rng: &mut GaRng) -> bool {
    let Some(r) = robot_with(plan, 2, rng) else { return false };
    let seq = &mut plan.sequences[r];
    let i = rng.random_range(0..seq.len());
    let j = rng.random_range(0..seq.len());
    seq.swap(i, j);
    i != j
}

/// Moves a block of one to three welds to another place in the same sequence.
pub fn insertion_mutation(plan: &mut Plan, rng: &mut GaRng) -> bool {
    let Some(r) = robot_with(plan, 2, rng) else { return false };
    let seq = &mut plan.sequences[r];
    let len = rng.random_range(1..=3usize.min(seq.len() - 1));
    let i = rng.random_range(0..=seq.len() - len);
    let block: Vec<WeldIndex> = seq.drain(i..i + len).collect();
    let j = rng.random_range(0..=seq.len());
    seq.splice(j..j, block);
    i != j
}

/// Reverses a segment of one robot's sequence.
pub fn inversion_mutation(plan: &mut Plan, rng: &mut GaRng) -> bool {
    let Some(r) = robot_with(plan, 2, rng) else { return false };
    let seq = &mut plan.sequences[r];
    let i = rng.random_range(0..seq.len());
    let j = rng.random_range(0..seq.len());
    let (i, j) = (i.min(j), i.max(j));
    seq[i..=j].reverse();
    i != j
}

/// Moves a random shared weld to another robot that may do it, chosen at
/// random, at that robot's cheapest position under the proxy.
pub fn reassignment_mutation(
    layout: &Layout,
    proxy: &Proxy,
    shared: &[WeldIndex],
    plan: &mut Plan,
    rng: &mut GaRng,
) -> bool {
    if shared.is_empty() {
        return false;
    }
    let w = shared[rng.random_range(0..shared.len())];
    let Some(from) = plan.robot_of(w) else { return false };
    let others: Vec<RobotIndex> = layout.welds[w].candidates().iter().copied().filter(|&r| r != from).collect();
    if others.is_empty() {
        return false;
    }
    let to = others[rng.random_range(0..others.len())];
    plan.sequences[from].retain(|&x| x != w);
    let (pos, _) = proxy.cheapest_insertion(to, &plan.sequences[to], w);
    plan.sequences[to].insert(pos, w);
    true
}

/// Applies one mutation drawn at random: swap, insertion, inversion, or
/// (when shared welds exist) reassignment.
pub fn mutate(layout: &Layout, proxy: &Proxy, shared: &[WeldIndex], plan: &mut Plan, rng: &mut GaRng) -> bool {
    let kinds = if shared.is_empty() { 3 } else { 4 };
    match rng.random_range(0..kinds) {
        0 => swap_mutation(plan, rng),
        1 => insertion_mutation(plan, rng),
        2 => inversion_mutation(plan, rng),
        _ => reassignment_mutation(layout, proxy, shared, plan, rng),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use serde_json::json;

    /// Three robots in a row with wide shared bands, a few pinned welds.
    fn layout(seed: u64) -> Layout {
        let mut welds = Vec::new();
        for i in 0..14u64 {
            let x = 100.0 + ((seed.wrapping_mul(31).wrapping_add(i * 977)) % 2800) as f64;
            let y = 100.0 + ((seed.wrapping_mul(17).wrapping_add(i * 613)) % 800) as f64;
            let mut weld = json!({"id": format!("W{i}"), "start": [x, y], "end": [x, y + 50.0]});
            if i % 5 == 0 {
                weld["robot"] = json!(if x < 1000.0 {
                    "R1"
                } else if x < 2000.0 {
                    "R2"
                } else {
                    "R3"
                });
            }
            welds.push(weld);
        }
        Layout::from_value(&json!({
            "table": {"width": 3000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1, "ascend_time": 1, "service_time": 1},
            "interference": {"delta_along": 100, "delta_across": 100},
            "robots": [
                {"id": "R1", "home": [0, 0], "reach": {"min": [0, 0], "max": [1400, 1000]}},
                {"id": "R2", "home": [1500, 0], "reach": {"min": [600, 0], "max": [2400, 1000]}},
                {"id": "R3", "home": [3000, 0], "reach": {"min": [1600, 0], "max": [3000, 1000]}}
            ],
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}]
        }))
        .unwrap()
    }

    proptest! {
        #[test]
        fn operators_keep_every_chromosome_a_valid_plan(seed in any::<u64>(), steps in 1usize..40) {
            let layout = layout(seed % 1000);
            let proxy = Proxy::new(&layout);
            let shared = shared_welds(&layout);
            let mut rng = GaRng::seed_from_u64(seed);
            let mut a = random_plan(&layout, &mut rng);
            let b = random_plan(&layout, &mut rng);
            a.validate(&layout).unwrap();
            for _ in 0..steps {
                let mut child = order_crossover(&layout, &shared, &a, &b, &mut rng);
                prop_assert!(child.validate(&layout).is_ok(), "crossover broke {child:?}");
                mutate(&layout, &proxy, &shared, &mut child, &mut rng);
                prop_assert!(child.validate(&layout).is_ok(), "mutation broke {child:?}");
                a = child;
            }
        }
    }

    #[test]
    fn crossover_of_identical_parents_is_the_parent() {
        let layout = layout(3);
        let shared = shared_welds(&layout);
        let mut rng = GaRng::seed_from_u64(9);
        let a = random_plan(&layout, &mut rng);
        for _ in 0..20 {
            assert_eq!(order_crossover(&layout, &shared, &a, &a, &mut rng), a);
        }
    }

    #[test]
    fn reassignment_moves_a_shared_weld_to_another_robot() {
        let layout = layout(5);
        let proxy = Proxy::new(&layout);
        let shared = shared_welds(&layout);
        assert!(!shared.is_empty());
        let mut rng = GaRng::seed_from_u64(1);
        let before = random_plan(&layout, &mut rng);
        let mut after = before.clone();
        assert!(reassignment_mutation(&layout, &proxy, &shared, &mut after, &mut rng));
        let moved = (0..layout.welds.len()).filter(|&w| before.robot_of(w) != after.robot_of(w)).count();
        assert_eq!(moved, 1);
    }
}
