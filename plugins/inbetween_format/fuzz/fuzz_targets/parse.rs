//! `parse` must never panic, whatever it accepts must save and load back unchanged, and the fast
//! reader must read exactly what `ron` reads wherever it reads anything.
#![no_main]

use inbetween_format::{Limits, SceneFile, parse, parse_bytes, ron_reader, to_ron_string};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::DEFAULT;
    if let Ok(text) = std::str::from_utf8(data) {
        let fast = ron_reader::document(text, limits.max_ron_depth);
        let generic = ron_reader::from_str::<SceneFile>(text, limits.max_ron_depth);
        if fast.is_ok() || generic.is_ok() {
            let slow = ron::Options::default()
                .with_recursion_limit(limits.max_ron_depth)
                .from_str::<SceneFile>(text);
            // Through Debug: NaN is not equal to itself.
            let slow = slow.map(|d| format!("{d:?}")).ok();
            if let Ok(fast) = &fast {
                assert_eq!(Some(format!("{fast:?}")), slow, "document() differs from ron");
            }
            if let Ok(generic) = &generic {
                assert_eq!(Some(format!("{generic:?}")), slow, "from_str() differs from ron");
            }
        }
    }
    if let Ok(doc) = parse_bytes(data, &limits) {
        let text = to_ron_string(&doc);
        let back = parse(&text).expect("a saved document loads");
        // NaN never passes validation, so PartialEq is a fair check here.
        assert_eq!(back, doc);
        assert_eq!(to_ron_string(&back), text);
        assert_eq!(text, inbetween_format::to_ron_string_with_ron(&doc));
    }
});
