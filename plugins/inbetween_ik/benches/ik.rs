//! IK benchmarks, against `rebirth-ik` in the same run.
//!
//! Run: `cargo bench -p inbetween_ik --bench ik`. The solve statistics (mean iterations, converged
//! share) are printed to stderr before each group is timed.
//!
//! 1. `cold_10_links`: 10 unit links along +x, tolerance 1e-3, at most 100 iterations, 100,000
//!    seeded targets uniform in the disk of radius 0.95 of the reach; every solve starts from the
//!    straight rest pose. One criterion iteration solves all 100,000 targets.
//! 2. `warm_tracking_10_links`: the same chain follows a smooth path (100,000 steps), each solve
//!    starting from the previous pose.
//! 3. `methods`: FABRIK, Jacobian transpose and damped least squares on 3, 10 and 50 links and a
//!    5-effector tree, cold from the rest pose, 1,000 seeded targets, same tolerance and cap.
//! 4. `crowd`: 100,000 ten-link chains, each frame every chain solved once towards a moving target.
//! 5. `rates` (statistics only, not timed): random chains of 2 to 50 links (lengths 0.1..2.0, one
//!    in five with a link longer than all the others together), tolerance 1e-3 of the reach, cap
//!    100, cold from the generated pose; targets uniform in the reachable annulus, and within 0.01%
//!    of full reach (half just inside, half just outside). Converged share and mean iterations,
//!    ours and rebirth-ik's.
//!
//! Times are the benchmark thread's CPU time (`/proc/thread-self/schedstat`), not wall time, because
//! other builds run on this 2-core machine at the same time.

use bevy::math::Vec2;
use core::f32::consts::PI;
use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use inbetween_ik::prelude::*;
use rebirth_ik::Vec3 as RVec3;
use std::hint::black_box;
use std::time::{Duration, Instant};

const TOL: f32 = 1e-3;

/// Time this thread spent on a CPU, from `/proc/thread-self/schedstat` (Linux), in nanoseconds.
fn cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Runs `f` `iters` times and returns the CPU time this thread used (wall time if the kernel
/// doesn't report it). Other builds share this machine; CPU time doesn't count the time the
/// benchmark waits for a core.
fn on_cpu(iters: u64, mut f: impl FnMut()) -> Duration {
    let wall = Instant::now();
    let start = cpu_ns();
    for _ in 0..iters {
        f();
    }
    match (start, cpu_ns()) {
        (Some(a), Some(b)) if b > a => Duration::from_nanos(b - a),
        _ => wall.elapsed(),
    }
}
const MAX_IT: u32 = 100;
const TARGETS: usize = 100_000;

/// SplitMix64: seeded, portable, no dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
    fn in_disk(&mut self, r: f32) -> Vec2 {
        let rho = r * self.next().sqrt();
        let a = self.next() * 2.0 * PI;
        Vec2::new(rho * a.cos(), rho * a.sin())
    }
}

fn disk_targets(n: usize, radius: f32, seed: u64) -> Vec<Vec2> {
    let mut rng = Rng(seed);
    (0..n).map(|_| rng.in_disk(radius)).collect()
}

fn straight(links: usize) -> Vec<Vec2> {
    (0..=links).map(|i| Vec2::new(i as f32, 0.0)).collect()
}

fn r3(v: Vec2) -> RVec3 {
    RVec3::new(v.x, v.y, 0.0)
}

/// A smooth path inside the reach of 10 unit links: radius 3..8, about 0.05 units per step.
fn smooth_path(n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|k| {
            let t = k as f32 * 0.01;
            let r = 5.5 + 2.5 * (0.37 * t).sin();
            let a = t + 0.5 * (0.23 * t).sin();
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect()
}

#[derive(Default)]
struct Stats {
    solves: u64,
    iterations: u64,
    converged: u64,
}

impl Stats {
    fn add(&mut self, iterations: u32, converged: bool) {
        self.solves += 1;
        self.iterations += iterations as u64;
        self.converged += converged as u64;
    }
    fn report(&self, what: &str) {
        eprintln!(
            "stats {what}: {} solves, mean iterations {:.3}, converged {:.2}%",
            self.solves,
            self.iterations as f64 / self.solves.max(1) as f64,
            100.0 * self.converged as f64 / self.solves.max(1) as f64
        );
    }
}

fn bench_cold(c: &mut Criterion) {
    let targets = disk_targets(TARGETS, 9.5, 0x1e4b_2026);
    let rest = straight(10);
    let lengths = [1.0f32; 10];
    let rest3: Vec<RVec3> = rest.iter().map(|p| r3(*p)).collect();

    let mut ours = Stats::default();
    let mut theirs = Stats::default();
    let mut sk_stats = Stats::default();
    let mut ws = IkWorkspace::new();
    let params = SolveParams {
        tolerance: TOL,
        max_iterations: MAX_IT,
        ..SolveParams::default()
    };
    let sk_rest = Skeleton::chain_from_points(&rest);
    for t in &targets {
        let mut p = rest.clone();
        let o = solve_points(&mut p, &lengths, *t, TOL, MAX_IT);
        ours.add(o.iterations(), o.is_converged());
        let mut p3 = rest3.clone();
        let r = rebirth_ik::solve_chain(&mut p3, &lengths, r3(*t), MAX_IT, TOL);
        theirs.add(r.iterations, r.error <= TOL);
        let mut sk = sk_rest.clone();
        let o = solve(
            &mut sk,
            &[Target::new(10, *t)],
            IkSolver::Fabrik,
            &params,
            &mut ws,
        );
        sk_stats.add(o.iterations(), o.is_converged());
    }
    ours.report("cold_10_links/inbetween_ik::solve_points");
    for finish in [0.0f32, 0.02, 0.05, 0.1, 0.2, 0.5] {
        let mut st = Stats::default();
        for t in &targets {
            let mut p = rest.clone();
            let o = solve_points_with(&mut p, &lengths, *t, TOL, MAX_IT, finish);
            st.add(o.iterations(), o.is_converged());
        }
        st.report(&format!(
            "cold_10_links/inbetween_ik::solve_points_with(finish {finish})"
        ));
    }
    theirs.report("cold_10_links/rebirth_ik::solve_chain");
    sk_stats.report("cold_10_links/inbetween_ik::solve(Skeleton, Fabrik)");

    let mut g = c.benchmark_group("cold_10_links");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(TARGETS as u64));
    g.bench_function("inbetween_ik::solve_points", |b| {
        let mut p = rest.clone();
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                for t in &targets {
                    p.copy_from_slice(&rest);
                    black_box(solve_points(&mut p, &lengths, black_box(*t), TOL, MAX_IT));
                }
            })
        });
    });
    g.bench_function(
        "inbetween_ik::solve_points_with(finish 0, plain FABRIK)",
        |b| {
            let mut p = rest.clone();
            b.iter_custom(|iters| {
                on_cpu(iters, || {
                    for t in &targets {
                        p.copy_from_slice(&rest);
                        black_box(solve_points_with(
                            &mut p,
                            &lengths,
                            black_box(*t),
                            TOL,
                            MAX_IT,
                            0.0,
                        ));
                    }
                })
            });
        },
    );
    g.bench_function("rebirth_ik::solve_chain", |b| {
        let mut p = rest3.clone();
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                for t in &targets {
                    p.copy_from_slice(&rest3);
                    black_box(rebirth_ik::solve_chain(
                        &mut p,
                        &lengths,
                        black_box(r3(*t)),
                        MAX_IT,
                        TOL,
                    ));
                }
            })
        });
    });
    g.bench_function("inbetween_ik::solve(Skeleton,Fabrik)", |b| {
        let mut sk = sk_rest.clone();
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                for t in &targets {
                    sk.clone_from(&sk_rest);
                    black_box(solve(
                        &mut sk,
                        &[Target::new(10, black_box(*t))],
                        IkSolver::Fabrik,
                        &params,
                        &mut ws,
                    ));
                }
            })
        });
    });
    g.finish();
}

fn bench_warm(c: &mut Criterion) {
    let path = smooth_path(TARGETS);
    let lengths = [1.0f32; 10];
    // Start on the path, solved.
    let mut start = straight(10);
    solve_points(&mut start, &lengths, path[0], TOL, 1000);
    let start3: Vec<RVec3> = start.iter().map(|p| r3(*p)).collect();

    let (mut ours, mut theirs) = (Stats::default(), Stats::default());
    let mut p = start.clone();
    let mut p3 = start3.clone();
    for t in &path {
        let o = solve_points(&mut p, &lengths, *t, TOL, MAX_IT);
        ours.add(o.iterations(), o.is_converged());
        let r = rebirth_ik::solve_chain(&mut p3, &lengths, r3(*t), MAX_IT, TOL);
        theirs.add(r.iterations, r.error <= TOL);
    }
    ours.report("warm_tracking_10_links/inbetween_ik::solve_points");
    theirs.report("warm_tracking_10_links/rebirth_ik::solve_chain");

    let mut g = c.benchmark_group("warm_tracking_10_links");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(TARGETS as u64));
    g.bench_function("inbetween_ik::solve_points", |b| {
        let mut p = start.clone();
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                p.copy_from_slice(&start);
                for t in &path {
                    black_box(solve_points(&mut p, &lengths, black_box(*t), TOL, MAX_IT));
                }
            })
        });
    });
    g.bench_function("rebirth_ik::solve_chain", |b| {
        let mut p = start3.clone();
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                p.copy_from_slice(&start3);
                for t in &path {
                    black_box(rebirth_ik::solve_chain(
                        &mut p,
                        &lengths,
                        black_box(r3(*t)),
                        MAX_IT,
                        TOL,
                    ));
                }
            })
        });
    });
    g.finish();
}

/// A 2D humanoid: hip root, three spine links, neck and head, two arms from the top of the spine,
/// two legs from the hip: 5 effectors (head, hands, feet).
fn humanoid() -> (Skeleton, Vec<usize>) {
    let mut s = Skeleton::new(Vec2::ZERO, 0.0, 0.0, JointKind::default());
    let add =
        |s: &mut Skeleton, p: usize, o: Vec2| s.add(p, o, 0.0, JointKind::default()).unwrap_or(p);
    let mut spine = 0;
    for _ in 0..3 {
        spine = add(&mut s, spine, Vec2::new(0.0, 0.3));
    }
    let neck = add(&mut s, spine, Vec2::new(0.0, 0.2));
    let head = add(&mut s, neck, Vec2::new(0.0, 0.2));
    let limb = |s: &mut Skeleton, from: usize, dir: Vec2| {
        let mut n = from;
        for _ in 0..3 {
            n = add(s, n, dir * 0.35);
        }
        n
    };
    let la = limb(&mut s, spine, Vec2::new(-1.0, 0.0));
    let ra = limb(&mut s, spine, Vec2::new(1.0, 0.0));
    let ll = limb(&mut s, 0, Vec2::new(-0.2, -1.0).normalize());
    let rl = limb(&mut s, 0, Vec2::new(0.2, -1.0).normalize());
    (s, vec![head, la, ra, ll, rl])
}

fn bench_methods(c: &mut Criterion) {
    const N: usize = 1000;
    let params = SolveParams {
        tolerance: TOL,
        max_iterations: MAX_IT,
        ..SolveParams::default()
    };
    let methods = [
        ("fabrik", IkSolver::Fabrik),
        ("jacobian_transpose", IkSolver::JacobianTranspose),
        ("damped_least_squares", IkSolver::DampedLeastSquares),
    ];
    let mut cases: Vec<(String, Skeleton, Vec<Vec<Target>>)> = Vec::new();
    for links in [3usize, 10, 50] {
        let sk = Skeleton::straight_chain(Vec2::ZERO, links, 1.0);
        let sets = disk_targets(N, 0.95 * links as f32, 0xc0ffee + links as u64)
            .into_iter()
            .map(|t| vec![Target::new(links, t)])
            .collect();
        cases.push((format!("chain_{links}"), sk, sets));
    }
    {
        // Targets that can all be reached at once: the effector positions of a random pose
        // (every joint turned by up to 0.5 rad from the rest pose).
        let (sk, effectors) = humanoid();
        let mut rng = Rng(0x7eee);
        let sets = (0..N)
            .map(|_| {
                let mut posed = sk.clone();
                for n in posed.nodes_mut() {
                    n.angle += (rng.next() - 0.5) * 1.0;
                }
                let p = posed.positions();
                effectors.iter().map(|&e| Target::new(e, p[e])).collect()
            })
            .collect();
        cases.push(("tree_5_effectors".to_string(), sk, sets));
    }
    let mut g = c.benchmark_group("methods");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(N as u64));
    let mut ws = IkWorkspace::new();
    for (name, rest, sets) in &cases {
        for (mname, m) in methods {
            let mut st = Stats::default();
            let mut sk = rest.clone();
            for set in sets {
                sk.clone_from(rest);
                let o = solve(&mut sk, set, m, &params, &mut ws);
                st.add(o.iterations(), o.is_converged());
            }
            st.report(&format!("methods/{mname}/{name}"));
            g.bench_with_input(BenchmarkId::new(mname, name), sets, |b, sets| {
                let mut sk = rest.clone();
                b.iter_custom(|iters| {
                    on_cpu(iters, || {
                        for set in sets {
                            sk.clone_from(rest);
                            black_box(solve(&mut sk, black_box(set), m, &params, &mut ws));
                        }
                    })
                });
            });
        }
    }
    g.finish();
}

fn bench_crowd(c: &mut Criterion) {
    const CHAINS: usize = 100_000;
    const P: usize = 11;
    let lengths = [1.0f32; 10];
    let mut rng = Rng(0xc20d);
    let bases: Vec<Vec2> = (0..CHAINS).map(|_| rng.in_disk(1000.0)).collect();
    let phase: Vec<f32> = (0..CHAINS).map(|_| rng.next() * 100.0).collect();
    let target = |i: usize, frame: u32| {
        let t = phase[i] + frame as f32 * 0.016;
        let r = 5.5 + 2.5 * (0.37 * t).sin();
        bases[i] + Vec2::new(r * t.cos(), r * t.sin())
    };
    let mut points: Vec<Vec2> = Vec::with_capacity(CHAINS * P);
    for b in &bases {
        points.extend((0..P).map(|k| *b + Vec2::new(k as f32, 0.0)));
    }
    // Settle every chain on its first target.
    for (i, chain) in points.chunks_exact_mut(P).enumerate() {
        solve_points(chain, &lengths, target(i, 0), TOL, 1000);
    }
    let mut points3: Vec<RVec3> = points.iter().map(|p| r3(*p)).collect();
    let mut st = Stats::default();
    {
        let mut p = points.clone();
        for frame in 1..4 {
            for (i, chain) in p.chunks_exact_mut(P).enumerate() {
                let o = solve_points(chain, &lengths, target(i, frame), TOL, MAX_IT);
                st.add(o.iterations(), o.is_converged());
            }
        }
    }
    st.report("crowd/inbetween_ik::solve_points (frames 1-3)");
    let targets_for = |frame: u32| -> Vec<Vec2> { (0..CHAINS).map(|i| target(i, frame)).collect() };
    // Frames 0..8 played forwards then backwards, so that consecutive frames are always adjacent.
    let frames: Vec<Vec<Vec2>> = (0..9).map(targets_for).collect();
    let frame_at = |f: usize| {
        let k = f % 16;
        if k < 8 { k + 1 } else { 15 - k }
    };

    let mut g = c.benchmark_group("crowd_100k_10_link_chains");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(CHAINS as u64));
    g.bench_function("inbetween_ik::solve_points", |b| {
        let mut f = 0;
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                let ts = &frames[frame_at(f)];
                f += 1;
                for (chain, t) in points.chunks_exact_mut(P).zip(ts) {
                    black_box(solve_points(chain, &lengths, *t, TOL, MAX_IT));
                }
            })
        });
    });
    g.bench_function("rebirth_ik::solve_chain", |b| {
        let mut f = 0;
        b.iter_custom(|iters| {
            on_cpu(iters, || {
                let ts = &frames[frame_at(f)];
                f += 1;
                for (chain, t) in points3.chunks_exact_mut(P).zip(ts) {
                    black_box(rebirth_ik::solve_chain(
                        chain,
                        &lengths,
                        r3(*t),
                        MAX_IT,
                        TOL,
                    ));
                }
            })
        });
    });
    g.finish();
}

/// A random chain for `rates`: its start pose and lengths (see the module docs).
fn random_chain(rng: &mut Rng) -> (Vec<Vec2>, Vec<f32>) {
    let links = (2 + (rng.next() * 49.0) as usize).min(50);
    let mut lengths: Vec<f32> = (0..links).map(|_| 0.1 + 1.9 * rng.next()).collect();
    if rng.next() < 0.2 {
        let k = ((rng.next() * links as f32) as usize).min(links - 1);
        let others: f32 = lengths.iter().sum::<f32>() - lengths[k];
        lengths[k] = others * (1.05 + 0.95 * rng.next());
    }
    let bent = rng.next() < 0.5;
    let mut points = vec![Vec2::ZERO];
    let mut angle = 0.0f32;
    let mut p = Vec2::ZERO;
    for &l in &lengths {
        if bent {
            angle += (rng.next() - 0.5) * 2.0;
        }
        p += Vec2::new(angle.cos(), angle.sin()) * l;
        points.push(p);
    }
    (points, lengths)
}

fn bench_rates(_c: &mut Criterion) {
    const CHAINS: usize = 2000;
    const PER_CHAIN: usize = 5;
    let mut rng = Rng(0x2a7e_2026);
    let mut stats: [(Stats, Stats); 2] = Default::default();
    for _ in 0..CHAINS {
        let (rest, lengths) = random_chain(&mut rng);
        let reach: f32 = lengths.iter().sum();
        let longest = lengths.iter().copied().fold(0.0, f32::max);
        let inner = (2.0 * longest - reach).max(0.0);
        let tol = 1e-3 * reach;
        let rest3: Vec<RVec3> = rest.iter().map(|p| r3(*p)).collect();
        for j in 0..PER_CHAIN {
            for (case, st) in stats.iter_mut().enumerate() {
                let rho = if case == 0 {
                    (inner * inner + rng.next() * (reach * reach - inner * inner)).sqrt()
                } else {
                    let s = if j % 2 == 0 { -1.0 } else { 1.0 };
                    reach * (1.0 + s * 1e-4 * rng.next())
                };
                let a = rng.next() * 2.0 * PI;
                let t = Vec2::new(a.cos(), a.sin()) * rho;
                let mut p = rest.clone();
                let o = solve_points(&mut p, &lengths, t, tol, MAX_IT);
                st.0.add(o.iterations(), o.is_converged());
                let mut p3 = rest3.clone();
                let r = rebirth_ik::solve_chain(&mut p3, &lengths, r3(t), MAX_IT, tol);
                st.1.add(r.iterations, r.error <= tol);
            }
        }
    }
    let [(ours_a, theirs_a), (ours_b, theirs_b)] = &stats;
    ours_a.report("rates/annulus/inbetween_ik::solve_points");
    theirs_a.report("rates/annulus/rebirth_ik::solve_chain");
    ours_b.report("rates/near_full_reach/inbetween_ik::solve_points");
    theirs_b.report("rates/near_full_reach/rebirth_ik::solve_chain");
}

fn criterion() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = bench_rates, bench_cold, bench_warm, bench_methods, bench_crowd
}
criterion_main!(benches);
