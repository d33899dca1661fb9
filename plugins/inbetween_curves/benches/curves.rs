//! Benchmarks against bevy_math and kurbo on the same 20,000 seeded random cubics (see BENCHMARKS.md).
//!
//! Before the timings, prints (stderr) the accuracy of our and kurbo's arc length and inverse arc length against a
//! high-order reference (8-point Gauss-Legendre on 1,024 equal pieces, f64).

use std::hint::black_box;
use std::time::Instant;

use bevy_math::Vec2;
use bevy_math::cubic_splines::CubicSegment;
use criterion::{Criterion, Throughput, criterion_group};
use inbetween_curves::arclen::{arclen_range, arclen_reference};
use inbetween_curves::prelude::*;
use kurbo::{ParamCurve as _, ParamCurveArclen as _};

const N: usize = 20_000;
const ACC: f64 = 1e-6;

struct Rng(u64);
impl Rng {
    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
    fn point(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }
}

/// 20,000 cubics with control points uniform in the unit square (seed 42).
fn cubics() -> Vec<CubicBez> {
    let mut rng = Rng(42);
    (0..N)
        .map(|_| CubicBez::new(rng.point(), rng.point(), rng.point(), rng.point()))
        .collect()
}

fn to_kurbo(c: &CubicBez) -> kurbo::CubicBez {
    let p = |v: Vec2| kurbo::Point::new(v.x as f64, v.y as f64);
    kurbo::CubicBez::new(p(c.p0), p(c.p1), p(c.p2), p(c.p3))
}

/// Query fractions of the length, one per curve.
fn fractions() -> Vec<f64> {
    let mut rng = Rng(7);
    (0..N).map(|_| rng.next_f32() as f64).collect()
}

fn stats(mut errs: Vec<f64>) -> (f64, f64) {
    errs.sort_by(f64::total_cmp);
    let max = errs.last().copied().unwrap_or(0.0);
    let p99 = errs[(errs.len() * 99) / 100];
    (max, p99)
}

fn accuracy_report() {
    let cs = cubics();
    let ks: Vec<_> = cs.iter().map(to_kurbo).collect();
    let fr = fractions();
    let t0 = Instant::now();
    let refs: Vec<f64> = cs.iter().map(|c| arclen_reference(c, 1024)).collect();
    eprintln!(
        "[accuracy] reference lengths for {N} cubics in {:.2?}",
        t0.elapsed()
    );
    // Cross-check the reference against kurbo at 1e-12.
    let cross = cs
        .iter()
        .zip(&ks)
        .zip(&refs)
        .map(|((_, k), r)| (k.arclen(1e-12) - r).abs() / r)
        .fold(0.0, f64::max);
    eprintln!("[accuracy] reference vs kurbo arclen(1e-12): max rel diff {cross:.2e}");
    let ours = stats(
        cs.iter()
            .zip(&refs)
            .map(|(c, r)| (c.arclen(ACC) - r).abs() / r)
            .collect(),
    );
    let theirs = stats(
        ks.iter()
            .zip(&refs)
            .map(|(k, r)| (k.arclen(ACC) - r).abs() / r)
            .collect(),
    );
    eprintln!(
        "[accuracy] arclen(1e-6) rel error: ours max {:.2e} p99 {:.2e}; kurbo max {:.2e} p99 {:.2e}",
        ours.0, ours.1, theirs.0, theirs.1
    );
    // Inverse: error = |L(0, t) - s| / L with L(0, t) from the adaptive quadrature at 1e-12.
    let inv_err =
        |c: &CubicBez, t: f64, s: f64, len: f64| (arclen_range(c, 0.0, t, 1e-12) - s).abs() / len;
    let ours = stats(
        cs.iter()
            .zip(&refs)
            .zip(&fr)
            .map(|((c, &l), &f)| inv_err(c, c.inv_arclen(f * l, ACC) as f64, f * l, l))
            .collect(),
    );
    let theirs = stats(
        cs.iter()
            .zip(&ks)
            .zip(&refs)
            .zip(&fr)
            .map(|(((c, k), &l), &f)| inv_err(c, k.inv_arclen(f * l, ACC), f * l, l))
            .collect(),
    );
    eprintln!(
        "[accuracy] inv_arclen(1e-6) error / length: ours max {:.2e} p99 {:.2e}; kurbo max {:.2e} p99 {:.2e}",
        ours.0, ours.1, theirs.0, theirs.1
    );
    // Table inverse, one table per curve.
    let tables: Vec<ConstantSpeed> = cs
        .iter()
        .map(|c| ConstantSpeed::new(Path2::from_segments(vec![*c]).expect("finite"), ACC))
        .collect();
    let table = stats(
        cs.iter()
            .zip(&tables)
            .zip(&refs)
            .zip(&fr)
            .map(|(((c, tb), &l), &f)| inv_err(c, tb.param_at(f * l).t as f64, f * l, l))
            .collect(),
    );
    let pieces: usize = tables.iter().map(|t| t.table().piece_count()).sum();
    eprintln!(
        "[accuracy] ArcLengthTable(1e-6) param_at error / length: max {:.2e} p99 {:.2e} ({:.1} pieces per curve)",
        table.0,
        table.1,
        pieces as f64 / N as f64
    );
    // The 1,000-segment path.
    let path = catmull_rom_path();
    let even = ConstantSpeed::new(path.clone(), ACC);
    let mut worst = 0.0f64;
    for i in 0..=10_000 {
        let s = even.length() * i as f64 / 10_000.0;
        let p = even.param_at(s);
        let seg_len =
            even.table().segment_start(p.segment + 1) - even.table().segment_start(p.segment);
        let back = even.table().segment_start(p.segment)
            + arclen_range(path.segment(p.segment), 0.0, p.t as f64, 1e-12);
        worst = worst.max((back - s).abs() / seg_len.max(1e-300));
    }
    eprintln!(
        "[accuracy] 1000-segment Catmull-Rom: max error / segment length {worst:.2e}, {} pieces",
        even.table().piece_count()
    );
}

fn catmull_rom_path() -> Path2 {
    let mut rng = Rng(1234);
    let pts: Vec<Vec2> = (0..1001)
        .map(|i| Vec2::new(i as f32, 0.0) + rng.point() * 3.0)
        .collect();
    Path2::from_points(PathKind::CatmullRom(CatmullRomParam::Uniform), &pts).expect("finite")
}

fn bench_eval(c: &mut Criterion) {
    let cs = cubics();
    let bevy: Vec<CubicSegment<Vec2>> = cs
        .iter()
        .map(|c| CubicSegment::new_bezier(c.points()))
        .collect();
    let polys: Vec<CubicPoly> = cs.iter().map(CubicBez::to_poly).collect();
    let ks: Vec<_> = cs.iter().map(to_kurbo).collect();
    let ts: Vec<f32> = fractions().iter().map(|&f| f as f32).collect();
    let mut g = c.benchmark_group("eval");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("bevy_math CubicSegment::position", |b| {
        b.iter(|| {
            bevy.iter()
                .zip(&ts)
                .fold(Vec2::ZERO, |acc, (s, &t)| acc + s.position(black_box(t)))
        })
    });
    g.bench_function("ours CubicPoly::eval", |b| {
        b.iter(|| {
            polys
                .iter()
                .zip(&ts)
                .fold(Vec2::ZERO, |acc, (s, &t)| acc + s.eval(black_box(t)))
        })
    });
    g.bench_function("ours CubicBez::eval (Bernstein)", |b| {
        b.iter(|| {
            cs.iter()
                .zip(&ts)
                .fold(Vec2::ZERO, |acc, (s, &t)| acc + s.eval(black_box(t)))
        })
    });
    g.bench_function("ours CubicBez::eval_de_casteljau", |b| {
        b.iter(|| {
            cs.iter().zip(&ts).fold(Vec2::ZERO, |acc, (s, &t)| {
                acc + s.eval_de_casteljau(black_box(t))
            })
        })
    });
    g.bench_function("kurbo CubicBez::eval", |b| {
        b.iter(|| {
            ks.iter()
                .zip(&ts)
                .fold(0.0, |acc, (s, &t)| acc + s.eval(black_box(t as f64)).x)
        })
    });
    g.finish();
}

fn bench_arclen(c: &mut Criterion) {
    let cs = cubics();
    let ks: Vec<_> = cs.iter().map(to_kurbo).collect();
    let mut g = c.benchmark_group("arclen 1e-6");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("ours arclen", |b| {
        b.iter(|| cs.iter().map(|c| c.arclen(black_box(ACC))).sum::<f64>())
    });
    g.bench_function("kurbo arclen", |b| {
        b.iter(|| ks.iter().map(|k| k.arclen(black_box(ACC))).sum::<f64>())
    });
    g.finish();
}

fn bench_inv(c: &mut Criterion) {
    let cs = cubics();
    let ks: Vec<_> = cs.iter().map(to_kurbo).collect();
    let fr = fractions();
    let ss: Vec<f64> = cs
        .iter()
        .zip(&fr)
        .map(|(c, f)| f * c.arclen(1e-9))
        .collect();
    let tables: Vec<ConstantSpeed> = cs
        .iter()
        .map(|c| ConstantSpeed::new(Path2::from_segments(vec![*c]).expect("finite"), ACC))
        .collect();
    let mut g = c.benchmark_group("inv_arclen 1e-6");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("ours inv_arclen (one-shot)", |b| {
        b.iter(|| {
            cs.iter()
                .zip(&ss)
                .map(|(c, &s)| c.inv_arclen(black_box(s), ACC))
                .sum::<f32>()
        })
    });
    g.bench_function("ours ArcLengthTable::param_at (prebuilt)", |b| {
        b.iter(|| {
            tables
                .iter()
                .zip(&ss)
                .map(|(t, &s)| t.param_at(black_box(s)).t)
                .sum::<f32>()
        })
    });
    g.bench_function("ours table build + param_at", |b| {
        b.iter(|| {
            cs.iter()
                .zip(&ss)
                .map(|(c, &s)| {
                    ArcLengthTable::new(&Path2::from_segments(vec![*c]).expect("finite"), ACC)
                        .param_at(black_box(s))
                        .t
                })
                .sum::<f32>()
        })
    });
    g.bench_function("kurbo inv_arclen", |b| {
        b.iter(|| {
            ks.iter()
                .zip(&ss)
                .map(|(k, &s)| k.inv_arclen(black_box(s), ACC))
                .sum::<f64>()
        })
    });
    g.finish();
}

fn bench_constant_speed(c: &mut Criterion) {
    let path = catmull_rom_path();
    let mut g = c.benchmark_group("constant speed 1000-segment Catmull-Rom");
    g.bench_function("set-up ConstantSpeed::new", |b| {
        b.iter(|| ConstantSpeed::new(black_box(path.clone()), ACC))
    });
    let even = ConstantSpeed::new(path.clone(), ACC);
    const M: usize = 100_000;
    let step = even.length() / M as f64;
    g.throughput(Throughput::Elements(M as u64));
    g.bench_function("sample, in order", |b| {
        b.iter(|| {
            (0..M).fold(Vec2::ZERO, |acc, i| {
                acc + even.sample(black_box(i as f64 * step))
            })
        })
    });
    let mut rng = Rng(99);
    let random: Vec<f64> = (0..M)
        .map(|_| rng.next_f32() as f64 * even.length())
        .collect();
    g.bench_function("sample, random order", |b| {
        b.iter(|| {
            random
                .iter()
                .fold(Vec2::ZERO, |acc, &s| acc + even.sample(black_box(s)))
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_eval,
    bench_arclen,
    bench_inv,
    bench_constant_speed
);

fn main() {
    accuracy_report();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
