//! `parse` must never panic, and whatever it accepts must save and load back unchanged.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let limits = inbetween_scene::Limits::DEFAULT;
    if let Ok(doc) = inbetween_scene::parse_bytes(data, &limits) {
        let text = inbetween_scene::to_ron_string(&doc);
        let back = inbetween_scene::parse(&text).expect("a saved document loads");
        // NaN never passes validation, so PartialEq is a fair check here.
        assert_eq!(back, doc);
        assert_eq!(inbetween_scene::to_ron_string(&back), text);
    }
});
