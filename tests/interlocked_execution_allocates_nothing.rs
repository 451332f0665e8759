//! Interlocked execution allocates nothing per run after warm-up, proved
//! with a counting global allocator.

use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use weldpath::domain::interlock::{DependencyGraph, Executor};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::Distribution;
use weldpath::domain::plan::Plan;
use weldpath::domain::robust::monte_carlo::{Perturbation, factor};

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
fn interlocked_execution_allocates_nothing_after_warm_up() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).unwrap();
    let layout = Layout::from_json_str(&read("trans-panel.json")).unwrap();
    let plan = Plan::from_json_str(&layout, &read("trans-panel.best.plan.json")).unwrap();
    let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
    let p = Perturbation { distribution: Distribution::Uniform, amount: 0.3 };
    let mut executor = Executor::new();
    executor.run(&graph, &mut |_, _| 1.0).unwrap();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut waits = 0.0;
    for scenario in 0..50 {
        waits += executor.run(&graph, &mut |r, m| factor(p, 2, scenario, r, m)).unwrap().total_wait;
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "the executor allocated {} times", after - before);
    // The scenarios really make robots wait for their interlocks.
    assert!(waits > 0.0);
}
