//! The simulator's start queue: each robot's pending start, handed out in
//! (time, insertion number) order.
//!
//! A robot has at most one pending start, and a new one is only ever queued
//! for the robot just handed out, so the queue offers "look at the first" and
//! "re-queue or drop the first" (one sift of a binary heap) instead of a
//! general push and pop. Two layouts give the same order, since keys are
//! unique: the binary heap, whose cost grows with log n, and the compact array
//! scanned for its minimum that the simulator used before, whose cost grows
//! with n. Measured with callgrind (README, "The simulator at scale"), the heap
//! takes fewer instructions from 10 robots up and the same wall time at 10, so
//! it is the default; the scan stays as the reference the property tests
//! compare the heap with.

use super::layout::RobotIndex;

/// Which layout a queue uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QueueKind {
    /// Scan every robot's slot for the minimum: the reference.
    Scan,
    /// A binary min-heap of the pending starts.
    #[default]
    Heap,
}

/// (time, insertion number) packed into one integer: times are never
/// negative, so their IEEE bits order like their values.
#[inline]
fn key(t: f64, order: u64) -> u128 {
    (u128::from(t.to_bits()) << 64) | u128::from(order)
}

/// The pending starts of every robot.
#[derive(Debug)]
pub struct StartQueue {
    kind: QueueKind,
    /// Each robot's pending start time, +∞ when it has none.
    pending: Vec<f64>,
    /// Each robot's key (the scan reads these; the heap keeps its own).
    keys: Vec<u128>,
    /// The heap: (key, robot), smallest key first.
    heap: Vec<(u128, RobotIndex)>,
    /// The robot handed out by the last [`StartQueue::first`] (scan only).
    first: RobotIndex,
}

impl Clone for StartQueue {
    fn clone(&self) -> StartQueue {
        StartQueue {
            kind: self.kind,
            pending: self.pending.clone(),
            keys: self.keys.clone(),
            heap: self.heap.clone(),
            first: self.first,
        }
    }

    /// Copies `source` into the buffers already allocated.
    fn clone_from(&mut self, source: &StartQueue) {
        self.kind = source.kind;
        self.pending.clone_from(&source.pending);
        self.keys.clone_from(&source.keys);
        self.heap.clone_from(&source.heap);
        self.first = source.first;
    }
}

impl StartQueue {
    /// An empty queue for `robots` robots of the given layout.
    pub fn new(robots: usize, kind: QueueKind) -> StartQueue {
        StartQueue {
            kind,
            pending: vec![f64::INFINITY; robots],
            keys: vec![u128::MAX; robots],
            heap: Vec::with_capacity(if kind == QueueKind::Heap { robots } else { 0 }),
            first: 0,
        }
    }

    /// Empties the queue.
    pub fn clear(&mut self) {
        self.pending.fill(f64::INFINITY);
        self.keys.fill(u128::MAX);
        self.heap.clear();
    }

    /// Queues robot `r`, which has no pending start, at `t` with insertion number `order`.
    pub fn push(&mut self, r: RobotIndex, t: f64, order: u64) {
        debug_assert!(self.pending[r] == f64::INFINITY);
        self.pending[r] = t;
        let k = key(t, order);
        self.keys[r] = k;
        if self.kind == QueueKind::Heap {
            self.heap.push((k, r));
            self.sift_up(self.heap.len() - 1);
        }
    }

    /// The robot with the smallest (time, insertion number) and its time,
    /// left in the queue until [`StartQueue::requeue_first`] or
    /// [`StartQueue::drop_first`].
    #[inline]
    pub fn first(&mut self) -> Option<(RobotIndex, f64)> {
        match self.kind {
            QueueKind::Scan => {
                // A branch-free minimum over the packed keys.
                let mut best = 0;
                let mut min = u128::MAX;
                for (r, &k) in self.keys.iter().enumerate() {
                    if k < min {
                        best = r;
                        min = k;
                    }
                }
                if min == u128::MAX {
                    return None;
                }
                self.first = best;
                Some((best, self.pending[best]))
            }
            QueueKind::Heap => self.heap.first().map(|&(_, r)| (r, self.pending[r])),
        }
    }

    /// The pending start time of robot `r`, +∞ when it has none. During the
    /// handling of the first robot, its own value is stale: never ask for it.
    #[inline]
    pub fn pending(&self, r: RobotIndex) -> f64 {
        self.pending[r]
    }

    /// The insertion number of robot `r`'s pending start, if it has one.
    /// Not on the hot path: the heap is searched.
    pub fn order(&self, r: RobotIndex) -> Option<u64> {
        if self.pending[r] == f64::INFINITY {
            return None;
        }
        let k = match self.kind {
            QueueKind::Scan => self.keys[r],
            QueueKind::Heap => self.heap.iter().find(|&&(_, m)| m == r)?.0,
        };
        Some((k & u128::from(u64::MAX)) as u64)
    }

    /// Re-queues the first robot at `t` with insertion number `order`.
    #[inline(always)]
    pub fn requeue_first(&mut self, t: f64, order: u64) {
        let k = key(t, order);
        match self.kind {
            QueueKind::Scan => {
                self.pending[self.first] = t;
                self.keys[self.first] = k;
            }
            QueueKind::Heap => {
                let r = self.heap[0].1;
                self.pending[r] = t;
                self.heap[0].0 = k;
                self.sift_down(0);
            }
        }
    }

    /// Removes the first robot: it has no more starts.
    #[inline]
    pub fn drop_first(&mut self) {
        match self.kind {
            QueueKind::Scan => {
                self.pending[self.first] = f64::INFINITY;
                self.keys[self.first] = u128::MAX;
            }
            QueueKind::Heap => {
                let r = self.heap[0].1;
                self.pending[r] = f64::INFINITY;
                let last = self.heap.len() - 1;
                self.heap.swap(0, last);
                self.heap.pop();
                if !self.heap.is_empty() {
                    self.sift_down(0);
                }
            }
        }
    }

    fn sift_up(&mut self, mut i: usize) {
        let item = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / 2;
            if self.heap[parent].0 <= item.0 {
                break;
            }
            self.heap[i] = self.heap[parent];
            i = parent;
        }
        self.heap[i] = item;
    }

    #[inline]
    fn sift_down(&mut self, mut i: usize) {
        let n = self.heap.len();
        let item = self.heap[i];
        loop {
            let left = 2 * i + 1;
            if left >= n {
                break;
            }
            let right = left + 1;
            let child = if right < n && self.heap[right].0 < self.heap[left].0 { right } else { left };
            if item.0 <= self.heap[child].0 {
                break;
            }
            self.heap[i] = self.heap[child];
            i = child;
        }
        self.heap[i] = item;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives both layouts with the same deterministic operations and checks
    /// that they hand out the same robots at the same times as a sorted model.
    #[test]
    fn both_layouts_hand_out_the_model_order() {
        for robots in [1, 2, 3, 7, 16, 17, 60, 200] {
            let mut state: u64 = 0x9e37_79b9_7f4a_7c15 ^ robots as u64;
            let mut next = |m: u64| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (state >> 33) % m
            };
            let mut queues = [StartQueue::new(robots, QueueKind::Scan), StartQueue::new(robots, QueueKind::Heap)];
            let mut model: Vec<(f64, u64, RobotIndex)> = Vec::new();
            let mut order = 0;
            for r in 0..robots {
                // Equal times are common: they must be ordered by insertion.
                let t = next(5) as f64;
                model.push((t, order, r));
                queues.iter_mut().for_each(|q| q.push(r, t, order));
                order += 1;
            }
            let mut handed = 0;
            loop {
                model.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let expected = model.first().map(|&(t, _, r)| (r, t));
                for q in &mut queues {
                    assert_eq!(q.first(), expected, "{robots} robots, step {handed}");
                }
                let Some((r, t)) = expected else { break };
                handed += 1;
                if next(4) == 0 || handed > 40 * robots {
                    model.remove(0);
                    queues.iter_mut().for_each(|q| q.drop_first());
                } else {
                    let later = t + next(3) as f64;
                    model[0] = (later, order, r);
                    queues.iter_mut().for_each(|q| q.requeue_first(later, order));
                    order += 1;
                }
                for q in &queues {
                    for &(t, _, r) in &model {
                        assert_eq!(q.pending(r), t);
                    }
                }
            }
            assert!(handed >= robots);
            for q in &mut queues {
                q.clear();
                assert_eq!(q.first(), None);
            }
        }
    }
}
