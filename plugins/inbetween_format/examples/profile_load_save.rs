//! A driver for profilers: reads, writes or validates the benchmark document in a loop and prints
//! each run's time.
//!
//! `cargo run --release -p inbetween_format --example profile_load_save -- read|save|validate [SHAPES] [RUNS]`
//! (10,000 shapes and 8 runs by default, values rounded to 0.01 unless `PRECISE` is set; `valgrind --tool=callgrind` on 300 shapes and one run
//! counts instructions repeatably on a busy machine).

#[path = "../benches/load_save.rs"]
#[allow(dead_code, missing_docs)]
mod bench;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).cloned().unwrap_or_default();
    let shapes: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let runs: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(8);
    let doc = if std::env::var_os("PRECISE").is_some() {
        bench::big_precise_document(shapes, 50)
    } else {
        bench::big_document(shapes, 50)
    };
    let text = inbetween_format::to_ron_string(&doc);
    for _ in 0..runs {
        let t = std::time::Instant::now();
        if what == "read" {
            let d = inbetween_format::ron_reader::document(&text, 32);
            assert!(d.is_ok());
        } else if what == "validate" {
            assert!(doc.validate().is_ok());
        } else if what == "save" {
            let _ = inbetween_format::to_ron_string(&doc);
        }
        eprintln!("{what} {:?}", t.elapsed());
    }
}
