//! The editor crate's modules point one way: the model (the document, its history, selection,
//! keys, the view transform) at the bottom, then what samples and exports it and the actions
//! as data, then the canvas (input, viewport, tools), then the panels, then the wiring that
//! carries out actions and builds the app. A module may use its own layer and those below, and
//! no two modules may use each other, even through others.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Layers from the bottom; every top-level module of `src/` is in one.
const LAYERS: &[&[&str]] = &[
    &[
        "view",
        "selection",
        "document",
        "animation",
        "chains",
        "history",
        "edit_session",
        "keys",
        "pivot",
        "motion",
        "bake",
        "images",
        "psd_import",
        "draw_order",
        "document_session",
        "clipboard",
        "clip_list",
    ],
    &[
        "export",
        "capture",
        "onion",
        "event_log",
        "mix_preview",
        "actions",
    ],
    &["input", "viewport", "tools"],
    &["ui"],
    &["dispatch", "redraw", "headless", "lib", "main"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// For each top-level module, the other top-level modules its files name as `crate::NAME`
/// (comments left out).
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, BTreeSet<String>>) {
        for entry in std::fs::read_dir(dir).expect("src is readable").flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, root, out);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(root).expect("under src");
            let first = rel.components().next().expect("a file");
            let module = first
                .as_os_str()
                .to_string_lossy()
                .trim_end_matches(".rs")
                .to_string();
            let text = std::fs::read_to_string(&path).expect("readable source");
            let used = out.entry(module.clone()).or_default();
            for line in text.lines() {
                let code = line.split("//").next().unwrap_or("");
                for (i, _) in code.match_indices("crate::") {
                    let name: String = code[i + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                        .collect();
                    if !name.is_empty() && name != module && layer_of(&name).is_some() {
                        used.insert(name);
                    }
                }
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    walk(&root, &root, &mut out);
    out
}

#[test]
fn every_module_is_in_a_layer_and_imports_none_above_it() {
    let imports = imports();
    let mut problems = Vec::new();
    for (module, used) in &imports {
        let Some(own) = layer_of(module) else {
            problems.push(format!("{module} is in no layer"));
            continue;
        };
        for other in used {
            if layer_of(other).is_some_and(|l| l > own) {
                problems.push(format!("{module} (layer {own}) imports {other} from above"));
            }
        }
    }
    assert!(problems.is_empty(), "{problems:#?}");
    assert!(
        imports.len() > 20,
        "the walk found the modules: {imports:?}"
    );
}

#[test]
fn no_two_modules_use_each_other() {
    let imports = imports();
    let reaches = |from: &str, to: &str| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.to_string()];
        while let Some(m) = stack.pop() {
            for next in imports.get(&m).into_iter().flatten() {
                if next == to {
                    return true;
                }
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        false
    };
    let mut cycles = Vec::new();
    for (module, used) in &imports {
        for other in used {
            if reaches(other, module) {
                cycles.push(format!("{module} <-> {other}"));
            }
        }
    }
    assert!(cycles.is_empty(), "{cycles:#?}");
}
