//! A fast writer of the text [`crate::to_ron_string`] produces: byte for byte what `ron`'s pretty
//! printer writes with [`crate::pretty_config`], several times faster.
//!
//! `ron`'s serializer formats every float through `{:?}` and checks its configuration at every
//! element; a 10,000-shape document with 2.5 million keys took it about a second. This
//! serializer hard-codes that one configuration (two-space indentation to depth 4, tuples on one
//! line, no struct names, escaped strings), formats floats with `zmij` (Schubfach) laid out as
//! Rust's `{:?}` does, and writes the shape and track lists on two threads.
//!
//! The rules are `ron` 0.12's (`ron::ser`): a struct or a list opens a level; down to
//! [`DEPTH_LIMIT`] levels each field or element goes on its own line, indented, with a trailing
//! comma; below it they are separated by `", "`. Tuples open no level. Whatever this writer does
//! not support (maps, bytes, chars) is an error, and the caller falls back to `ron` itself. The
//! tests compare the two on the bundled examples, on random documents and on the benchmark
//! document.

use std::fmt::Write as _;

use serde::ser::{self, Serialize};

use crate::schema::{Key, SceneFile, Timing, TrackRecord};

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
    // Destructured so that a new field fails to compile here rather than go missing from files.
    let SceneFile {
        format,
        page_size,
        fps,
        frames,
        shapes,
        tracks,
        ik,
    } = doc;
    // About 50 bytes a key, 400 a shape: one allocation for most documents.
    let keys: usize = tracks.iter().map(|t| t.key_count()).sum();
    let bytes = 64 + 400 * shapes.len() + 100 * tracks.len() + 50 * keys + 200 * ik.len();
    let mut w = Writer::with_capacity(bytes);
    w.out.push('(');
    w.is_empty = Some(false);
    w.start_indent();
    w.write_indent();
    w.out.push_str("format: ");
    format.serialize(&mut w)?;
    w.field("page_size", page_size)?;
    w.field("fps", fps)?;
    w.field("frames", frames)?;
    w.list_field("shapes", shapes, |_| 400, |w, s| s.serialize(w))?;
    w.list_field("tracks", tracks, |t| 100 + 50 * t.key_count(), track)?;
    w.list_field("ik", ik, |_| 200, |w, c| c.serialize(w))?;
    w.out.push_str(",\n");
    w.end_indent();
    w.out.push(')');
    Ok(w.out)
}

/// The serializer: `ron::ser::Serializer`'s state for one pretty configuration.
pub struct Writer {
    out: String,
    /// Nesting level (structs and lists).
    indent: usize,
    /// Whether the container being opened is empty (`ron`'s `is_empty`).
    is_empty: Option<bool>,
    /// `(address, length, needs r#)` of names seen (see [`Writer::identifier`]).
    raw_names: [(usize, usize, bool); RAW_NAME_SLOTS],
}

impl Writer {
    fn with_capacity(bytes: usize) -> Self {
        Writer {
            out: String::with_capacity(bytes),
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
    /// `item`, on two threads when long: this thread writes the first half in place while a
    /// second one writes the rest.
    fn list_field<T: Sync>(
        &mut self,
        key: &'static str,
        items: &[T],
        bytes: impl Fn(&T) -> usize,
        item: impl Fn(&mut Writer, &T) -> Result + Sync,
    ) -> Result {
        self.separate();
        self.write_indent();
        self.identifier(key);
        self.out.push_str(": [");
        self.is_empty = Some(items.is_empty());
        self.start_indent();
        let indent = self.indent;
        let items_only = |w: &mut Writer, items: &[T]| -> Result {
            for it in items {
                w.write_indent();
                item(w, it)?;
                w.out.push_str(",\n");
            }
            Ok(())
        };
        if items.len() < PARALLEL_ITEMS {
            items_only(self, items)?;
        } else {
            let (first, second) = items.split_at(items.len() / 2);
            let capacity = second.iter().map(&bytes).sum();
            let (mine, theirs) = crate::parallel::join(
                || items_only(self, first),
                || {
                    let mut w = Writer::with_capacity(capacity);
                    w.indent = indent;
                    items_only(&mut w, second).map(|()| w.out)
                },
            );
            mine?;
            self.out.push_str(&theirs?);
        }
        self.end_indent();
        self.out.push(']');
        Ok(())
    }

    /// One key, as `Key`'s `Serialize` writes it: `(frame, value)` when it leaves linearly,
    /// else `(frame, value, timing)`.
    #[inline]
    fn key<T: KeyText>(&mut self, key: &Key<T>) -> Result {
        self.out.push('(');
        let mut digits = itoa::Buffer::new();
        self.out.push_str(digits.format(key.frame));
        self.out.push_str(", ");
        key.value.write(self);
        match key.timing {
            Timing::Linear => {}
            Timing::Step => self.out.push_str(", Step"),
            Timing::SineBlend => self.out.push_str(", SineBlend"),
            Timing::Cubic => self.out.push_str(", Cubic"),
            ref other => {
                self.out.push_str(", ");
                other.serialize(&mut *self)?;
            }
        }
        self.out.push(')');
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

/// Appends `value` as Rust's `{:?}` writes it (shortest round-trip digits; exponent notation below
/// `1e-4` and from `1e16`), with `ron`'s `-` before a negative NaN.
pub fn push_f32(out: &mut String, value: f32) {
    if !value.is_finite() {
        if value.is_nan() && value.is_sign_negative() {
            out.push('-');
        }
        let _ = write!(out, "{value:?}");
        return;
    }
    if value == 0.0 {
        out.push_str(if value.is_sign_negative() {
            "-0.0"
        } else {
            "0.0"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(value);
    let abs = value.abs();
    // Where both write plain decimals (`zmij` from 1e-6 to 1e13, `{:?}` from 1e-4 to 1e16) the
    // text is the same, unless the value is a tie (below), which is rare and cheap to rule out.
    if (1e-4..1e13).contains(&abs) && !could_be_tie(abs) {
        out.push_str(text);
        return;
    }
    let (negative, mut digits, mut point) = decimal_digits(text);
    // Both pick the shortest digits that read back as `value`, and of those the closest; when
    // two are equally close, zmij takes the even one and Rust's `{:?}` the larger.
    if digits.last_is_even() && is_midpoint(abs, &digits, point) {
        point += digits.increment();
    }
    if negative {
        out.push('-');
    }
    lay_out(out, &digits, point, !(1e-4..1e16).contains(&abs));
}

/// Whether `abs` could be half-way between two shortest candidates: cheap, from the bits.
///
/// A tie is `(10 D + 5) * 10^e` with `D` the (at most nine) shortest digits and `e` one place
/// below the last. That is an odd multiple of `2^e`, so `e` is the exponent of the lowest set
/// bit, and with `abs = odd * 2^e`: for `e >= 0`, `odd = (10 D + 5) * 5^e` is a multiple of 5;
/// for `e < 0`, `odd * 5^-e = 10 D + 5 < 10^10`.
fn could_be_tie(abs: f32) -> bool {
    let bits = abs.to_bits();
    let biased = ((bits >> 23) & 0xff) as i32;
    let fraction = bits & 0x7f_ffff;
    let (m2, e2) = if biased == 0 {
        (fraction, -149)
    } else {
        (fraction | 0x80_0000, biased - 150)
    };
    let zeros = m2.trailing_zeros();
    let odd = u64::from(m2 >> zeros);
    let e = e2 + zeros as i32;
    if e >= 0 {
        odd.is_multiple_of(5)
    } else {
        let q = (-e) as u32;
        q <= 14 && odd * 5u64.pow(q) < 10_000_000_000
    }
}

/// The significant digits of `zmij`'s output and the decimal point's place:
/// the value is `0.DIGITS * 10^point`.
fn decimal_digits(text: &str) -> (bool, DigitBuf, i32) {
    let bytes = text.as_bytes();
    let negative = bytes.first() == Some(&b'-');
    let body = if negative { &bytes[1..] } else { bytes };
    let (mantissa, exponent) = match body.iter().position(|&b| b == b'e' || b == b'E') {
        Some(e) => (&body[..e], parse_exponent(&body[e + 1..])),
        None => (body, 0),
    };
    let mut digits = DigitBuf::default();
    let mut point = 0i32;
    let mut seen_point = false;
    for &b in mantissa {
        match b {
            b'.' => seen_point = true,
            // A leading zero: before the point it moves nothing, after it it shifts the point.
            b'0' if digits.len == 0 && seen_point => point -= 1,
            b'0' if digits.len == 0 => {}
            b'0'..=b'9' => {
                digits.push(b);
                if !seen_point {
                    point += 1;
                }
            }
            _ => {}
        }
    }
    digits.trim_trailing_zeros();
    (negative, digits, point + exponent)
}

fn parse_exponent(bytes: &[u8]) -> i32 {
    let (sign, digits) = match bytes.first() {
        Some(b'-') => (-1, &bytes[1..]),
        Some(b'+') => (1, &bytes[1..]),
        _ => (1, bytes),
    };
    sign * digits
        .iter()
        .fold(0i32, |acc, &d| acc * 10 + i32::from(d - b'0'))
}

/// Whether `value` (positive, finite) is exactly halfway between `0.DIGITS * 10^point` and the
/// next decimal of as many digits: `value == (10 * DIGITS + 5) * 10^(point - len - 1)`, decided in
/// integers. Ties need a value whose exact decimal has at most ten significant digits, so
/// magnitudes far from 1 (where the integers below overflow) are never ties.
fn is_midpoint(value: f32, digits: &DigitBuf, point: i32) -> bool {
    let bits = value.to_bits();
    let biased = ((bits >> 23) & 0xff) as i32;
    let fraction = u128::from(bits & 0x7f_ffff);
    let (m2, e2) = if biased == 0 {
        (fraction, -149)
    } else {
        (fraction | 0x80_0000, biased - 150)
    };
    let mid = digits
        .as_str()
        .bytes()
        .fold(0u128, |acc, d| acc * 10 + u128::from(d - b'0'))
        * 10
        + 5;
    let e10 = point - digits.len as i32 - 1;
    let pow = |base: u128, e: i32| base.checked_pow(e.max(0) as u32);
    // value * 2^-e2 * 10^-e10 on both sides, whichever exponents are negative.
    let lhs = pow(2, e2)
        .and_then(|p| m2.checked_mul(p))
        .and_then(|v| pow(10, -e10).and_then(|p| v.checked_mul(p)));
    let rhs = pow(10, e10)
        .and_then(|p| mid.checked_mul(p))
        .and_then(|v| pow(2, -e2).and_then(|p| v.checked_mul(p)));
    matches!((lhs, rhs), (Some(a), Some(b)) if a == b)
}

/// Up to 24 digits (f32 needs 9 significant ones).
#[derive(Default)]
struct DigitBuf {
    bytes: [u8; 24],
    len: usize,
}

impl DigitBuf {
    fn push(&mut self, b: u8) {
        if self.len < self.bytes.len() {
            self.bytes[self.len] = b;
            self.len += 1;
        }
    }
    fn last_is_even(&self) -> bool {
        self.len > 0 && (self.bytes[self.len - 1] - b'0').is_multiple_of(2)
    }

    /// Adds one in the last place; returns 1 when a carry adds a digit in front (`99` -> `1`,
    /// one place further), else 0.
    fn increment(&mut self) -> i32 {
        let mut i = self.len;
        while i > 0 {
            i -= 1;
            if self.bytes[i] == b'9' {
                self.bytes[i] = b'0';
            } else {
                self.bytes[i] += 1;
                self.trim_trailing_zeros();
                return 0;
            }
        }
        self.bytes[0] = b'1';
        self.len = 1;
        1
    }

    fn trim_trailing_zeros(&mut self) {
        while self.len > 1 && self.bytes[self.len - 1] == b'0' {
            self.len -= 1;
        }
    }
    fn as_str(&self) -> &str {
        // Only ASCII digits are pushed.
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("0")
    }
}

/// `0.DIGITS * 10^point` as `{:?}` lays it out.
fn lay_out(out: &mut String, digits: &DigitBuf, point: i32, exponential: bool) {
    let d = digits.as_str();
    if exponential {
        out.push_str(&d[..1]);
        if d.len() > 1 {
            out.push('.');
            out.push_str(&d[1..]);
        }
        out.push('e');
        let mut itoa = itoa::Buffer::new();
        out.push_str(itoa.format(point - 1));
    } else if point <= 0 {
        out.push_str("0.");
        for _ in 0..-point {
            out.push('0');
        }
        out.push_str(d);
    } else if point as usize >= d.len() {
        out.push_str(d);
        for _ in d.len()..point as usize {
            out.push('0');
        }
        out.push_str(".0");
    } else {
        let (int, frac) = d.split_at(point as usize);
        out.push_str(int);
        out.push('.');
        out.push_str(frac);
    }
}

/// A track, as the derived `Serialize` writes it, with the keys written by hand: they are most
/// of a document, and serde's calls per number were a quarter of the time.
fn track(w: &mut Writer, track: &TrackRecord) -> Result {
    use ser::{SerializeStructVariant as _, Serializer as _};
    let variant = match track {
        TrackRecord::Translation { .. } => "Translation",
        TrackRecord::Rotation { .. } => "Rotation",
        TrackRecord::Scale { .. } => "Scale",
        TrackRecord::Vertices { .. } => "Vertices",
        TrackRecord::Fill { .. } => "Fill",
    };
    let mut fields = w.serialize_struct_variant("TrackRecord", 0, variant, 2)?;
    // Every field named, so that a new one fails to compile here rather than go missing.
    match track {
        TrackRecord::Translation {
            shape,
            path,
            timing,
            keys,
            handles,
        } => {
            fields.serialize_field("shape", shape)?;
            fields.serialize_field("path", path)?;
            fields.serialize_field("timing", timing)?;
            fields.keys(keys)?;
            if !handles.is_empty() {
                fields.serialize_field("handles", handles)?;
            }
        }
        TrackRecord::Rotation { shape, keys } => {
            fields.serialize_field("shape", shape)?;
            fields.keys(keys)?;
        }
        TrackRecord::Scale { shape, keys } => {
            fields.serialize_field("shape", shape)?;
            fields.keys(keys)?;
        }
        TrackRecord::Vertices { shape, keys } => {
            fields.serialize_field("shape", shape)?;
            fields.keys(keys)?;
        }
        TrackRecord::Fill { shape, keys } => {
            fields.serialize_field("shape", shape)?;
            fields.keys(keys)?;
        }
    }
    fields.end()
}

/// A key's value, written without serde: a float, or a tuple of them.
trait KeyText {
    fn write(&self, w: &mut Writer);
}

impl KeyText for f32 {
    #[inline]
    fn write(&self, w: &mut Writer) {
        push_f32(&mut w.out, *self);
    }
}

impl<T: KeyText, const N: usize> KeyText for [T; N] {
    #[inline]
    fn write(&self, w: &mut Writer) {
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
pub struct Compound<'a> {
    w: &'a mut Writer,
    first: bool,
}

impl Compound<'_> {
    /// The field `keys: [...]` of a track, as a `Vec<Key<T>>` field serializes.
    fn keys<T: KeyText>(&mut self, keys: &[Key<T>]) -> Result {
        self.line_item();
        let w = &mut *self.w;
        w.identifier("keys");
        w.out.push_str(": [");
        w.is_empty = Some(keys.is_empty());
        w.start_indent();
        for (i, key) in keys.iter().enumerate() {
            if i > 0 {
                w.separate();
            }
            w.write_indent();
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

impl<'a> ser::Serializer for &'a mut Writer {
    type Ok = ();
    type Error = Unsupported;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = ser::Impossible<(), Unsupported>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    fn serialize_bool(self, v: bool) -> Result {
        self.out.push_str(if v { "true" } else { "false" });
        Ok(())
    }

    integer!(serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64);

    fn serialize_f32(self, v: f32) -> Result {
        push_f32(&mut self.out, v);
        Ok(())
    }

    fn serialize_f64(self, v: f64) -> Result {
        if v.is_nan() && v.is_sign_negative() {
            self.out.push('-');
        }
        let _ = write!(self.out, "{v:?}");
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

    fn serialize_seq(self, len: Option<usize>) -> Result<Compound<'a>> {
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

    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>> {
        self.out.push('(');
        Ok(Compound {
            w: self,
            first: true,
        })
    }

    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Compound<'a>> {
        self.serialize_tuple(len)
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Compound<'a>> {
        self.identifier(variant);
        self.serialize_tuple(len)
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap> {
        Err(Unsupported)
    }

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Compound<'a>> {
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
    ) -> Result<Compound<'a>> {
        self.identifier(variant);
        self.serialize_struct("", len)
    }
}

impl ser::SerializeSeq for Compound<'_> {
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

impl ser::SerializeTuple for Compound<'_> {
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

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        ser::SerializeTuple::serialize_element(self, value)
    }

    fn end(self) -> Result {
        ser::SerializeTuple::end(self)
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = Unsupported;

    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        ser::SerializeTuple::serialize_element(self, value)
    }

    fn end(self) -> Result {
        ser::SerializeTuple::end(self)
    }
}

impl ser::SerializeStruct for Compound<'_> {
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

impl ser::SerializeStructVariant for Compound<'_> {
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

    fn debug(v: f32) -> String {
        let mut s = String::new();
        push_f32(&mut s, v);
        s
    }

    #[test]
    fn floats_are_written_as_debug_writes_them() {
        let specials = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-4,
            9.999e-5,
            1e16,
            9.999999e15,
            1e15,
            123.45,
            -1.9670125e-8,
            f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
            1e-45,
            f32::EPSILON,
            100.0,
            1234567.0,
            0.001234,
            10.5,
            1.0e7,
        ];
        for v in specials {
            assert_eq!(debug(v), format!("{v:?}"), "{v:e}");
        }
        // Every exponent, and a spread of mantissas.
        let mut bits = 0x9E37_79B9u32;
        for i in 0..200_000u32 {
            bits = bits.wrapping_mul(0x0100_0193).wrapping_add(i) ^ (bits >> 13);
            let v = f32::from_bits(bits);
            if v.is_finite() {
                assert_eq!(debug(v), format!("{v:?}"), "bits {bits:#x}");
            }
        }
    }

    /// Every f32 with a stride (`INBETWEEN_F32_STRIDE`, default 101), against `{:?}`: run with
    /// `cargo test --release -p inbetween_format --lib -- --ignored`; stride 1 is all 2^32.
    #[test]
    #[ignore = "minutes in release; run when the float writer changes"]
    fn floats_sweep() {
        let stride: u32 = std::env::var("INBETWEEN_F32_STRIDE")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(101);
        std::thread::scope(|scope| {
            for part in 0..2u32 {
                scope.spawn(move || {
                    let mut s = String::new();
                    let mut bits = part * stride;
                    while let Some(next) = bits.checked_add(2 * stride) {
                        let v = f32::from_bits(bits);
                        if v.is_finite() {
                            s.clear();
                            push_f32(&mut s, v);
                            assert_eq!(s, format!("{v:?}"), "bits {bits:#x}");
                        }
                        bits = next;
                    }
                });
            }
        });
    }

    /// Short decimals `m / 10^k` (typed and snapped values, where ties are likeliest) and their
    /// neighbours one and two ulps away, against `{:?}`.
    fn check_short_decimals(stride: usize) {
        let mut s = String::new();
        for k in 0..=6 {
            let p = 10f32.powi(k);
            for m in (0..1u32 << 24).step_by(stride) {
                let v = m as f32 / p;
                let mut bits = [v.to_bits(); 5];
                bits[1] = bits[0].wrapping_add(1);
                bits[2] = bits[0].wrapping_sub(1);
                bits[3] = bits[0].wrapping_add(2);
                bits[4] = bits[0].wrapping_sub(2);
                for b in bits {
                    for v in [f32::from_bits(b), -f32::from_bits(b)] {
                        if v.is_finite() {
                            s.clear();
                            push_f32(&mut s, v);
                            assert_eq!(s, format!("{v:?}"), "bits {:#x}", v.to_bits());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn short_decimals_are_written_as_debug_writes_them() {
        check_short_decimals(4093);
    }

    /// [`check_short_decimals`] on every 7th mantissa: `cargo test --release -p
    /// inbetween_format --lib -- --ignored`.
    #[test]
    #[ignore = "a minute in release"]
    fn short_decimals_sweep() {
        check_short_decimals(7);
    }

    #[test]
    fn non_finite_floats_are_written_as_ron_writes_them() {
        assert_eq!(debug(f32::NAN), "NaN");
        assert_eq!(debug(-f32::NAN), "-NaN");
        assert_eq!(debug(f32::INFINITY), "inf");
        assert_eq!(debug(f32::NEG_INFINITY), "-inf");
    }
}
