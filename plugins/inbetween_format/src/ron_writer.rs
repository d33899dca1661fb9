//! A fast writer of the text [`crate::to_ron_string`] produces: byte for byte what `ron`'s pretty
//! printer writes with [`crate::pretty_config`], several times faster.
//!
//! `ron`'s serializer formats every float through `{:?}` and checks its configuration at every
//! element; a 10,000-shape document with 2.5 million keys took it about a second. This
//! serializer hard-codes that one configuration (two-space indentation to depth 4, tuples on one
//! line, no struct names, escaped strings), writes numbers as [`crate::number_text`] does
//! (`{:?}`'s text, short decimals without a digit search), and writes the shape and track lists
//! on two threads, side by side into one buffer (`text_buf.rs`).
//!
//! The rules are `ron` 0.12's (`ron::ser`): a struct or a list opens a level; down to
//! [`DEPTH_LIMIT`] levels each field or element goes on its own line, indented, with a trailing
//! comma; below it they are separated by `", "`. Tuples open no level. Whatever this writer does
//! not support (maps, bytes, chars) is an error, and the caller falls back to `ron` itself. The
//! tests compare the two on the bundled examples, on random documents and on the benchmark
//! document.

use serde::ser::{self, Serialize};

use crate::schema::{Key, KeyList, KeyedRecord, SceneFile, Timing, TrackRecord};
use crate::text_buf::TextBuf;

/// Levels of nesting written one item per line ([`crate::pretty_config`]'s `depth_limit`).
pub const DEPTH_LIMIT: usize = 4;
const INDENT: &str = "  ";
const SPACES: &str = "        "; // INDENT * DEPTH_LIMIT

/// What this writer cannot write (maps, bytes, chars, a custom error): the caller then uses
/// `ron`. Carries nothing, so a `Result` of it is a byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unsupported;

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("not written by the fast writer")
    }
}

impl std::error::Error for Unsupported {}

impl ser::Error for Unsupported {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Unsupported
    }
}

type Result<T = ()> = std::result::Result<T, Unsupported>;

/// Lists longer than this are written on two threads.
const PARALLEL_ITEMS: usize = 256;

/// The document as [`crate::to_ron_string`] writes it (without the final newline).
pub fn document(doc: &SceneFile) -> Result<String> {
    document_in(doc, 1.0)
}

/// [`document`] with `room` times the usual buffer, so that tests can make every part outgrow
/// its room.
fn document_in(doc: &SceneFile, room: f64) -> Result<String> {
    // Destructured so that a new field fails to compile here rather than go missing from files.
    let SceneFile {
        // Written as the lowest format that holds the document (in memory it is the newest).
        format: _,
        page_size,
        page_color,
        fps,
        frames,
        shapes,
        tracks,
        ik,
        onion,
        clip,
        clips,
        events,
        mix,
    } = doc;
    let bytes = 64
        + ONION_BYTES
        + shapes.len() * SHAPE_BYTES
        + tracks.iter().map(track_bytes).sum::<usize>()
        + ik.len() * IK_BYTES
        + clips
            .iter()
            .flat_map(|c| &c.tracks)
            .map(track_bytes)
            .sum::<usize>();
    // Zeroed by the allocator (fresh pages from the system for a large document), so only the
    // pages the text reaches are ever touched.
    let mut buf = vec![0u8; (bytes as f64 * room) as usize];
    let mut w = Writer::new(TextBuf::new(&mut buf));
    w.out.push('(');
    w.is_empty = Some(false);
    w.start_indent();
    w.write_indent();
    w.out.push_str("format: ");
    doc.written_format().serialize(&mut w)?;
    w.field("page_size", page_size)?;
    if *page_color != crate::schema::PAGE_WHITE {
        w.field("page_color", page_color)?;
    }
    w.field("fps", fps)?;
    w.field("frames", frames)?;
    w.list_field("shapes", shapes, |_| SHAPE_BYTES, |w, s| s.serialize(w))?;
    w.list_field("tracks", tracks, track_bytes, track)?;
    w.list_field("ik", ik, |_| IK_BYTES, |w, c| c.serialize(w))?;
    if !onion.is_default() {
        w.field("onion", onion)?;
    }
    if !clip.is_default() {
        w.field("clip", clip)?;
    }
    if !clips.is_empty() {
        // Through serde, as `ron` writes them (a clip's tracks are not the hot path).
        w.field("clips", clips)?;
    }
    if !events.is_empty() {
        w.field("events", events)?;
    }
    if !mix.is_default() {
        w.field("mix", mix)?;
    }
    w.out.push_str(",\n");
    w.end_indent();
    w.out.push(')');
    let (len, spill) = w.out.into_parts();
    buf.truncate(len);
    buf.extend_from_slice(&spill);
    String::from_utf8(buf).map_err(|_| Unsupported)
}

/// Room set aside for a shape's text (most are 300 to 450 bytes).
const SHAPE_BYTES: usize = 512;
/// Room set aside for an IK chain's text.
const IK_BYTES: usize = 200;
/// Room set aside for the onion-skin settings.
const ONION_BYTES: usize = 320;

/// Room set aside for a track's text: a little more than its keys need when their numbers have
/// a few digits (a key is about 20 bytes and 9 a number), so that a half rarely outgrows its
/// part of the buffer (it would continue in a `Vec` of its own, then be copied).
fn track_bytes(track: &TrackRecord) -> usize {
    let numbers = match track {
        TrackRecord::Translation { .. } => 2,
        TrackRecord::Keyed(k) => k.keys.kind().components(),
    };
    100 + track.key_count() * (24 + 11 * numbers)
}

/// The serializer: `ron::ser::Serializer`'s state for one pretty configuration.
pub struct Writer<'a> {
    out: TextBuf<'a>,
    /// Nesting level (structs and lists).
    indent: usize,
    /// Whether the container being opened is empty (`ron`'s `is_empty`).
    is_empty: Option<bool>,
    /// `(address, length, needs r#)` of names seen (see [`Writer::identifier`]).
    raw_names: [(usize, usize, bool); RAW_NAME_SLOTS],
}

impl<'a> Writer<'a> {
    fn new(out: TextBuf<'a>) -> Self {
        Writer {
            out,
            indent: 0,
            is_empty: None,
            raw_names: [(0, 0, false); RAW_NAME_SLOTS],
        }
    }

    fn pretty_line(&self) -> bool {
        self.indent <= DEPTH_LIMIT
    }

    fn start_indent(&mut self) {
        self.indent += 1;
        if self.pretty_line() && !self.is_empty.unwrap_or(false) {
            self.out.push('\n');
        }
    }

    fn write_indent(&mut self) {
        if self.pretty_line() {
            self.out.push_str(&SPACES[..INDENT.len() * self.indent]);
        }
    }

    fn end_indent(&mut self) {
        if self.pretty_line() && !self.is_empty.unwrap_or(false) {
            for _ in 1..self.indent {
                self.out.push_str(INDENT);
            }
        }
        self.indent -= 1;
        self.is_empty = None;
    }

    /// The separator before every item but the first.
    fn separate(&mut self) {
        self.out.push(',');
        self.out.push(if self.pretty_line() { '\n' } else { ' ' });
    }

    /// A field of the top-level struct after the first.
    fn field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> Result {
        self.separate();
        self.write_indent();
        self.identifier(key);
        self.out.push_str(": ");
        value.serialize(&mut *self)
    }

    /// A list field of the top-level struct (what `serialize_seq` writes), its items written by
    /// `item`. A long list is written on two threads, each half into its own part of the
    /// buffer (`bytes` says how much room an item may need); the second half is then moved down
    /// to follow the first.
    fn list_field<T: Sync>(
        &mut self,
        key: &'static str,
        items: &[T],
        bytes: impl Fn(&T) -> usize,
        item: impl Fn(&mut Writer<'_>, &T) -> Result + Sync,
    ) -> Result {
        self.separate();
        self.write_indent();
        self.identifier(key);
        self.out.push_str(": [");
        self.is_empty = Some(items.is_empty());
        self.start_indent();
        let indent = self.indent;
        let items_only = |w: &mut Writer<'_>, items: &[T]| -> Result {
            for it in items {
                w.write_indent();
                item(w, it)?;
                w.out.push_str(",\n");
            }
            Ok(())
        };
        // One half's text: `(bytes in `region`, the bytes after them)`.
        let half = |region: &mut [u8], items: &[T]| -> Result<(usize, Vec<u8>)> {
            let mut w = Writer::new(TextBuf::new(region));
            w.indent = indent;
            items_only(&mut w, items)?;
            Ok(w.out.into_parts())
        };
        if items.len() < PARALLEL_ITEMS {
            items_only(self, items)?;
        } else {
            let (first, second) = items.split_at(items.len() / 2);
            let first_bytes: usize = first.iter().map(&bytes).sum();
            let needed = first_bytes + second.iter().map(&bytes).sum::<usize>();
            if let Some(rest) = self.out.unwritten() {
                // Short of room (an earlier part took more than its share), the parts shrink in
                // proportion and what does not fit spills.
                let room = if rest.len() >= needed {
                    first_bytes
                } else {
                    (rest.len() as f64 * first_bytes as f64 / needed as f64) as usize
                };
                let (mine, theirs) = rest.split_at_mut(room);
                let (mine, theirs) =
                    crate::parallel::join(|| half(mine, first), || half(theirs, second));
                let ((a, a_spill), (b, b_spill)) = (mine?, theirs?);
                if a_spill.is_empty() {
                    rest.copy_within(room..room + b, a);
                    self.out.advance(a + b);
                } else {
                    // The first half outgrew its part: rare, so simply copied.
                    let second_text = rest[room..room + b].to_vec();
                    self.out.advance(a);
                    self.out.push_bytes(&a_spill);
                    self.out.push_bytes(&second_text);
                }
                self.out.push_bytes(&b_spill);
            } else {
                // The buffer is full (an earlier part outgrew it): halves of their own.
                let mut first_buf = vec![0u8; first_bytes];
                let mut second_buf = vec![0u8; needed - first_bytes];
                let (mine, theirs) = crate::parallel::join(
                    || half(&mut first_buf, first),
                    || half(&mut second_buf, second),
                );
                for (buf, (len, spill)) in [(&first_buf, mine?), (&second_buf, theirs?)] {
                    self.out.push_bytes(&buf[..len]);
                    self.out.push_bytes(&spill);
                }
            }
        }
        self.end_indent();
        self.out.push(']');
        Ok(())
    }

    /// One key, as `Key`'s `Serialize` writes it: `(frame, value)` when it leaves linearly,
    /// else `(frame, value, timing)`, and `(frame, value, timing, handles)` with handles.
    #[inline]
    fn key<T: KeyText>(&mut self, key: &Key<T>) -> Result {
        self.out.push_str("(");
        self.out.push_u32(key.frame);
        self.out.push_str(", ");
        key.value.write(self);
        let handles = !key.handles.is_empty();
        match key.timing {
            Timing::Linear if !handles => {}
            Timing::Linear => self.out.push_str(", Linear"),
            Timing::Step => self.out.push_str(", Step"),
            Timing::SineBlend => self.out.push_str(", SineBlend"),
            Timing::Cubic => self.out.push_str(", Cubic"),
            Timing::Bezier => self.out.push_str(", Bezier"),
            ref other => {
                self.out.push_str(", ");
                other.serialize(&mut *self)?;
            }
        }
        if handles {
            self.out.push_str(", ");
            key.handles.serialize(&mut *self)?;
        }
        self.out.push_str(")");
        Ok(())
    }

    /// A field or variant name; `r#name` when RON would not read it bare. Names are serde's
    /// `&'static str`s and a document repeats a few dozen of them, so the answer is kept per
    /// address in a small table.
    fn identifier(&mut self, name: &'static str) {
        let address = name.as_ptr() as usize;
        let slot = &mut self.raw_names[(address >> 3) % RAW_NAME_SLOTS];
        let raw = if slot.0 == address && slot.1 == name.len() {
            slot.2
        } else {
            let raw = needs_raw(name);
            *slot = (address, name.len(), raw);
            raw
        };
        if raw {
            self.out.push_str("r#");
        }
        self.out.push_str(name);
    }

    fn string(&mut self, value: &str) {
        self.out.push('"');
        if value
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b" _-.,:;()[]{}/+*=!?<>#&%$@^|~".contains(&b))
        {
            self.out.push_str(value);
        } else {
            for c in value.chars().flat_map(char::escape_debug) {
                self.out.push(c);
            }
        }
        self.out.push('"');
    }
}

const RAW_NAME_SLOTS: usize = 32;

/// Whether RON needs `r#` before `name`: not an identifier, or a word RON reserves.
fn needs_raw(name: &str) -> bool {
    let bytes = name.as_bytes();
    let plain = bytes
        .first()
        .is_some_and(|&c| c.is_ascii_alphabetic() || c == b'_')
        && bytes
            .iter()
            .all(|&c| c.is_ascii_alphanumeric() || c == b'_');
    !plain
        || matches!(
            name,
            "true"
                | "false"
                | "Some"
                | "None"
                | "inf"
                | "inff32"
                | "inff64"
                | "NaN"
                | "NaNf32"
                | "NaNf64"
        )
}

/// A track, as the derived `Serialize` writes it, with the keys written by hand: they are most
/// of a document, and serde's calls per number were a quarter of the time.
fn track(w: &mut Writer<'_>, track: &TrackRecord) -> Result {
    use ser::{SerializeStructVariant as _, Serializer as _};
    let mut fields = w.serialize_struct_variant("TrackRecord", 0, track.channel().name(), 2)?;
    // Every field named, so that a new one fails to compile here rather than go missing.
    match track {
        TrackRecord::Translation {
            shape,
            path,
            timing,
            keys,
            handles,
            continuity,
        } => {
            fields.serialize_field("shape", shape)?;
            fields.serialize_field("path", path)?;
            fields.serialize_field("timing", timing)?;
            fields.keys(keys)?;
            if !handles.is_empty() {
                fields.serialize_field("handles", handles)?;
            }
            if !continuity.is_empty() {
                fields.serialize_field("continuity", continuity)?;
            }
        }
        TrackRecord::Keyed(KeyedRecord {
            channel: _,
            shape,
            keys,
        }) => {
            fields.serialize_field("shape", shape)?;
            match keys {
                KeyList::Scalar(k) => fields.keys(k)?,
                KeyList::Pair(k) => fields.keys(k)?,
                KeyList::Colour(k) => fields.keys(k)?,
                KeyList::Quad(k) => fields.keys(k)?,
            }
        }
    }
    fields.end()
}

/// A key's value, written without serde: a float, or a tuple of them.
trait KeyText {
    fn write(&self, w: &mut Writer<'_>);
}

impl KeyText for f32 {
    #[inline]
    fn write(&self, w: &mut Writer<'_>) {
        w.out.push_f32(*self);
    }
}

impl<T: KeyText, const N: usize> KeyText for [T; N] {
    #[inline]
    fn write(&self, w: &mut Writer<'_>) {
        w.out.push('(');
        for (i, v) in self.iter().enumerate() {
            if i > 0 {
                w.out.push_str(", ");
            }
            v.write(w);
        }
        w.out.push(')');
    }
}

/// Compound state: whether an item has been written.
pub struct Compound<'a, 'b> {
    w: &'a mut Writer<'b>,
    first: bool,
}

impl Compound<'_, '_> {
    /// The field `keys: [...]` of a track, as a `Vec<Key<T>>` field serializes.
    fn keys<T: KeyText>(&mut self, keys: &[Key<T>]) -> Result {
        self.line_item();
        let w = &mut *self.w;
        w.identifier("keys");
        w.out.push_str(": [");
        w.is_empty = Some(keys.is_empty());
        w.start_indent();
        // What `separate` and `write_indent` write before every key but the first, as one array.
        let mut before = [b' '; 16];
        before[0] = b',';
        let before_len = if w.pretty_line() {
            before[1] = b'\n';
            2 + INDENT.len() * w.indent
        } else {
            2
        };
        for (i, key) in keys.iter().enumerate() {
            if i == 0 {
                w.write_indent();
            } else {
                w.out.push_prefix(&before, before_len);
            }
            w.key(key)?;
        }
        if !keys.is_empty() && w.pretty_line() {
            w.out.push_str(",\n");
        }
        w.end_indent();
        w.out.push(']');
        Ok(())
    }

    fn line_item(&mut self) {
        if !self.first {
            self.w.separate();
        }
        self.first = false;
        self.w.write_indent();
    }

    fn tuple_item(&mut self) {
        if !self.first {
            self.w.out.push_str(", ");
        }
        self.first = false;
    }

    fn end_lines(self, close: char) {
        if !self.first && self.w.pretty_line() {
            self.w.out.push_str(",\n");
        }
        self.w.end_indent();
        self.w.out.push(close);
    }
}

macro_rules! integer {
    ($($name:ident: $ty:ty),*) => {$(
        fn $name(self, v: $ty) -> Result {
            let mut b = itoa::Buffer::new();
            self.out.push_str(b.format(v));
            Ok(())
        }
    )*};
}

impl<'a, 'b> ser::Serializer for &'a mut Writer<'b> {
    type Ok = ();
    type Error = Unsupported;
    type SerializeSeq = Compound<'a, 'b>;
    type SerializeTuple = Compound<'a, 'b>;
    type SerializeTupleStruct = Compound<'a, 'b>;
    type SerializeTupleVariant = Compound<'a, 'b>;
    type SerializeMap = ser::Impossible<(), Unsupported>;
    type SerializeStruct = Compound<'a, 'b>;
    type SerializeStructVariant = Compound<'a, 'b>;

    fn serialize_bool(self, v: bool) -> Result {
        self.out.push_str(if v { "true" } else { "false" });
        Ok(())
    }

    integer!(serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64);

    fn serialize_f32(self, v: f32) -> Result {
        self.out.push_f32(v);
        Ok(())
    }

    fn serialize_f64(self, v: f64) -> Result {
        if v.is_nan() && v.is_sign_negative() {
            self.out.push('-');
        }
        self.out.push_str(&format!("{v:?}"));
        Ok(())
    }

    fn serialize_char(self, _: char) -> Result {
        Err(Unsupported)
    }

    fn serialize_str(self, v: &str) -> Result {
        self.string(v);
        Ok(())
    }

    fn serialize_bytes(self, _: &[u8]) -> Result {
        Err(Unsupported)
    }

    fn serialize_none(self) -> Result {
        self.out.push_str("None");
        Ok(())
    }

    fn serialize_some<T: ?Sized + Serialize>(self, value: &T) -> Result {
        self.out.push_str("Some(");
        value.serialize(&mut *self)?;
        self.out.push(')');
        Ok(())
    }

    fn serialize_unit(self) -> Result {
        self.out.push_str("()");
        Ok(())
    }

    fn serialize_unit_struct(self, _: &'static str) -> Result {
        self.serialize_unit()
    }

    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> Result {
        self.identifier(variant);
        Ok(())
    }

    fn serialize_newtype_struct<T: ?Sized + Serialize>(self, _: &'static str, value: &T) -> Result {
        self.out.push('(');
        value.serialize(&mut *self)?;
        self.out.push(')');
        Ok(())
    }

    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result {
        self.identifier(variant);
        self.out.push('(');
        value.serialize(&mut *self)?;
        self.out.push(')');
        Ok(())
    }

    fn serialize_seq(self, len: Option<usize>) -> Result<Compound<'a, 'b>> {
        self.out.push('[');
        if let Some(len) = len {
            self.is_empty = Some(len == 0);
        }
        self.start_indent();
        Ok(Compound {
            w: self,
            first: true,
        })
    }

    fn serialize_tuple(self, _: usize) -> Result<Compound<'a, 'b>> {
        self.out.push('(');
        Ok(Compound {
            w: self,
            first: true,
        })
    }

    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Compound<'a, 'b>> {
        self.serialize_tuple(len)
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Compound<'a, 'b>> {
        self.identifier(variant);
        self.serialize_tuple(len)
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap> {
        Err(Unsupported)
    }

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Compound<'a, 'b>> {
        self.out.push('(');
        self.is_empty = Some(len == 0);
        self.start_indent();
        Ok(Compound {
            w: self,
            first: true,
        })
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Compound<'a, 'b>> {
        self.identifier(variant);
        self.serialize_struct("", len)
    }
}

impl ser::SerializeSeq for Compound<'_, '_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        self.line_item();
        value.serialize(&mut *self.w)
    }

    fn end(self) -> Result {
        self.end_lines(']');
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_, '_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        self.tuple_item();
        value.serialize(&mut *self.w)
    }

    fn end(self) -> Result {
        self.w.out.push(')');
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Compound<'_, '_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        ser::SerializeTuple::serialize_element(self, value)
    }

    fn end(self) -> Result {
        ser::SerializeTuple::end(self)
    }
}

impl ser::SerializeTupleVariant for Compound<'_, '_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        ser::SerializeTuple::serialize_element(self, value)
    }

    fn end(self) -> Result {
        ser::SerializeTuple::end(self)
    }
}

impl ser::SerializeStruct for Compound<'_, '_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_field<T: ?Sized + Serialize>(&mut self, key: &'static str, value: &T) -> Result {
        self.line_item();
        self.w.identifier(key);
        self.w.out.push_str(": ");
        value.serialize(&mut *self.w)
    }

    fn end(self) -> Result {
        self.end_lines(')');
        Ok(())
    }
}

impl ser::SerializeStructVariant for Compound<'_, '_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_field<T: ?Sized + Serialize>(&mut self, key: &'static str, value: &T) -> Result {
        ser::SerializeStruct::serialize_field(self, key, value)
    }

    fn end(self) -> Result {
        ser::SerializeStruct::end(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::*;

    /// 600 shapes and 1,800 tracks: long enough for two threads; numbers both full-precision
    /// (longer than the room set aside for them) and short.
    fn document_of(n: u64) -> SceneFile {
        let mut doc = SceneFile::default();
        let x = |i: u64| (i as f32 * 0.618_034).sin() * 321.0;
        for id in 0..n {
            doc.shapes.push(ShapeRecord {
                id,
                name: format!("shape \"{id}\" é"),
                parent: id.checked_sub(1).filter(|_| id % 3 != 0),
                joint: None,
                transform: TransformRecord {
                    translation: [x(id), (id % 7) as f32 * 0.25],
                    z: 1.0,
                    rotation: x(id + 1) * 1e-3,
                    scale: [1.0, 1.5],
                },
                geometry: Geometry::Quad {
                    vertices: [[-1.0, -1.0], [x(id), -1.0], [1.0, 1.0], [-1.0, 1.0]],
                },
                fill: [0.25, x(id).abs().fract(), 0.5, 1.0],
                images: Vec::new(),
            });
            let keys = (0..(id % 40) as u32).map(|k| {
                let timing = if k % 3 == 0 {
                    Timing::Step
                } else {
                    Timing::Linear
                };
                Key::new(k * 3, x(id * 100 + u64::from(k)), timing)
            });
            doc.tracks.push(TrackRecord::keyed(
                Channel::Rotation,
                id,
                KeyList::Scalar(keys.clone().collect()),
            ));
            doc.tracks.push(TrackRecord::keyed(
                Channel::Vertices,
                id,
                KeyList::Quad(
                    keys.clone()
                        .map(|k| Key::new(k.frame, [[k.value; 2]; 4], k.timing))
                        .collect(),
                ),
            ));
            doc.tracks.push(TrackRecord::keyed(
                Channel::Fill,
                id,
                KeyList::Colour(
                    keys.map(|k| {
                        Key::new(k.frame, [k.value.fract().abs(), 0.5, 0.1, 1.0], k.timing)
                    })
                    .collect(),
                ),
            ));
        }
        doc
    }

    /// However short of room the buffer is, wherever each half of a list spills, the text is
    /// `ron`'s.
    #[test]
    fn parts_that_outgrow_their_room_still_give_rons_bytes() {
        let doc = document_of(600);
        let mut expected = crate::to_ron_string_with_ron(&doc);
        expected.pop(); // the final newline
        for room in [0.0, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.5, 4.0] {
            let text = document_in(&doc, room).expect("plain data");
            assert!(text == expected, "room {room}: not ron's text");
        }
    }
}
