//! Every input kept under `fuzz/seeds` and `fuzz/regressions` (crashers found by the fuzzer go
//! there) must parse or fail without panicking, and what parses must survive save-then-load.

use inbetween_format::*;

#[test]
fn fuzz_inputs_never_panic_and_round_trip() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut count = 0;
    for dir in ["seeds", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for entry in entries {
            let path = entry.expect("dir entry").path();
            let bytes = std::fs::read(&path).expect("readable");
            if let Ok(doc) = parse_bytes(&bytes, &Limits::DEFAULT) {
                let text = to_ron_string(&doc);
                let back = parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert_eq!(back, doc, "{}", path.display());
                assert_eq!(to_ron_string(&back), text, "{}", path.display());
            }
            count += 1;
        }
    }
    assert!(count > 0, "no fuzz inputs found under {}", root.display());
}

/// A bounded mutation fuzzer over the seeds, for machines where `cargo fuzz` cannot run:
/// `INBETWEEN_FUZZ_SECS=300 cargo test -p inbetween_format --test format fuzz -- --ignored`.
/// Not coverage-guided (that is `fuzz/`'s job); inputs that panic are written to
/// `fuzz/regressions/` and fail the test.
#[test]
#[ignore = "runs for INBETWEEN_FUZZ_SECS seconds"]
fn mutation_fuzz() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let seeds: Vec<Vec<u8>> = std::fs::read_dir(root.join("seeds"))
        .expect("seeds")
        .map(|e| std::fs::read(e.expect("entry").path()).expect("seed"))
        .collect();
    let secs: u64 = std::env::var("INBETWEEN_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    const TOKENS: &[&str] = &[
        "(",
        ")",
        "[",
        "]",
        ",",
        ":",
        " ",
        "\n",
        "\"",
        "\\",
        "NaN",
        "inf",
        "-inf",
        "1e999",
        "-0.0",
        "1e-45",
        "0",
        "-1",
        "18446744073709551615",
        "18446744073709551616",
        "4294967296",
        "Some(",
        "None",
        "true",
        "Linear",
        "Step",
        "Ease(Elastic(NaN))",
        "Cardinal(tension: NaN)",
        "format: 2",
        "format: 0",
        "parent: Some(1)",
        "id: 1",
        "//",
        "/*",
        "*/",
        "r#\"",
        "'",
        "\u{0}",
        "é",
    ];
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n.max(1) as u64) as usize
    };
    let start = std::time::Instant::now();
    let mut runs = 0u64;
    let mut accepted = 0u64;
    std::panic::set_hook(Box::new(|_| {}));
    while start.elapsed().as_secs() < secs {
        let mut input = seeds[next(seeds.len())].clone();
        for _ in 0..1 + next(8) {
            let at = next(input.len() + 1);
            match next(6) {
                0 if !input.is_empty() => {
                    let i = at.min(input.len() - 1);
                    input[i] ^= 1 << next(8);
                }
                1 => {
                    let t = TOKENS[next(TOKENS.len())].as_bytes();
                    input.splice(at..at, t.iter().copied());
                }
                2 => {
                    let end = (at + next(64)).min(input.len());
                    input.drain(at..end);
                }
                3 => {
                    let end = (at + next(256)).min(input.len());
                    let copy: Vec<u8> = input[at..end].to_vec();
                    let to = next(input.len() + 1);
                    input.splice(to..to, copy);
                }
                4 => {
                    let other = &seeds[next(seeds.len())];
                    let from = next(other.len() + 1);
                    input.truncate(at);
                    input.extend_from_slice(&other[from..]);
                }
                _ => input.truncate(at),
            }
        }
        let outcome = std::panic::catch_unwind(|| {
            if let Ok(doc) = parse_bytes(&input, &Limits::DEFAULT) {
                let text = to_ron_string(&doc);
                let back = parse(&text).expect("a saved document loads");
                assert_eq!(back, doc);
                assert_eq!(to_ron_string(&back), text);
                true
            } else {
                false
            }
        });
        match outcome {
            Ok(ok) => accepted += ok as u64,
            Err(_) => {
                let path = root
                    .join("regressions")
                    .join(format!("crash-{runs}.inb.ron"));
                std::fs::write(&path, &input).expect("write crasher");
                let _ = std::panic::take_hook();
                panic!("input {} panicked; saved to {}", runs, path.display());
            }
        }
        runs += 1;
    }
    let _ = std::panic::take_hook();
    println!("mutation fuzz: {runs} inputs in {secs} s, {accepted} accepted, no panics");
}
