//! The `generations` table: one row per generation of every job.

use sqlx::FromRow;

pub use crate::domain::optimizer::progress::Generation;

/// The stored form of [`Generation`].
#[derive(FromRow)]
pub(crate) struct Row {
    generation: i64,
    elapsed_s: f64,
    evaluations: i64,
    best_objective: f64,
    best_makespan: f64,
    best_deadlocks: i64,
    mean_objective: f64,
    worst_objective: f64,
    ranked: Option<Vec<u8>>,
    front: Option<Vec<u8>>,
    front_size: Option<i64>,
    hypervolume: Option<f64>,
}

impl From<Row> for Generation {
    fn from(r: Row) -> Generation {
        Generation {
            generation: r.generation.max(0) as u64,
            elapsed_s: r.elapsed_s,
            evaluations: r.evaluations.max(0) as u64,
            best_objective: r.best_objective,
            best_makespan: r.best_makespan,
            best_deadlocks: u32::try_from(r.best_deadlocks).unwrap_or(u32::MAX),
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            ranked: r.ranked.map(|b| decode_f32(&b)),
            front: r.front.map(|b| decode_pairs(&b)),
            front_size: r.front_size.map(|n| u32::try_from(n.max(0)).unwrap_or(u32::MAX)),
            hypervolume: r.hypervolume,
        }
    }
}

/// Packs values as little-endian f32.
pub fn encode_f32(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Unpacks little-endian f32 values; a trailing partial value is ignored.
pub fn decode_f32(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

/// Packs (a, b) pairs as little-endian f64, a then b.
pub fn encode_pairs(pairs: &[[f64; 2]]) -> Vec<u8> {
    pairs.iter().flat_map(|p| p.iter().flat_map(|v| v.to_le_bytes())).collect()
}

/// Unpacks little-endian f64 pairs; a trailing partial pair is ignored.
pub fn decode_pairs(bytes: &[u8]) -> Vec<[f64; 2]> {
    let value = |c: &[u8]| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]));
    bytes.chunks_exact(16).map(|c| [value(&c[..8]), value(&c[8..])]).collect()
}

/// The columns of [`Row`].
macro_rules! generation_columns {
    () => {
        "generation, elapsed_s, evaluations, best_objective, best_makespan, best_deadlocks, \
         mean_objective, worst_objective, ranked, front, front_size, hypervolume"
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_blobs_round_trip() {
        let v = [1.5f32, -2.25, f32::INFINITY, 1e30];
        assert_eq!(decode_f32(&encode_f32(&v)), v);
        assert_eq!(decode_f32(&[0, 0, 128]), Vec::<f32>::new());
    }

    #[test]
    fn f64_pair_blobs_round_trip() {
        let v = [[1.5, -2.25], [f64::INFINITY, 1e300], [0.1 + 0.2, -0.0]];
        assert_eq!(decode_pairs(&encode_pairs(&v)), v);
        assert_eq!(decode_pairs(&[0; 20]), vec![[0.0, 0.0]]);
    }
}
