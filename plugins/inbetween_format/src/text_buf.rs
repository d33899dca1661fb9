//! The fast writer's output: bytes written into a slice of one preallocated buffer, and into a
//! `Vec` of its own once that slice is full.
//!
//! One buffer for the whole document lets two threads write its halves side by side in place
//! (each into its own part of the buffer); closing the gap between them is one `memmove`, where
//! joining two `String`s cost a copy into pages never touched before, which on this machine is
//! mostly page faults. Writing into a slice also lets numbers be stored as whole words
//! ([`crate::number_text`]).

use crate::number_text::{F32_WINDOW, U32_WINDOW, write_f32, write_u32};

/// Text written into `region`, then into `spill` once `region` is full.
pub struct TextBuf<'a> {
    region: &'a mut [u8],
    /// Bytes of `region` written.
    len: usize,
    /// What did not fit, in order after `region[..len]`. Once anything is here, `region` is
    /// left empty so that nothing later lands before it.
    spill: Vec<u8>,
}

impl<'a> TextBuf<'a> {
    /// An empty text writing into `region` first.
    pub fn new(region: &'a mut [u8]) -> Self {
        TextBuf {
            region,
            len: 0,
            spill: Vec::new(),
        }
    }

    /// `(bytes written into the region, the bytes after them)`.
    pub fn into_parts(self) -> (usize, Vec<u8>) {
        (self.len, self.spill)
    }

    /// Appends `bytes`.
    #[inline]
    pub fn push_bytes(&mut self, bytes: &[u8]) {
        match self.region.get_mut(self.len..self.len + bytes.len()) {
            Some(dst) => {
                dst.copy_from_slice(bytes);
                self.len += bytes.len();
            }
            None => self.spill(bytes),
        }
    }

    #[cold]
    fn spill(&mut self, bytes: &[u8]) {
        self.region = &mut [];
        self.spill.extend_from_slice(bytes);
    }

    /// Appends `s`.
    #[inline]
    pub fn push_str(&mut self, s: &str) {
        self.push_bytes(s.as_bytes());
    }

    /// Appends `c`.
    #[inline]
    pub fn push(&mut self, c: char) {
        if c.is_ascii() {
            self.push_bytes(&[c as u8]);
        } else {
            self.push_str(c.encode_utf8(&mut [0; 4]));
        }
    }

    /// The first `len` bytes of `bytes`, copied as a whole array where there is room.
    #[inline]
    pub fn push_prefix<const N: usize>(&mut self, bytes: &[u8; N], len: usize) {
        match self.window::<N>() {
            Some(dst) => {
                *dst = *bytes;
                self.len += len.min(N);
            }
            None => self.push_bytes(&bytes[..len.min(N)]),
        }
    }

    /// Appends `value` as `{:?}` writes it ([`write_f32`]).
    #[inline]
    pub fn push_f32(&mut self, value: f32) {
        self.push_written(|dst: &mut [u8; F32_WINDOW]| write_f32(dst, value));
    }

    /// Appends `value` in decimal.
    #[inline]
    pub fn push_u32(&mut self, value: u32) {
        self.push_written(|dst: &mut [u8; U32_WINDOW]| write_u32(dst, value));
    }

    /// Appends what `write` writes into a window of `N` bytes (returning its length): in place
    /// where the region has the room, else through a copy.
    #[inline]
    fn push_written<const N: usize>(&mut self, write: impl Fn(&mut [u8; N]) -> usize) {
        match self.window::<N>() {
            Some(dst) => self.len += write(dst).min(N),
            None => {
                let mut dst = [0; N];
                let len = write(&mut dst).min(N);
                self.push_bytes(&dst[..len]);
            }
        }
    }

    /// The next `N` bytes of the region, if it has them (what is written past the text's end
    /// there is scratch).
    #[inline]
    fn window<const N: usize>(&mut self) -> Option<&mut [u8; N]> {
        self.region.get_mut(self.len..self.len + N)?.try_into().ok()
    }

    /// The unwritten rest of the region, unless text has spilled past it.
    pub fn unwritten(&mut self) -> Option<&mut [u8]> {
        if !self.spill.is_empty() {
            return None;
        }
        self.region.get_mut(self.len..)
    }

    /// Marks the next `bytes` of the region written (by whoever filled
    /// [`TextBuf::unwritten`]).
    pub fn advance(&mut self, bytes: usize) {
        self.len = (self.len + bytes).min(self.region.len());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(buf: &[u8], parts: (usize, Vec<u8>)) -> String {
        let mut bytes = buf[..parts.0].to_vec();
        bytes.extend_from_slice(&parts.1);
        String::from_utf8(bytes).expect("ASCII and pushed chars")
    }

    #[test]
    fn text_runs_on_into_the_spill_in_order() {
        for size in [0, 1, 5, 17, 40, 200] {
            let mut buf = vec![0u8; size];
            let mut t = TextBuf::new(&mut buf);
            t.push_str("ab");
            t.push_f32(-12.5);
            t.push('é');
            t.push_u32(40_000);
            t.push_prefix(b",\n      ........", 8);
            t.push_f32(1.0e-7);
            t.push_str("z");
            let parts = t.into_parts();
            assert_eq!(
                text(&buf, parts),
                "ab-12.5é40000,\n      1e-7z",
                "region of {size} bytes"
            );
        }
    }

    #[test]
    fn unwritten_space_is_offered_only_before_a_spill() {
        let mut buf = vec![0u8; 10];
        let mut t = TextBuf::new(&mut buf);
        t.push_str("abc");
        assert_eq!(t.unwritten().map(|r| r.len()), Some(7));
        if let Some(r) = t.unwritten() {
            r[..2].copy_from_slice(b"de");
        }
        t.advance(2);
        t.push_str("0123456789");
        assert!(t.unwritten().is_none());
        let parts = t.into_parts();
        assert_eq!(text(&buf, parts), "abcde0123456789");
    }
}
