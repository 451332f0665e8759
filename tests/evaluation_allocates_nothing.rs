//! The evaluation mode allocates nothing per call after warm-up, proved with
//! a counting global allocator.

mod support;

use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator};

/// Counts every allocation and reallocation made by this test binary.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: AllocLayout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: AllocLayout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: AllocLayout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn evaluate_allocates_nothing_after_warm_up() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.json")).unwrap();
    let layout = Layout::from_json_str(&text).unwrap();
    let plan_text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.plan.json")).unwrap();
    let plan = Plan::from_json_str(&layout, &plan_text).unwrap();
    let others: Vec<Plan> = (0..20).map(|s| support::random_plan(&layout, s)).collect();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    // Warm-up grows the buffers to the largest plan.
    for p in others.iter().chain([&plan]) {
        sim.evaluate(p).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut deadlocks = 0;
    for _ in 0..5 {
        for p in others.iter().chain([&plan]) {
            deadlocks += sim.evaluate(p).unwrap().deadlocks;
        }
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "evaluate allocated {} times", after - before);
    // The plans really exercise the interference machinery.
    assert!(deadlocks > 0);
}
