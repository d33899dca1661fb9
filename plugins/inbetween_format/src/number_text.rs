//! Numbers as the format writes them, into a fixed window of bytes: `f32` exactly as Rust's
//! `{:?}` writes it (what `ron` writes), and `u32` in decimal.
//!
//! The window is larger than any text, so the fast paths store whole words without measuring
//! first; the bytes past the returned length are scratch.
//!
//! * **Short decimals** (`short_decimal`): a value with at most two decimal places (typed, or
//!   rounded in the editor) and magnitude below 2^22 / 100 (41,943) is `n / 100` for an integer
//!   `n`, checked by dividing back in f32 (Clinger's exact case: `n` and 100 are exact, the
//!   division correctly rounded). Its text is `n`'s digits with the point two places from the
//!   end, written branch-free. That is the shortest round-trip text `{:?}` writes: below 2^22 /
//!   100 an ulp is under 0.004, so `n / 100` is the only multiple of 0.01 that reads back as the
//!   value, and any text with fewer significant digits would be such a multiple (or, just under
//!   a power of ten, at least a tenth of that power away). Checked against `{:?}` for every
//!   such `n` and its neighbours (`hundredths_sweep`).
//! * **Everything else**: `zmij` (Schubfach), laid out as `{:?}` lays it out, with the rare
//!   midpoint where the two break ties differently fixed from the bits.

use std::fmt::Write as _;

/// Bytes [`write_f32`] needs (and may scribble on) from where it starts; `{:?}` of an `f32` is at
/// most 19 bytes (`-1234567900000000.0`).
pub const F32_WINDOW: usize = 32;

/// Bytes [`write_u32`] needs from where it starts.
pub const U32_WINDOW: usize = 16;

/// Writes `value` as Rust's `{:?}` writes it (shortest round-trip digits; exponent notation
/// below `1e-4` and from `1e16`), with `ron`'s `-` before a negative NaN. Returns the length.
#[inline]
pub fn write_f32(dst: &mut [u8; F32_WINDOW], value: f32) -> usize {
    if let Some(len) = short_decimal(dst, value) {
        return len;
    }
    other_f32(dst, value)
}

/// Appends [`write_f32`]'s text to `out`.
pub fn push_f32(out: &mut String, value: f32) {
    let mut window = [0u8; F32_WINDOW];
    let len = write_f32(&mut window, value);
    out.push_str(ascii(&window[..len]));
}

/// Writes `value` in decimal; returns the length.
#[inline]
pub fn write_u32(dst: &mut [u8; U32_WINDOW], value: u32) -> usize {
    if value >= 100_000_000 {
        let mut b = itoa::Buffer::new();
        let text = b.format(value).as_bytes();
        dst[..text.len()].copy_from_slice(text);
        return text.len();
    }
    let digits = digits8(value);
    // Leading zeros, keeping the last digit.
    let zeros = ((digits ^ ZEROS).trailing_zeros() / 8).min(7);
    dst[..8].copy_from_slice(&(digits >> (8 * zeros)).to_le_bytes());
    8 - zeros as usize
}

/// Eight ASCII `'0'`s in a word.
const ZEROS: u64 = 0x3030_3030_3030_3030;

/// The eight decimal digits of `n < 10^8` as ASCII, most significant first in memory (a
/// little-endian word): the two 4-digit halves in 32-bit lanes, split into 2-digit 16-bit lanes
/// and those into digits by multiply-and-shift division, exact in these ranges
/// (`x * 5243 >> 19 == x / 100` for `x < 43,699`, `x * 103 >> 10 == x / 10` for `x < 179`).
#[inline]
fn digits8(n: u32) -> u64 {
    let hi = n / 10_000;
    let lo = n - hi * 10_000;
    let v = u64::from(hi) | (u64::from(lo) << 32);
    let hundreds = ((v * 5243) >> 19) & 0x0000_007F_0000_007F;
    let pairs = hundreds | ((v - hundreds * 100) << 16);
    let tens = ((pairs * 103) >> 10) & 0x000F_000F_000F_000F;
    (tens | ((pairs - tens * 10) << 8)) + ZEROS
}

/// `value` if it is `n / 100` for an integer `0 < |n| < 2^22` (see the module docs), else `None`.
#[inline]
fn short_decimal(dst: &mut [u8; F32_WINDOW], value: f32) -> Option<usize> {
    // Exact: a 24-bit significand times 100 fits f64's 53 bits, and so does adding a half.
    let hundredths = f64::from(value) * 100.0;
    if hundredths.is_nan() || hundredths.abs() >= f64::from(1u32 << 22) {
        return None;
    }
    // Rounded half away from zero without `f64::round`, a library call before SSE4.1.
    let n = (hundredths + 0.5f64.copysign(hundredths)) as i32;
    // `n / 100` correctly rounded in f32 (both exact in f32, IEEE division) is `value`.
    if n == 0 || (n as f32) / 100.0 != value {
        return None;
    }
    let negative = usize::from(n < 0);
    dst[0] = b'-';
    let digits = digits8(n.unsigned_abs());
    let whole = digits & 0xFFFF_FFFF_FFFF; // the six digits before the point
    let zeros = ((whole ^ (ZEROS & 0xFFFF_FFFF_FFFF)).trailing_zeros() / 8).min(5) as usize;
    let whole_len = 6 - zeros;
    dst[negative..negative + 8].copy_from_slice(&(whole >> (8 * zeros)).to_le_bytes());
    let cents = (digits >> 48) as u32;
    let point = negative + whole_len;
    dst[point..point + 4].copy_from_slice(&(u32::from(b'.') | (cents << 8)).to_le_bytes());
    // `1.50` is written `1.5`, `1.00` is `1.0`.
    let cents_len = 1 + usize::from((cents >> 8) as u8 != b'0');
    Some(point + 1 + cents_len)
}

/// [`write_f32`] for values [`short_decimal`] does not take.
fn other_f32(dst: &mut [u8; F32_WINDOW], value: f32) -> usize {
    let mut out = Window { dst, len: 0 };
    if !value.is_finite() {
        if value.is_nan() && value.is_sign_negative() {
            out.push_str("-");
        }
        let _ = write!(out, "{value:?}");
        return out.len;
    }
    if value == 0.0 {
        out.push_str(if value.is_sign_negative() {
            "-0.0"
        } else {
            "0.0"
        });
        return out.len;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(value);
    let abs = value.abs();
    // Where both write plain decimals (`zmij` from 1e-6 to 1e13, `{:?}` from 1e-4 to 1e16) the
    // text is the same, unless the value is a tie (below), which is rare and cheap to rule out.
    if (1e-4..1e13).contains(&abs) && !could_be_tie(abs) {
        out.push_str(text);
        return out.len;
    }
    let (negative, mut digits, mut point) = decimal_digits(text);
    // Both pick the shortest digits that read back as `value`, and of those the closest; when
    // two are equally close, zmij takes the even one and Rust's `{:?}` the larger.
    if digits.last_is_even() && is_midpoint(abs, &digits, point) {
        point += digits.increment();
    }
    if negative {
        out.push_str("-");
    }
    lay_out(&mut out, &digits, point, !(1e-4..1e16).contains(&abs));
    out.len
}

/// The text so far in a window; what would not fit is dropped (no `f32` text is that long).
struct Window<'a> {
    dst: &'a mut [u8; F32_WINDOW],
    len: usize,
}

impl Window<'_> {
    fn push_str(&mut self, s: &str) {
        if let Some(d) = self.dst.get_mut(self.len..self.len + s.len()) {
            d.copy_from_slice(s.as_bytes());
            self.len += s.len();
        }
    }
}

impl std::fmt::Write for Window<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.push_str(s);
        Ok(())
    }
}

/// Only ASCII is ever written into a window.
fn ascii(bytes: &[u8]) -> &str {
    std::str::from_utf8(bytes).unwrap_or_default()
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
fn lay_out(out: &mut Window<'_>, digits: &DigitBuf, point: i32, exponential: bool) {
    let d = digits.as_str();
    if exponential {
        out.push_str(&d[..1]);
        if d.len() > 1 {
            out.push_str(".");
            out.push_str(&d[1..]);
        }
        out.push_str("e");
        let mut itoa = itoa::Buffer::new();
        out.push_str(itoa.format(point - 1));
    } else if point <= 0 {
        out.push_str("0.");
        for _ in 0..-point {
            out.push_str("0");
        }
        out.push_str(d);
    } else if point as usize >= d.len() {
        out.push_str(d);
        for _ in d.len()..point as usize {
            out.push_str("0");
        }
        out.push_str(".0");
    } else {
        let (int, frac) = d.split_at(point as usize);
        out.push_str(int);
        out.push_str(".");
        out.push_str(frac);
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

    /// Every `n / 100` the short-decimal path may take (`|n| < 2^22`, step `stride`), the
    /// boundary, and neighbours one ulp away (which it must refuse), against `{:?}`.
    fn check_hundredths(stride: usize) {
        let limit = 1i32 << 22;
        let edges = [0, 1, 2, 99, 100, 101, limit - 1, limit, limit + 1];
        let ns = (-limit - 2..=limit + 2)
            .step_by(stride)
            .chain(edges.iter().flat_map(|&e| [e, -e]));
        for n in ns {
            let v = n as f32 / 100.0;
            for b in [
                v.to_bits(),
                v.to_bits().wrapping_add(1),
                v.to_bits().wrapping_sub(1),
            ] {
                let v = f32::from_bits(b);
                if v.is_finite() {
                    assert_eq!(debug(v), format!("{v:?}"), "n {n}, bits {b:#x}");
                }
            }
        }
    }

    #[test]
    fn hundredths_are_written_as_debug_writes_them() {
        check_hundredths(97);
    }

    /// [`check_hundredths`] on all of them: `cargo test --release -p inbetween_format --lib --
    /// --ignored`.
    #[test]
    #[ignore = "seconds in release"]
    fn hundredths_sweep() {
        check_hundredths(1);
    }

    #[test]
    fn integers_are_written_in_decimal() {
        let edges = [0, 9, 10, 99_999_999, 100_000_000, 100_000_001, u32::MAX];
        for v in (0..1_000_000).step_by(7).chain(edges) {
            let mut dst = [0; U32_WINDOW];
            let len = write_u32(&mut dst, v);
            assert_eq!(ascii(&dst[..len]), v.to_string());
        }
    }

    #[test]
    fn non_finite_floats_are_written_as_ron_writes_them() {
        assert_eq!(debug(f32::NAN), "NaN");
        assert_eq!(debug(-f32::NAN), "-NaN");
        assert_eq!(debug(f32::INFINITY), "inf");
        assert_eq!(debug(f32::NEG_INFINITY), "-inf");
    }
}
