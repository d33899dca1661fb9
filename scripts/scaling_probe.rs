//! How well this machine runs two threads at once, with nothing of the project in the way: the same
//! arithmetic (200 M dependent square roots) on one thread twice, then on two threads at once, and
//! a sum over 512 MB the same two ways. BENCHMARKS.md quotes it where a two-thread ratio is judged.
//!
//! `rustc -O --edition 2021 scripts/scaling_probe.rs -o /tmp/scaling_probe && /tmp/scaling_probe`

use std::time::Instant;
fn work(n: u64) -> f64 { let mut x = 1.0f64; for i in 0..n { x = (x * 1.0000001 + (i as f64) * 1e-9).sqrt() + 0.5; } x }
fn main() {
    let n = 200_000_000;
    let t = Instant::now(); let a = work(n) + work(n); let one = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let h = std::thread::spawn(move || work(n)); let b = work(n) + h.join().unwrap();
    let two = t.elapsed().as_secs_f64();
    // memory bound: stream 512 MB
    let v = vec![1.0f32; 128 << 20];
    let t = Instant::now(); let s1: f32 = v.iter().sum::<f32>() + v.iter().sum::<f32>(); let m1 = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let (l, r) = v.split_at(v.len()/2);
    let s2 = std::thread::scope(|sc| { let h = sc.spawn(|| l.iter().sum::<f32>() * 2.0); r.iter().sum::<f32>() * 2.0 + h.join().unwrap() });
    let m2 = t.elapsed().as_secs_f64();
    println!("compute 1t {one:.2}s 2t {two:.2}s scale {:.2} | mem 1t {m1:.3}s 2t {m2:.3}s scale {:.2} {a}{b}{s1}{s2}", one/two, m1/m2);
}
