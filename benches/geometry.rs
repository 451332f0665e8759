//! The simulator's separating-axis test against parry2d-f64's contact query,
//! on the same 1024 random oriented rectangle pairs: `cargo bench --bench geometry`.
//! parry is the oracle (tests/geometry_oracle.rs); this measures whether the
//! hand-written fast path is worth keeping.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use parry2d_f64::math::{Pose, Rotation, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::Cuboid;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

use weldpath::domain::geometry::{INTERFERENCE_EPSILON, Region, Vec2, penetration_depth, regions_interfere};

const PAIRS: usize = 1024;

fn pairs() -> Vec<(Region, Region)> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let region = |rng: &mut Xoshiro256PlusPlus| {
        let axis = Vec2::UNIT_X.rotated_deg(rng.random_range(-180.0..180.0));
        let center = Vec2::new(rng.random_range(0.0..3000.0), rng.random_range(0.0..3000.0));
        Region::stationary(center, axis, rng.random_range(50.0..900.0), rng.random_range(50.0..400.0))
    };
    (0..PAIRS).map(|_| (region(&mut rng), region(&mut rng))).collect()
}

fn parry(r: &Region) -> (Pose, Cuboid) {
    let pose =
        Pose::from_parts(Vector::new(r.center.x, r.center.y), Rotation::from_cos_sin_unchecked(r.axis.x, r.axis.y));
    (pose, Cuboid::new(Vector::new(r.half_along, r.half_across)))
}

fn geometry(c: &mut Criterion) {
    let pairs = pairs();
    let shapes: Vec<_> = pairs.iter().map(|(a, b)| (parry(a), parry(b))).collect();
    let mut group = c.benchmark_group("interference test, 1024 pairs");
    group.throughput(Throughput::Elements(PAIRS as u64));
    group.bench_function("SAT regions_interfere", |b| {
        b.iter(|| pairs.iter().filter(|(a, b)| regions_interfere(black_box(a), black_box(b))).count())
    });
    group.bench_function("SAT penetration_depth", |b| {
        b.iter(|| pairs.iter().map(|(a, b)| penetration_depth(black_box(a), black_box(b))).sum::<f64>())
    });
    group.bench_function("parry contact (from Region)", |b| {
        b.iter(|| {
            pairs
                .iter()
                .filter(|(a, b)| {
                    let ((pa, sa), (pb, sb)) = (parry(black_box(a)), parry(black_box(b)));
                    query::contact(&pa, &sa, &pb, &sb, 0.0)
                        .ok()
                        .flatten()
                        .is_some_and(|c| -c.dist > INTERFERENCE_EPSILON)
                })
                .count()
        })
    });
    group.bench_function("parry contact (prebuilt shapes)", |b| {
        b.iter(|| {
            shapes
                .iter()
                .filter(|((pa, sa), (pb, sb))| {
                    query::contact(black_box(pa), sa, black_box(pb), sb, 0.0)
                        .ok()
                        .flatten()
                        .is_some_and(|c| -c.dist > INTERFERENCE_EPSILON)
                })
                .count()
        })
    });
    group.bench_function("parry intersection_test (prebuilt shapes)", |b| {
        b.iter(|| {
            shapes
                .iter()
                .filter(|((pa, sa), (pb, sb))| {
                    query::intersection_test(black_box(pa), sa, black_box(pb), sb).is_ok_and(|i| i.intersecting)
                })
                .count()
        })
    });
    group.finish();
}

criterion_group!(benches, geometry);
criterion_main!(benches);
