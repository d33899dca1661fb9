//! A fast reader for the RON that [`crate::to_ron_string`] writes, and for hand-written files
//! that keep to the same plain subset.
//!
//! `ron`'s parser copies every number into a `String` and tries six literals (`inf`, `NaN`, ...)
//! before it, too slow for documents with millions of keys (a hundred MB; BENCHMARKS.md). This
//! is a serde `Deserializer` over bytes that reads the subset this crate writes (structs with or
//! without their name, tuples, lists, enums, `Some`/`None`, decimal numbers, strings with the
//! common escapes, `//` and `/* */` comments) and nothing else. Anything outside it, and any
//! error at all, is [`Bail`]: the caller parses the text again with `ron`, which accepts all of
//! RON and gives its exact error with line and column. So this reader never decides what a file
//! means where `ron` would decide differently: it accepts a subset of `ron`'s language and gives
//! the same value for it (the tests and the fuzz target compare both on random documents, on
//! hand-written variants and on the bundled files). [`document`] reads a whole file with the
//! tracks and their keys parsed by hand (no serde call per number) and long lists on two threads;
//! [`from_str`] reads any serde type the plain way.
//!
//! Numbers: a float is parsed exactly (correctly rounded, as `f32::from_str` which `ron` uses):
//! when its digits form an integer `m < 2^24` with at most ten of them after the point and no
//! exponent, `m` and `10^k` are exact `f32`s and one IEEE division rounds correctly (Clinger 1990,
//! "How to read floating point numbers accurately", the fast path); otherwise `f32::from_str`
//! parses it.

use serde::de::{self, Deserialize, DeserializeSeed, IntoDeserializer, Visitor};

use crate::schema::{
    Channel, HandleRecord, Key, KeyList, PathKind, SceneFile, Timing, TimingMode, TrackRecord,
    ValueKind,
};

/// Not read here: not in the subset, or not valid. The caller asks `ron`, which says why; so
/// this carries nothing (and a `Result` of it fits in registers, which the hot path feels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bail;

impl std::fmt::Display for Bail {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("not in the fast reader's subset of RON")
    }
}

impl std::error::Error for Bail {}

impl de::Error for Bail {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Bail
    }
}

type Result<T> = std::result::Result<T, Bail>;

/// `Err(Bail)`; `_why` says what was found, for a reader of this code.
#[inline]
fn bail<T>(_why: &str) -> Result<T> {
    Err(Bail)
}

/// Longest number read here (a longer one goes to `ron`).
const MAX_NUMBER_BYTES: usize = 64;

/// Reads a whole `T` from `text`, with at most `max_depth` nested brackets.
pub fn from_str<'de, T: Deserialize<'de>>(text: &'de str, max_depth: usize) -> Result<T> {
    let mut reader = Reader::new(text, max_depth);
    let value = T::deserialize(&mut reader)?;
    reader.end()?;
    Ok(value)
}

/// Lists longer than this many bytes are read on two threads.
const PARALLEL_BYTES: usize = 1 << 20;

/// Reads a whole document, as [`from_str`] does, but with long lists (the shapes, the tracks) read
/// on two threads.
///
/// The second thread guesses where an item starts in the second half of the rest of the text
/// (a line indented as the list's items are, as the writer lays them out) and reads items from
/// there to the end of the list. The guess is only used when this thread, reading from the
/// start, finishes an item exactly there: then the two halves are what one reader would have
/// read. Otherwise (a hand-written file, or the guess inside a string) this thread reads on
/// alone, so a wrong guess costs time, never a wrong document.
pub fn document(text: &str, max_depth: usize) -> Result<SceneFile> {
    let mut r = Reader::new(text, max_depth);
    r.struct_name("SceneFile")?;
    r.open(b'(')?;
    let mut format = None;
    let mut page_size = None;
    let mut page_color = None;
    let mut fps = None;
    let mut frames = None;
    let mut shapes = None;
    let mut tracks = None;
    let mut ik = None;
    let mut onion = None;
    let mut clip = None;
    let mut clips = None;
    let mut events = None;
    let mut mix = None;
    let mut fields = Items::new(&mut r, b')');
    while fields.more()? {
        let r = &mut *fields.reader;
        let key = r.field_name()?;
        match key {
            "format" => once(&mut format, u32::deserialize(&mut *r)?)?,
            "page_size" => once(&mut page_size, <[f32; 2]>::deserialize(&mut *r)?)?,
            "page_color" => once(&mut page_color, <[f32; 4]>::deserialize(&mut *r)?)?,
            "fps" => once(&mut fps, u32::deserialize(&mut *r)?)?,
            "frames" => once(&mut frames, u32::deserialize(&mut *r)?)?,
            "shapes" => once(&mut shapes, r.list(|r| Deserialize::deserialize(r))?)?,
            "tracks" => once(&mut tracks, r.list(Reader::track)?)?,
            "ik" => once(&mut ik, r.list(|r| Deserialize::deserialize(r))?)?,
            "onion" => once(&mut onion, Deserialize::deserialize(&mut *r)?)?,
            "clip" => once(&mut clip, Deserialize::deserialize(&mut *r)?)?,
            "clips" => once(&mut clips, Deserialize::deserialize(&mut *r)?)?,
            "events" => once(&mut events, Deserialize::deserialize(&mut *r)?)?,
            "mix" => once(&mut mix, Deserialize::deserialize(&mut *r)?)?,
            _ => return bail("unknown field"),
        }
    }
    fields.finish()?;
    r.close(b')')?;
    r.end()?;
    Ok(SceneFile {
        format: format.ok_or(Bail)?,
        page_size: page_size.ok_or(Bail)?,
        page_color: page_color.unwrap_or(crate::schema::PAGE_WHITE),
        fps: fps.ok_or(Bail)?,
        frames: frames.ok_or(Bail)?,
        shapes: shapes.ok_or(Bail)?,
        tracks: tracks.unwrap_or_default(),
        ik: ik.unwrap_or_default(),
        onion: onion.unwrap_or_default(),
        clip: clip.unwrap_or_default(),
        clips: clips.unwrap_or_default(),
        events: events.unwrap_or_default(),
        mix: mix.unwrap_or_default(),
    })
}

/// Sets a field read once (a second one is `ron`'s error to report).
fn once<T>(slot: &mut Option<T>, value: T) -> Result<()> {
    if slot.replace(value).is_some() {
        return bail("duplicate field");
    }
    Ok(())
}

/// The deserializer: a cursor over the text.
#[derive(Clone)]
pub struct Reader<'de> {
    src: &'de str,
    text: &'de [u8],
    pos: usize,
    depth: usize,
    max_depth: usize,
}

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_'
}

fn is_ident_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// 10^k for k in 0..=10, exact in f32.
/// `mantissa / 10^k` correctly rounded to f32 by way of f64, or `None` where that could be off
/// (the caller then parses the text the slow way). Longer mantissas than Clinger's f32 case, as
/// unrounded values have.
///
/// `mantissa < 2^53` and `10^k` are exact in f64 and the division is correctly rounded there
/// (Clinger's fast path, in f64). Rounding that again to f32 gives the f32 nearest the exact
/// quotient unless the f64 quotient is itself halfway between two f32s: every f32 and every
/// halfway point between two neighbours is an f64 (in f32's normal range), so the exact
/// quotient and its f64 rounding are never on opposite sides of one, and can only differ in
/// which way a tie breaks. Halfway shows in the 29 low bits of the f64 significand. (Within
/// these limits, at most 10 places and `mantissa < 2^53`, the f64 quotient can only be halfway
/// when the decimal itself is, where f32's ties-to-even is right anyway; the test is three
/// instructions and keeps the argument local.)
fn through_f64(mantissa: u64, k: usize) -> Option<f32> {
    if mantissa >= 1 << 53 {
        return None;
    }
    let q = mantissa as f64 / POW10_F64[k];
    let halfway = q.to_bits() & ((1 << 29) - 1) == 1 << 28;
    let normal = (f64::from(f32::MIN_POSITIVE)..=f64::from(f32::MAX)).contains(&q);
    (normal && !halfway).then_some(q as f32)
}

const POW10_F64: [f64; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

const POW10_F32: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

impl<'de> Reader<'de> {
    fn new(src: &'de str, max_depth: usize) -> Self {
        Reader {
            src,
            text: src.as_bytes(),
            pos: 0,
            depth: 0,
            max_depth,
        }
    }

    /// Only whitespace and comments left.
    fn end(&mut self) -> Result<()> {
        self.skip_ws()?;
        if self.pos != self.text.len() {
            return bail("trailing characters");
        }
        Ok(())
    }

    /// A list, `[item, ...]`, read on two threads when long (see [`document`]).
    fn list<T: Send>(
        &mut self,
        item: impl Fn(&mut Reader<'de>) -> Result<T> + Copy + Send,
    ) -> Result<Vec<T>> {
        self.open(b'[')?;
        let mut out = Vec::new();
        match self.guess_item_start() {
            None => {
                self.items_until(&mut out, None, item)?;
            }
            Some(at) => {
                let mut other = self.clone();
                other.pos = at;
                let (met, theirs) = crate::parallel::join(
                    || self.items_until(&mut out, Some(at), item),
                    move || {
                        let mut rest = Vec::new();
                        other
                            .items_until(&mut rest, None, item)
                            .map(|_| (rest, other.pos))
                    },
                );
                if met? {
                    // The guess was an item boundary: the rest is the other thread's.
                    let (rest, end) = theirs?;
                    out.extend(rest);
                    self.pos = end;
                }
            }
        }
        self.close(b']')?;
        Ok(out)
    }

    /// Reads items into `out` up to the closing bracket, or until an item starts exactly at
    /// `stop` (then returns `true`, with the cursor there). Passing `stop` inside an item means
    /// it was no boundary: reading goes on to the end.
    fn items_until<T>(
        &mut self,
        out: &mut Vec<T>,
        mut stop: Option<usize>,
        item: impl Fn(&mut Reader<'de>) -> Result<T>,
    ) -> Result<bool> {
        let mut items = Items::new(self, b']');
        while items.more()? {
            match stop {
                Some(at) if items.reader.pos == at => return Ok(true),
                Some(at) if items.reader.pos > at => stop = None,
                _ => {}
            }
            out.push(item(&mut *items.reader)?);
        }
        items.finish()?;
        Ok(false)
    }

    /// A track, read by hand: keys are most of a document, and reading them without serde's
    /// calls per number is most of the speed. The fields are the schema's (`TrackRecord`);
    /// anything else, a duplicate or a missing field is ron's to report.
    fn track(&mut self) -> Result<TrackRecord> {
        let Some(variant) = self.identifier()? else {
            return bail("expected a track");
        };
        let Some(info) = inbetween_curves::channel::find(variant) else {
            return bail("unknown track");
        };
        let translation = info.channel == Channel::Translation;
        if self.peek() != Some(b'(') {
            return bail("expected `(` after the variant");
        }
        self.open(b'(')?;
        let mut shape = None;
        let mut path: Option<PathKind> = None;
        let mut timing: Option<TimingMode> = None;
        let mut handles = None;
        let mut continuity = None;
        let mut pair = None;
        let mut keys = None;
        let mut fields = Items::new(self, b')');
        while fields.more()? {
            let r = &mut *fields.reader;
            let key = r.field_name()?;
            match (translation, key) {
                (_, "shape") => once(&mut shape, u64::deserialize(&mut *r)?)?,
                (true, "path") => once(&mut path, Deserialize::deserialize(&mut *r)?)?,
                (true, "timing") => once(&mut timing, Deserialize::deserialize(&mut *r)?)?,
                (true, "handles") => once(&mut handles, Deserialize::deserialize(&mut *r)?)?,
                (true, "continuity") => once(&mut continuity, Deserialize::deserialize(&mut *r)?)?,
                (true, "keys") => once(&mut pair, r.keys()?)?,
                (false, "keys") => {
                    let list = match info.kind {
                        ValueKind::Scalar => KeyList::Scalar(r.keys()?),
                        ValueKind::Pair => KeyList::Pair(r.keys()?),
                        ValueKind::Colour => KeyList::Colour(r.keys()?),
                        ValueKind::Quad => KeyList::Quad(r.keys()?),
                    };
                    once(&mut keys, list)?
                }
                _ => return bail("unknown field"),
            }
        }
        fields.finish()?;
        self.close(b')')?;
        let shape = shape.ok_or(Bail)?;
        if translation {
            return Ok(TrackRecord::Translation {
                shape,
                path: path.ok_or(Bail)?,
                timing: timing.ok_or(Bail)?,
                keys: pair.ok_or(Bail)?,
                handles: handles.unwrap_or_default(),
                continuity: continuity.unwrap_or_default(),
            });
        }
        Ok(TrackRecord::keyed(info.channel, shape, keys.ok_or(Bail)?))
    }

    /// `[key, ...]`, sized from its line count.
    fn keys<T: KeyValue>(&mut self) -> Result<Vec<Key<T>>> {
        let hint = self.line_count_hint();
        self.open(b'[')?;
        let mut out = Vec::with_capacity(hint.min(MAX_KEYS_HINT));
        let mut items = Items::new(self, b']');
        while items.more()? {
            out.push(items.reader.key()?);
        }
        items.finish()?;
        self.close(b']')?;
        Ok(out)
    }

    /// `(frame, value)`, `(frame, value, timing)` or `(frame, value, timing, handles)`, as
    /// `Key`'s `Deserialize` reads them (the rare handles through serde).
    #[inline]
    fn key<T: KeyValue>(&mut self) -> Result<Key<T>> {
        self.open(b'(')?;
        let frame = u32::try_from(self.unsigned()?).map_err(|_| Bail)?;
        self.expect(b',')?;
        let value = T::read(self)?;
        self.skip_ws()?;
        let mut timing = Timing::Linear;
        let mut handles = Vec::new();
        if self.peek() == Some(b',') {
            self.pos += 1;
            self.skip_ws()?;
            if self.peek() != Some(b')') {
                timing = self.timing()?;
                self.skip_ws()?;
                if self.peek() == Some(b',') {
                    self.pos += 1;
                    self.skip_ws()?;
                    if self.peek() != Some(b')') {
                        handles = Vec::<HandleRecord>::deserialize(&mut *self)?;
                        self.skip_ws()?;
                        if self.peek() == Some(b',') {
                            self.pos += 1;
                        }
                    }
                }
            }
        }
        self.close(b')')?;
        Ok(Key::new(frame, value, timing).with_handles(handles))
    }

    /// A timing: the unit variants directly, the others through serde.
    #[inline]
    fn timing(&mut self) -> Result<Timing> {
        let start = self.pos;
        let unit = match self.identifier()? {
            Some("Step") => Some(Timing::Step),
            Some("Linear") => Some(Timing::Linear),
            Some("SineBlend") => Some(Timing::SineBlend),
            Some("Cubic") => Some(Timing::Cubic),
            Some("Bezier") => Some(Timing::Bezier),
            _ => None,
        };
        match unit {
            Some(timing) if self.peek() != Some(b'(') => Ok(timing),
            _ => {
                self.pos = start;
                Timing::deserialize(&mut *self)
            }
        }
    }

    /// The number of lines up to the next `]`: the number of keys of a key list as we write it.
    fn line_count_hint(&self) -> usize {
        let rest = self.text.get(self.pos..).unwrap_or_default();
        memchr::memchr(b']', rest).map_or(0, |end| memchr::memchr_iter(b'\n', &rest[..end]).count())
    }

    /// Where an item of the list just opened might start, half-way through the rest of a long
    /// text: the first line indented as the list's items are (two spaces a level) that opens one.
    fn guess_item_start(&self) -> Option<usize> {
        let rest = self.text.len() - self.pos;
        if rest < PARALLEL_BYTES {
            return None;
        }
        let indent = 2 * self.depth;
        let mut i = self.pos + rest / 2;
        // A few lines ahead at most: a guess, not a scan.
        for _ in 0..64 {
            i += self.text[i..].iter().position(|&b| b == b'\n')? + 1;
            let line = &self.text[i..];
            let spaces = line.iter().take_while(|&&b| b == b' ').count();
            // An item opens with a name or a bracket (a line of `)` closes the previous one).
            if spaces == indent
                && line
                    .get(indent)
                    .is_some_and(|&b| is_ident_start(b) || b == b'(' || b == b'[')
            {
                return Some(i + indent);
            }
        }
        None
    }

    #[inline]
    fn peek(&self) -> Option<u8> {
        self.text.get(self.pos).copied()
    }

    /// Skips whitespace and comments.
    #[inline(always)]
    fn skip_ws(&mut self) -> Result<()> {
        match self.text.get(self.pos) {
            Some(&b) if b > b' ' && b != b'/' => Ok(()),
            None => Ok(()),
            _ => self.skip_ws_slow(),
        }
    }

    fn skip_ws_slow(&mut self) -> Result<()> {
        while let Some(&b) = self.text.get(self.pos) {
            match b {
                b' ' | b'\n' | b'\t' | b'\r' => self.pos += 1,
                b'/' => match self.text.get(self.pos + 1) {
                    Some(b'/') => {
                        while self.peek().is_some_and(|b| b != b'\n') {
                            self.pos += 1;
                        }
                    }
                    Some(b'*') => self.skip_block_comment()?,
                    _ => return Ok(()),
                },
                _ => return Ok(()),
            }
        }
        Ok(())
    }

    /// `/* ... */`, nested as RON's are.
    fn skip_block_comment(&mut self) -> Result<()> {
        let mut level = 0usize;
        while self.pos + 1 < self.text.len() {
            match (self.text[self.pos], self.text[self.pos + 1]) {
                (b'/', b'*') => {
                    level += 1;
                    self.pos += 2;
                }
                (b'*', b'/') => {
                    level -= 1;
                    self.pos += 2;
                    if level == 0 {
                        return Ok(());
                    }
                }
                _ => self.pos += 1,
            }
        }
        bail("unclosed comment")
    }

    #[inline]
    fn expect(&mut self, byte: u8) -> Result<()> {
        self.skip_ws()?;
        if self.peek() == Some(byte) {
            self.pos += 1;
            Ok(())
        } else {
            Err(Bail)
        }
    }

    #[inline]
    fn open(&mut self, byte: u8) -> Result<()> {
        self.expect(byte)?;
        self.depth += 1;
        if self.depth > self.max_depth {
            return bail("nested too deep");
        }
        Ok(())
    }

    #[inline]
    fn close(&mut self, byte: u8) -> Result<()> {
        self.expect(byte)?;
        self.depth -= 1;
        Ok(())
    }

    /// An identifier at the cursor (after whitespace), or `None` if there is none.
    #[inline]
    fn identifier(&mut self) -> Result<Option<&'de str>> {
        self.skip_ws()?;
        let start = self.pos;
        if !self.peek().is_some_and(is_ident_start) {
            return Ok(None);
        }
        while self.peek().is_some_and(is_ident_char) {
            self.pos += 1;
        }
        // Raw identifiers (`r#name`) and non-ASCII ones are ron's.
        if matches!(self.peek(), Some(b'#') | Some(0x80..)) {
            return bail("raw or non-ASCII identifier");
        }
        // ASCII bytes only: the slice is on char boundaries.
        Ok(self.src.get(start..self.pos))
    }

    /// `name:` of a struct field.
    fn field_name(&mut self) -> Result<&'de str> {
        let Some(name) = self.identifier()? else {
            return bail("expected a field name");
        };
        self.expect(b':')?;
        Ok(name)
    }

    /// An optional struct name before `(`; must be `name` when present.
    fn struct_name(&mut self, name: &str) -> Result<()> {
        self.skip_ws()?;
        if self.peek().is_some_and(is_ident_start) {
            match self.identifier()? {
                Some(found) if found == name => {}
                _ => return bail("struct name"),
            }
            // ron wants the `(` right after the name.
            if self.peek() != Some(b'(') {
                return bail("space after struct name");
            }
        }
        Ok(())
    }

    /// The bytes of a decimal number: `-?[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?`, followed by
    /// something that cannot continue a number or an identifier.
    #[inline]
    fn number(&mut self, allow_fraction: bool) -> Result<&'de [u8]> {
        self.skip_ws()?;
        let text = self.text;
        let start = self.pos;
        let mut i = start;
        if text.get(i) == Some(&b'-') {
            i += 1;
        }
        let digits = |mut i: usize| {
            while text.get(i).is_some_and(u8::is_ascii_digit) {
                i += 1;
            }
            i
        };
        let int_start = i;
        i = digits(i);
        if i == int_start {
            return bail("expected a number");
        }
        // `007` and `0_1` are ron's business.
        if text[int_start] == b'0' && i - int_start > 1 {
            return bail("leading zero");
        }
        if allow_fraction {
            if text.get(i) == Some(&b'.') {
                let frac = i + 1;
                i = digits(frac);
                if i == frac {
                    return bail("no digits after the point");
                }
            }
            if matches!(text.get(i), Some(b'e') | Some(b'E')) {
                let mut e = i + 1;
                if matches!(text.get(e), Some(b'+') | Some(b'-')) {
                    e += 1;
                }
                i = digits(e);
                if i == e {
                    return bail("no exponent digits");
                }
            }
        }
        if text
            .get(i)
            .is_some_and(|&b| is_ident_char(b) || matches!(b, b'.' | b'+' | b'-'))
        {
            return bail("not a plain number");
        }
        if i - start > MAX_NUMBER_BYTES {
            return bail("long number");
        }
        self.pos = i;
        Ok(&text[start..i])
    }

    fn unsigned(&mut self) -> Result<u64> {
        let bytes = self.number(false)?;
        let mut value = 0u64;
        for &b in bytes {
            if b == b'-' {
                return bail("negative unsigned");
            }
            value = value
                .checked_mul(10)
                .and_then(|v| v.checked_add(u64::from(b - b'0')))
                .ok_or(Bail)?;
        }
        Ok(value)
    }

    fn signed(&mut self) -> Result<i64> {
        let bytes = self.number(false)?;
        let (negative, digits) = match bytes.split_first() {
            Some((b'-', rest)) => (true, rest),
            _ => (false, bytes),
        };
        let mut value = 0i64;
        for &b in digits {
            let d = i64::from(b - b'0');
            value = value
                .checked_mul(10)
                .and_then(|v| {
                    if negative {
                        v.checked_sub(d)
                    } else {
                        v.checked_add(d)
                    }
                })
                .ok_or(Bail)?;
        }
        Ok(value)
    }

    /// A float: Clinger's fast path as the digits are read, `f32::from_str` for the rest.
    #[inline]
    fn float32(&mut self) -> Result<f32> {
        self.skip_ws()?;
        let text = self.text;
        let start = self.pos;
        let mut i = start;
        let negative = text.get(i) == Some(&b'-');
        i += usize::from(negative);
        let mut mantissa = 0u64;
        let int_start = i;
        while let Some(&b) = text.get(i).filter(|b| b.is_ascii_digit()) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
            i += 1;
        }
        let int_digits = i - int_start;
        let mut fraction_digits = 0;
        if text.get(i) == Some(&b'.') {
            i += 1;
            let frac_start = i;
            while let Some(&b) = text.get(i).filter(|b| b.is_ascii_digit()) {
                mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
                i += 1;
            }
            fraction_digits = i - frac_start;
            if fraction_digits == 0 {
                return bail("no digits after the point");
            }
        }
        let plain = int_digits > 0
            && !(text[int_start] == b'0' && int_digits > 1)
            && !text
                .get(i)
                .is_some_and(|&b| is_ident_char(b) || matches!(b, b'.' | b'+' | b'-'));
        // Up to 19 digits the mantissa is exact; under 2^24 and 10 places it is Clinger's case.
        if plain && int_digits + fraction_digits <= 19 && fraction_digits <= 10 {
            let value = if mantissa < 1 << 24 {
                Some(mantissa as f32 / POW10_F32[fraction_digits])
            } else {
                through_f64(mantissa, fraction_digits)
            };
            if let Some(value) = value {
                self.pos = i;
                return Ok(if negative { -value } else { value });
            }
        }
        // Exponents, long mantissas, and everything that is not a plain number.
        self.pos = start;
        let bytes = self.number(true)?;
        std::str::from_utf8(bytes)
            .ok()
            .and_then(|s| s.parse::<f32>().ok())
            .ok_or(Bail)
    }

    fn float64(&mut self) -> Result<f64> {
        let bytes = self.number(true)?;
        std::str::from_utf8(bytes)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or(Bail)
    }

    /// A string literal: borrowed when it has no escapes.
    fn string(&mut self) -> Result<std::borrow::Cow<'de, str>> {
        self.expect(b'"')?;
        let start = self.pos;
        while let Some(b) = self.peek() {
            match b {
                b'"' => {
                    // Between two ASCII quotes: on char boundaries.
                    let s = self.src.get(start..self.pos).ok_or(Bail)?;
                    self.pos += 1;
                    return Ok(s.into());
                }
                b'\\' => return self.escaped_string(start).map(Into::into),
                _ => self.pos += 1,
            }
        }
        bail("unclosed string")
    }

    fn escaped_string(&mut self, start: usize) -> Result<String> {
        let mut out = String::from_utf8(self.text[start..self.pos].to_vec()).map_err(|_| Bail)?;
        loop {
            let run = self.pos;
            while self.peek().is_some_and(|b| b != b'"' && b != b'\\') {
                self.pos += 1;
            }
            out.push_str(std::str::from_utf8(&self.text[run..self.pos]).map_err(|_| Bail)?);
            match self.peek() {
                Some(b'"') => {
                    self.pos += 1;
                    return Ok(out);
                }
                Some(b'\\') => {
                    let escaped = self.text.get(self.pos + 1).copied();
                    self.pos += 2;
                    match escaped {
                        Some(b'"') => out.push('"'),
                        Some(b'\'') => out.push('\''),
                        Some(b'\\') => out.push('\\'),
                        Some(b'n') => out.push('\n'),
                        Some(b'r') => out.push('\r'),
                        Some(b't') => out.push('\t'),
                        Some(b'0') => out.push('\0'),
                        Some(b'u') => out.push(self.unicode_escape()?),
                        _ => return bail("escape"),
                    }
                }
                _ => return bail("unclosed string"),
            }
        }
    }

    /// `\u{XXXX}` after the `u`.
    fn unicode_escape(&mut self) -> Result<char> {
        if self.peek() != Some(b'{') {
            return bail("unicode escape");
        }
        self.pos += 1;
        let start = self.pos;
        while self.peek().is_some_and(|b| b.is_ascii_hexdigit()) && self.pos - start < 6 {
            self.pos += 1;
        }
        let hex = std::str::from_utf8(&self.text[start..self.pos]).unwrap_or("");
        if hex.is_empty() || self.peek() != Some(b'}') {
            return bail("unicode escape");
        }
        self.pos += 1;
        u32::from_str_radix(hex, 16)
            .ok()
            .and_then(char::from_u32)
            .ok_or(Bail)
    }
}

/// Most keys allocated ahead from a line count (a hint, not a limit).
const MAX_KEYS_HINT: usize = 1 << 16;

/// A key's value, read without serde: a float, or a tuple of them.
trait KeyValue: Sized {
    fn read(r: &mut Reader<'_>) -> Result<Self>;
}

impl KeyValue for f32 {
    #[inline]
    fn read(r: &mut Reader<'_>) -> Result<Self> {
        r.float32()
    }
}

impl<T: KeyValue + Copy + Default, const N: usize> KeyValue for [T; N] {
    /// `(a, b, ...)` with exactly `N` items and an optional trailing comma, as serde's arrays.
    #[inline]
    fn read(r: &mut Reader<'_>) -> Result<Self> {
        r.open(b'(')?;
        let mut out = [T::default(); N];
        for (i, v) in out.iter_mut().enumerate() {
            if i > 0 {
                r.expect(b',')?;
            }
            *v = T::read(r)?;
        }
        r.skip_ws()?;
        if r.peek() == Some(b',') {
            r.pos += 1;
        }
        r.close(b')')?;
        Ok(out)
    }
}

struct Items<'a, 'de> {
    reader: &'a mut Reader<'de>,
    first: bool,
    close: u8,
    /// A guess at the number of items, for the list's first allocation.
    hint: Option<usize>,
}

impl<'a, 'de> Items<'a, 'de> {
    fn new(reader: &'a mut Reader<'de>, close: u8) -> Self {
        Items {
            reader,
            first: true,
            close,
            hint: None,
        }
    }

    /// Before an item: `false` at the closing bracket (after an optional trailing comma).
    #[inline]
    fn more(&mut self) -> Result<bool> {
        self.reader.skip_ws()?;
        if self.reader.peek() == Some(self.close) {
            return Ok(false);
        }
        if !self.first {
            if self.reader.peek() != Some(b',') {
                return bail("expected `,`");
            }
            self.reader.pos += 1;
            self.reader.skip_ws()?;
            if self.reader.peek() == Some(self.close) {
                return Ok(false);
            }
        }
        self.first = false;
        Ok(true)
    }

    /// After the visitor: skip a trailing comma the visitor did not ask about.
    #[inline]
    fn finish(self) -> Result<()> {
        self.reader.skip_ws()?;
        if !self.first && self.reader.peek() == Some(b',') {
            self.reader.pos += 1;
        }
        Ok(())
    }
}

impl<'de> de::SeqAccess<'de> for Items<'_, 'de> {
    type Error = Bail;

    fn size_hint(&self) -> Option<usize> {
        self.hint
    }

    #[inline]
    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>> {
        if !self.more()? {
            return Ok(None);
        }
        seed.deserialize(&mut *self.reader).map(Some)
    }
}

impl<'de> de::MapAccess<'de> for Items<'_, 'de> {
    type Error = Bail;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>> {
        if !self.more()? {
            return Ok(None);
        }
        let name = self.reader.field_name()?;
        let key = seed.deserialize(name.into_deserializer())?;
        Ok(Some(key))
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value> {
        seed.deserialize(&mut *self.reader)
    }
}

/// An enum's variant, read as an identifier.
struct Variant<'a, 'de> {
    reader: &'a mut Reader<'de>,
    name: &'de str,
}

impl<'a, 'de> de::EnumAccess<'de> for Variant<'a, 'de> {
    type Error = Bail;
    type Variant = &'a mut Reader<'de>;

    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, Self::Variant)> {
        let value = seed.deserialize(self.name.into_deserializer())?;
        Ok((value, self.reader))
    }
}

impl<'de> de::VariantAccess<'de> for &mut Reader<'de> {
    type Error = Bail;

    fn unit_variant(self) -> Result<()> {
        if self.peek() == Some(b'(') {
            return bail("unit variant with brackets");
        }
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value> {
        if self.peek() != Some(b'(') {
            return bail("expected `(` after the variant");
        }
        self.open(b'(')?;
        let value = seed.deserialize(&mut *self)?;
        self.close(b')')?;
        Ok(value)
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value> {
        if self.peek() != Some(b'(') {
            return bail("expected `(` after the variant");
        }
        self.bracketed(b'(', b')', |items| visitor.visit_seq(items))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        if self.peek() != Some(b'(') {
            return bail("expected `(` after the variant");
        }
        self.bracketed(b'(', b')', |items| visitor.visit_map(items))
    }
}

impl<'de> Reader<'de> {
    /// `open items close`, the items read by `f`.
    #[inline]
    fn bracketed<T>(
        &mut self,
        open: u8,
        close: u8,
        f: impl FnOnce(&mut Items<'_, 'de>) -> Result<T>,
    ) -> Result<T> {
        self.open(open)?;
        let mut items = Items::new(self, close);
        let value = f(&mut items)?;
        items.finish()?;
        self.close(close)?;
        Ok(value)
    }
}

macro_rules! unsigned {
    ($($method:ident => $visit:ident: $ty:ty),*) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
            let v = <$ty>::try_from(self.unsigned()?).map_err(|_| Bail)?;
            visitor.$visit(v)
        }
    )*};
}

macro_rules! signed {
    ($($method:ident => $visit:ident: $ty:ty),*) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
            let v = <$ty>::try_from(self.signed()?).map_err(|_| Bail)?;
            visitor.$visit(v)
        }
    )*};
}

macro_rules! not_here {
    ($($method:ident),*) => {$(
        fn $method<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value> {
            bail(stringify!($method))
        }
    )*};
}

impl<'de> de::Deserializer<'de> for &mut Reader<'de> {
    type Error = Bail;

    unsigned!(deserialize_u8 => visit_u8: u8, deserialize_u16 => visit_u16: u16,
        deserialize_u32 => visit_u32: u32, deserialize_u64 => visit_u64: u64);
    signed!(deserialize_i8 => visit_i8: i8, deserialize_i16 => visit_i16: i16,
        deserialize_i32 => visit_i32: i32, deserialize_i64 => visit_i64: i64);
    not_here!(
        deserialize_char,
        deserialize_bytes,
        deserialize_byte_buf,
        deserialize_map,
        deserialize_ignored_any
    );

    /// Only a plain unsigned integer (the schema's whole-number fields ask for any number, so
    /// that `ron` hands over a fraction to be refused by name): `ron` reads one as the same
    /// `u64`. Anything else is `ron`'s.
    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.skip_ws()?;
        if !self.peek().is_some_and(|b| b.is_ascii_digit()) {
            return bail("not a plain unsigned integer");
        }
        visitor.visit_u64(self.unsigned()?)
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        match self.identifier()? {
            Some("true") => visitor.visit_bool(true),
            Some("false") => visitor.visit_bool(false),
            _ => bail("expected a bool"),
        }
    }

    #[inline]
    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        visitor.visit_f32(self.float32()?)
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        visitor.visit_f64(self.float64()?)
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        match self.string()? {
            std::borrow::Cow::Borrowed(s) => visitor.visit_borrowed_str(s),
            std::borrow::Cow::Owned(s) => visitor.visit_string(s),
        }
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.deserialize_str(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        match self.identifier()? {
            Some("None") => visitor.visit_none(),
            Some("Some") if self.peek() == Some(b'(') => {
                self.open(b'(')?;
                let value = visitor.visit_some(&mut *self)?;
                self.close(b')')?;
                Ok(value)
            }
            _ => bail("expected an option"),
        }
    }

    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.open(b'(')?;
        if self.peek() != Some(b')') {
            return bail("expected `()`");
        }
        self.close(b')')?;
        visitor.visit_unit()
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value> {
        self.deserialize_unit(visitor)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value> {
        self.struct_name(name)?;
        self.open(b'(')?;
        let value = visitor.visit_newtype_struct(&mut *self)?;
        self.close(b')')?;
        Ok(value)
    }

    #[inline]
    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        // Keys are one a line up to the list's `]`: counting the lines sizes the vector once
        // instead of growing it five times (serde caps the hint at a MiB of items).
        let rest = self.text.get(self.pos..).unwrap_or_default();
        let hint =
            memchr::memchr(b']', rest).map(|end| memchr::memchr_iter(b'\n', &rest[..end]).count());
        self.bracketed(b'[', b']', |items| {
            items.hint = hint;
            visitor.visit_seq(items)
        })
    }

    #[inline]
    fn deserialize_tuple<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value> {
        self.bracketed(b'(', b')', |items| visitor.visit_seq(items))
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _len: usize,
        visitor: V,
    ) -> Result<V::Value> {
        self.struct_name(name)?;
        self.bracketed(b'(', b')', |items| visitor.visit_seq(items))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        self.struct_name(name)?;
        self.bracketed(b'(', b')', |items| visitor.visit_map(items))
    }

    #[inline]
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        match self.identifier()? {
            Some(name) => visitor.visit_enum(Variant { reader: self, name }),
            None => bail("expected a variant"),
        }
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        match self.identifier()? {
            Some(name) => visitor.visit_borrowed_str(name),
            None => bail("expected an identifier"),
        }
    }

    fn is_human_readable(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_floats_are_correctly_rounded() {
        for text in [
            "0.0",
            "-0.0",
            "1.0",
            "0.1",
            "123.45",
            "-2.25",
            "16777215.0",
            "0.0000000001",
            "3.4",
            "1.9670125",
            "0.3",
            "7.0e-3",
        ] {
            let expected: f32 = text.parse().unwrap();
            let got = from_str::<f32>(text, 8).unwrap();
            assert_eq!(got.to_bits(), expected.to_bits(), "{text}");
        }
        // Every decimal with up to 7 digits and up to 10 after the point, sampled.
        let mut x = 12345u64;
        for _ in 0..200_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let m = (x >> 40) % 16_777_216;
            let k = (x >> 20) % 11;
            let s = m.to_string();
            let text = if k == 0 {
                format!("{s}.0")
            } else if (k as usize) < s.len() {
                format!(
                    "{}.{}",
                    &s[..s.len() - k as usize],
                    &s[s.len() - k as usize..]
                )
            } else {
                format!("0.{}{s}", "0".repeat(k as usize - s.len()))
            };
            let expected: f32 = text.parse().unwrap();
            assert_eq!(
                from_str::<f32>(&text, 8).unwrap().to_bits(),
                expected.to_bits(),
                "{text}"
            );
        }
    }

    /// Mantissas too long for f32's fast path (unrounded values), and decimals a hair either side
    /// of the points halfway between two f32s, where rounding twice goes wrong if anywhere.
    #[test]
    fn long_mantissas_are_correctly_rounded() {
        let check = |text: &str| {
            let expected: f32 = text.parse().unwrap();
            let got = from_str::<f32>(text, 8).unwrap_or_else(|_| panic!("{text} bails"));
            assert_eq!(got.to_bits(), expected.to_bits(), "{text}");
        };
        let mut x = 987_654_321u64;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            x
        };
        for _ in 0..100_000 {
            let m = next() % 10_000_000_000_000_000_000;
            let k = (next() >> 33) % 11;
            let s = format!("{m:0>width$}", width = k as usize + 1);
            let (int, frac) = s.split_at(s.len() - k as usize);
            let int = int.trim_start_matches('0');
            let int = if int.is_empty() { "0" } else { int };
            check(&if k == 0 {
                format!("{int}.0")
            } else {
                format!("{int}.{frac}")
            });
        }
        for _ in 0..100_000 {
            let v = f32::from_bits((next() >> 33) as u32 % 0x1700_0000 + 0x3800_0000);
            let halfway = (f64::from(v) + f64::from(v.next_up())) / 2.0;
            for digits in [6, 8, 9, 10] {
                let text = format!("{halfway:.digits$}");
                if text.len() <= 20 {
                    check(&text);
                }
            }
        }
    }

    #[test]
    fn numbers_outside_the_subset_bail() {
        for text in [
            "+1.0", "1.", ".5", "1_0.0", "0x10", "inf", "NaN", "1.0f32", "007.0",
        ] {
            assert!(from_str::<f32>(text, 8).is_err(), "{text}");
        }
        assert!(from_str::<u32>("-1", 8).is_err());
        assert!(from_str::<u32>("4294967296", 8).is_err());
        assert_eq!(from_str::<u32>("4294967295", 8).unwrap(), u32::MAX);
        assert_eq!(from_str::<i32>("-2147483648", 8).unwrap(), i32::MIN);
    }

    #[test]
    fn strings_with_escapes() {
        let text = r#""Bob\'s \"arm\"\n\u{301}é""#;
        assert_eq!(
            from_str::<String>(text, 8).unwrap(),
            "Bob's \"arm\"\n\u{301}é"
        );
        assert!(from_str::<String>(r#""\q""#, 8).is_err());
        assert!(from_str::<String>(r#""open"#, 8).is_err());
    }

    #[test]
    fn comments_and_trailing_commas() {
        let text = "( // a\n 1, /* b /* nested */ */ 2.5, )";
        assert_eq!(from_str::<(u32, f32)>(text, 8).unwrap(), (1, 2.5));
        assert!(from_str::<(u32, f32)>("(1, 2.5, 3)", 8).is_err());
        assert!(from_str::<Vec<u32>>("[[[1]]]", 2).is_err());
    }
}
