//! The simulator's start queue: each robot's pending start, handed out in
//! (time, insertion number) order.
//!
//! A robot has at most one pending start, and a new one is only ever queued
//! for the robot just handed out, so the queue offers "look at the first" and
//! "re-queue or drop the first" (one sift of a binary heap) instead of a
//! general push and pop. Two layouts give the same order, since keys are
//! unique: the binary heap, whose cost grows with log n, and the compact array
//! scanned for its minimum that the simulator used before, whose cost grows
//! with n. Measured with callgrind (docs/simulator-at-scale-log.md), the heap
//! takes fewer instructions from 10 robots up and the same wall time at 10, so
//! it is the default; the scan stays as the reference the property tests
//! compare the heap with. A heap entry is one 16-byte integer, the key with
//! the robot in its lowest bits, so a sift moves and compares one word pair.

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

/// Bits that hold any robot index of `robots` robots (0 for one robot).
fn robot_bits(robots: usize) -> u32 {
    usize::BITS - robots.saturating_sub(1).leading_zeros()
}

/// The pending starts of every robot.
#[derive(Debug)]
pub struct StartQueue {
    kind: QueueKind,
    /// Each robot's pending start time, +∞ when it has none.
    pending: Vec<f64>,
    /// Each robot's key (the scan reads these; the heap keeps its own).
    keys: Vec<u128>,
    /// The heap of the robots' keys with the robot in their lowest
    /// `robot_bits` bits ([`StartQueue::entry`]), smallest first.
    heap: Vec<u128>,
    /// Bits that hold a robot index in a heap entry, and the mask of them.
    robot_bits: u32,
    robot_mask: u64,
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
            robot_bits: self.robot_bits,
            robot_mask: self.robot_mask,
            first: self.first,
        }
    }

    /// Copies `source` into the buffers already allocated.
    fn clone_from(&mut self, source: &StartQueue) {
        self.kind = source.kind;
        self.pending.clone_from(&source.pending);
        self.keys.clone_from(&source.keys);
        self.heap.clone_from(&source.heap);
        self.robot_bits = source.robot_bits;
        self.robot_mask = source.robot_mask;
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
            robot_bits: robot_bits(robots),
            robot_mask: (1u64 << robot_bits(robots)) - 1,
            first: 0,
        }
    }

    /// The largest insertion number a queue for `robots` robots can hold:
    /// a heap entry keeps the robot below the insertion number, in the low
    /// 64 bits of its key. The simulator's event limit stays below it.
    pub fn max_order(robots: usize) -> u64 {
        u64::MAX >> robot_bits(robots)
    }

    /// Robot `r`'s heap entry: its key with the insertion number shifted up
    /// to make room for `r`. Insertion numbers are unique, so entries order
    /// like keys, and one 16-byte entry carries the robot as well.
    #[inline(always)]
    fn entry(&self, t: f64, order: u64, r: RobotIndex) -> u128 {
        debug_assert!(order <= u64::MAX >> self.robot_bits);
        (u128::from(t.to_bits()) << 64) | u128::from(order << self.robot_bits) | r as u128
    }

    /// The robot and time of a heap entry.
    #[inline(always)]
    fn robot_and_time(&self, entry: u128) -> (RobotIndex, f64) {
        ((entry as u64 & self.robot_mask) as RobotIndex, f64::from_bits((entry >> 64) as u64))
    }

    /// The bytes the queue's buffers take.
    pub fn footprint(&self) -> usize {
        self.pending.len() * size_of::<f64>() + (self.keys.len() + self.heap.capacity()) * size_of::<u128>()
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
            self.heap.push(self.entry(t, order, r));
            self.sift_up(self.heap.len() - 1);
        }
    }

    /// The robot with the smallest (time, insertion number) and its time,
    /// left in the queue until [`StartQueue::requeue_first`] or
    /// [`StartQueue::drop_first`].
    #[inline]
    pub fn first(&mut self) -> Option<(RobotIndex, f64)> {
        // A scanned queue keeps its heap empty, so a heap's first entry is
        // the answer without asking which layout this is.
        if let Some(&e) = self.heap.first() {
            return Some(self.robot_and_time(e));
        }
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
            QueueKind::Heap => None,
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
            QueueKind::Heap => {
                let e = *self.heap.iter().find(|&&e| self.robot_and_time(e).0 == r)?;
                return Some(e as u64 >> self.robot_bits);
            }
        };
        Some(k as u64)
    }

    /// Re-queues the first robot, `r`, at `t` with insertion number `order`.
    #[inline(always)]
    pub fn requeue_first(&mut self, r: RobotIndex, t: f64, order: u64) {
        match self.kind {
            QueueKind::Scan => {
                debug_assert_eq!(r, self.first);
                self.pending[r] = t;
                self.keys[r] = key(t, order);
            }
            QueueKind::Heap => {
                debug_assert_eq!(r, self.robot_and_time(self.heap[0]).0);
                self.pending[r] = t;
                let e = self.entry(t, order, r);
                sift_down(&mut self.heap, e);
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
                let (r, _) = self.robot_and_time(self.heap[0]);
                self.pending[r] = f64::INFINITY;
                if let Some(last) = self.heap.pop()
                    && !self.heap.is_empty()
                {
                    sift_down(&mut self.heap, last);
                }
            }
        }
    }

    fn sift_up(&mut self, mut i: usize) {
        let item = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / 2;
            if self.heap[parent] <= item {
                break;
            }
            self.heap[i] = self.heap[parent];
            i = parent;
        }
        self.heap[i] = item;
    }
}

/// Puts `item` at the root of the non-empty `heap` in place of its first
/// entry and sifts it down.
#[inline(always)]
fn sift_down(heap: &mut [u128], item: u128) {
    let n = heap.len();
    let mut i = 0;
    loop {
        let left = 2 * i + 1;
        let Some(&l) = heap.get(left) else { break };
        let (child, c) = match heap.get(left + 1) {
            Some(&r) if r < l => (left + 1, r),
            _ => (left, l),
        };
        if item <= c {
            break;
        }
        heap[i] = c;
        i = child;
    }
    debug_assert!(i < n);
    heap[i] = item;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A heap entry keeps the robot below the insertion number: the largest
    /// robot and the largest insertion number of a queue survive, and ties in
    /// time still go by insertion number, not by robot.
    #[test]
    fn heap_entries_keep_robot_and_insertion_number_apart() {
        for robots in [1usize, 2, 10, 60, 64, 65, 100_000] {
            let max = StartQueue::max_order(robots);
            let mut q = StartQueue::new(robots, QueueKind::Heap);
            let last = robots - 1;
            q.push(last, 2.5, max);
            assert_eq!(q.first(), Some((last, 2.5)));
            assert_eq!(q.order(last), Some(max));
            if robots > 1 {
                // Same time, smaller insertion number, smaller robot: first.
                q.push(0, 2.5, max - 1);
                assert_eq!(q.first(), Some((0, 2.5)));
                assert_eq!(q.order(0), Some(max - 1));
                q.drop_first();
                assert_eq!(q.first(), Some((last, 2.5)));
                // Same time, larger insertion number: after, whatever the robot.
                q.requeue_first(last, 2.5, 0);
                q.push(0, 2.5, 1);
                assert_eq!(q.first(), Some((last, 2.5)));
            }
        }
        assert_eq!(StartQueue::max_order(1), u64::MAX);
        assert_eq!(StartQueue::max_order(10), u64::MAX >> 4);
        assert_eq!(StartQueue::max_order(64), u64::MAX >> 6);
        assert_eq!(StartQueue::max_order(65), u64::MAX >> 7);
    }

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
                    queues.iter_mut().for_each(|q| q.requeue_first(r, later, order));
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
