//! The comparison of two plans of one layout: both summaries and b − a.

use serde::{Deserialize, Serialize};

use super::trace::Summary;

/// A robot's differences, b − a.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobotDifference {
    /// Robot id.
    pub id: String,
    /// Completion time difference, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub completion_time: f64,
    /// Wait time difference, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub wait_time: f64,
    /// Weld count difference.
    pub welds: i64,
}

/// Which of two plans has the lower objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Better {
    /// Plan a.
    A,
    /// Plan b.
    B,
    /// Both have the same objective.
    Tie,
}

/// The differences b − a of two summaries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SummaryDifference {
    /// Makespan difference, s (negative: b is faster).
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub makespan: f64,
    /// Deadlock count difference.
    pub deadlocks: i64,
    /// Objective difference.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub objective: f64,
    /// Total wait difference, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub total_wait: f64,
    /// Per robot, in layout order.
    pub robots: Vec<RobotDifference>,
    /// Which plan has the lower objective.
    pub better: Better,
}

/// Two summaries and their differences.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Comparison {
    /// The summaries of plans a and b.
    pub summaries: Vec<Summary>,
    /// b − a.
    pub differences: SummaryDifference,
}

impl Comparison {
    /// Compares two summaries of the same layout (robots in the same order).
    pub fn new(a: Summary, b: Summary) -> Comparison {
        let robots = a
            .robots
            .iter()
            .zip(&b.robots)
            .map(|(ra, rb)| RobotDifference {
                id: ra.id.clone(),
                completion_time: rb.completion_time - ra.completion_time,
                wait_time: rb.wait_time - ra.wait_time,
                welds: rb.welds as i64 - ra.welds as i64,
            })
            .collect();
        let better = match a.objective.total_cmp(&b.objective) {
            std::cmp::Ordering::Less => Better::A,
            std::cmp::Ordering::Greater => Better::B,
            std::cmp::Ordering::Equal => Better::Tie,
        };
        let differences = SummaryDifference {
            makespan: b.makespan - a.makespan,
            deadlocks: i64::from(b.deadlocks) - i64::from(a.deadlocks),
            objective: b.objective - a.objective,
            total_wait: b.total_wait - a.total_wait,
            robots,
            better,
        };
        Comparison { summaries: vec![a, b], differences }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::trace::RobotSummary;

    fn summary(makespan: f64, deadlocks: u32, waits: [f64; 2]) -> Summary {
        let robots = ["R1", "R2"]
            .iter()
            .zip(waits)
            .map(|(id, w)| RobotSummary { id: id.to_string(), completion_time: makespan, wait_time: w, welds: 2 })
            .collect();
        Summary {
            makespan,
            deadlocks,
            objective: makespan + 1000.0 * f64::from(deadlocks),
            total_wait: waits.iter().sum(),
            robots,
        }
    }

    #[test]
    fn differences_are_b_minus_a_and_the_lower_objective_wins() {
        let c = Comparison::new(summary(10.0, 1, [1.0, 2.0]), summary(12.0, 0, [0.5, 0.0]));
        let d = &c.differences;
        assert_eq!((d.makespan, d.deadlocks, d.objective, d.total_wait), (2.0, -1, -998.0, -2.5));
        assert_eq!(d.robots[0].wait_time, -0.5);
        assert_eq!(d.robots[1].completion_time, 2.0);
        assert_eq!(d.better, Better::B);
        assert_eq!(serde_json::to_value(d).unwrap()["better"], "b");
        let same = Comparison::new(summary(5.0, 0, [0.0, 0.0]), summary(5.0, 0, [0.0, 0.0]));
        assert_eq!(same.differences.better, Better::Tie);
        assert_eq!(Comparison::new(summary(4.0, 0, [0.0; 2]), summary(5.0, 0, [0.0; 2])).differences.better, Better::A);
    }
}
