//! Helpers shared by the integration tests: random small layouts and plans.
#![allow(dead_code)]

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::{Value, json};
use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;

/// A random small layout: 2–4 robots with overlapping reaches on a
/// 2000 × 1000 table, 1–9 welds (some spots), random margins and times.
/// `interference` switches the interference model.
pub fn random_layout(seed: u64, interference: bool) -> Layout {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let n = rng.random_range(2..=4usize);
    let width = 2000.0;
    let band = rng.random_range(100.0..600.0);
    let cell = width / n as f64;
    let mut robots = Vec::new();
    for r in 0..n {
        let min_x = (r as f64 * cell - band).max(0.0);
        let max_x = ((r + 1) as f64 * cell + band).min(width);
        let home = [rng.random_range(min_x..max_x), rng.random_range(0.0..1000.0f64)];
        let mut robot = json!({
            "id": format!("R{}", r + 1),
            "home": home,
            "reach": {"min": [min_x, 0.0], "max": [max_x, 1000.0]},
            "return_home": rng.random_bool(0.3),
        });
        if rng.random_bool(0.4) {
            robot["service_position"] = json!([rng.random_range(min_x..max_x), rng.random_range(0.0..1000.0)]);
        }
        if rng.random_bool(0.3) {
            robot["travel_speed"] = json!(rng.random_range(50.0..400.0));
        }
        robots.push(robot);
    }
    let welds_n = rng.random_range(1..=9usize);
    let mut welds = Vec::new();
    for w in 0..welds_n {
        let r = rng.random_range(0..n);
        let min_x = (r as f64 * cell - band).max(0.0);
        let max_x = ((r + 1) as f64 * cell + band).min(width);
        let start = [rng.random_range(min_x..max_x), rng.random_range(0.0..1000.0)];
        let end =
            if rng.random_bool(0.2) { start } else { [rng.random_range(min_x..max_x), rng.random_range(0.0..1000.0)] };
        welds.push(json!({"id": format!("W{w}"), "start": start, "end": end}));
    }
    let mut t = || if rng.random_bool(0.2) { 0.0 } else { rng.random_range(0.1..5.0) };
    let defaults = json!({
        "travel_speed": 200, "weld_speed": 20,
        "descend_time": t(), "sense_time": t(), "ascend_time": t(), "service_time": t()
    });
    let d1 = rng.random_range(0.0..250.0);
    let d2 = rng.random_range(0.0..250.0);
    let doc: Value = json!({
        "table": {"width": width, "height": 1000},
        "defaults": defaults,
        "interference": {"enabled": interference, "delta_along": d1, "delta_across": d2},
        "robots": robots,
        "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}]
    });
    Layout::from_value(&doc).expect("generated layouts are valid")
}

/// A random valid plan: each weld on a random allowed robot, in random order.
pub fn random_plan(layout: &Layout, seed: u64) -> Plan {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut plan = Plan::empty(layout.robots.len());
    for (w, weld) in layout.welds.iter().enumerate() {
        let c = weld.candidates();
        plan.sequences[c[rng.random_range(0..c.len())]].push(w);
    }
    for seq in &mut plan.sequences {
        for i in (1..seq.len()).rev() {
            seq.swap(i, rng.random_range(0..=i));
        }
    }
    plan
}

/// `plan` changed a little, as a search would: a swap, a move or a reversal
/// within one robot's sequence, or one weld handed to another robot that may
/// do it, at a random position.
pub fn mutated_plan(layout: &Layout, plan: &Plan, seed: u64) -> Plan {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x2545_f491_4f6c_dd1d);
    let mut child = plan.clone();
    let busy: Vec<usize> = (0..child.sequences.len()).filter(|&r| !child.sequences[r].is_empty()).collect();
    if busy.is_empty() {
        return child;
    }
    let r = busy[rng.random_range(0..busy.len())];
    let n = child.sequences[r].len();
    let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
    match rng.random_range(0..4u8) {
        0 => child.sequences[r].swap(i, j),
        1 => {
            let w = child.sequences[r].remove(i);
            child.sequences[r].insert(j, w);
        }
        2 => child.sequences[r][i.min(j)..=i.max(j)].reverse(),
        _ => {
            let w = child.sequences[r][i];
            let others: Vec<usize> = layout.welds[w].candidates().iter().copied().filter(|&o| o != r).collect();
            if !others.is_empty() {
                child.sequences[r].remove(i);
                let o = others[rng.random_range(0..others.len())];
                let at = rng.random_range(0..=child.sequences[o].len());
                child.sequences[o].insert(at, w);
            }
        }
    }
    child
}
