//! The CDR writer: XCDR1 little-endian (CDR_LE), what ROS 2 sends and rosbag2 stores.

use crate::CdrError;

/// CDR_LE: plain CDR, little-endian, no options.
pub(crate) const HEADER_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message being encoded: the 4-byte encapsulation header, then every primitive
/// aligned to its own size counted from the end of that header, strings as a `u32`
/// length that counts the closing NUL, sequences as a `u32` count before their
/// elements, fixed arrays without one.
#[derive(Debug, Clone)]
pub struct Writer {
    buf: Vec<u8>,
    /// The first length that did not fit in a `u32`: writing goes on (so encoders need
    /// not check every call) and [`Writer::finish`] reports it.
    too_long: Option<usize>,
}

impl Default for Writer {
    fn default() -> Self {
        Self::new()
    }
}

macro_rules! aligned {
    ($($(#[$m:meta])* $name:ident: $ty:ty),* $(,)?) => {$(
        $(#[$m])*
        pub fn $name(&mut self, v: $ty) {
            self.align(size_of::<$ty>());
            self.buf.extend(v.to_le_bytes());
        }
    )*};
}

impl Writer {
    /// An empty CDR_LE message.
    pub fn new() -> Self {
        Self {
            buf: HEADER_LE.to_vec(),
            too_long: None,
        }
    }

    /// The encoded message, header included.
    ///
    /// # Errors
    /// [`CdrError::TooLong`] if a string or sequence held 2³² elements or more.
    pub fn finish(self) -> Result<Vec<u8>, CdrError> {
        match self.too_long {
            Some(n) => Err(CdrError::TooLong(n)),
            None => Ok(self.buf),
        }
    }

    fn align(&mut self, size: usize) {
        while !(self.buf.len() - HEADER_LE.len()).is_multiple_of(size) {
            self.buf.push(0);
        }
    }

    /// An `int8`.
    pub fn i8(&mut self, v: i8) {
        self.buf.extend(v.to_le_bytes());
    }

    /// A `uint8` (or `byte`, `char`).
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A `bool`: one byte, 0 or 1.
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    aligned! {
        /// An `int16`.
        i16: i16,
        /// A `uint16`.
        u16: u16,
        /// An `int32`.
        i32: i32,
        /// A `uint32`.
        u32: u32,
        /// An `int64`.
        i64: i64,
        /// A `uint64`.
        u64: u64,
        /// A `float32`.
        f32: f32,
        /// A `float64`.
        f64: f64,
    }

    /// A sequence's element count.
    pub fn sequence_len(&mut self, n: usize) {
        let v = u32::try_from(n).unwrap_or_else(|_| {
            self.too_long.get_or_insert(n);
            u32::MAX
        });
        self.u32(v);
    }

    /// A `string`: its length counting the NUL, its bytes, the NUL.
    pub fn string(&mut self, s: &str) {
        self.sequence_len(s.len() + 1);
        self.buf.extend(s.as_bytes());
        self.buf.push(0);
    }

    /// A byte sequence (`uint8[]`, `int8[]` as bytes).
    pub fn bytes(&mut self, b: &[u8]) {
        self.sequence_len(b.len());
        self.raw(b);
    }

    /// Bytes as they are: no length, no alignment.
    pub(crate) fn raw(&mut self, b: &[u8]) {
        self.buf.extend(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_align_from_the_end_of_the_header() {
        let mut c = Writer::new();
        c.bool(true); // offset 0
        c.f64(1.0); // padded to 8
        c.string("ab"); // length 3 at 16, then "ab\0"
        c.i32(-1); // padded from 23 to 24
        let b = c.finish().unwrap();
        assert_eq!(&b[..4], &HEADER_LE);
        let body = &b[4..];
        assert_eq!(body[0], 1);
        assert_eq!(&body[1..8], &[0; 7]);
        assert_eq!(&body[8..16], &1.0f64.to_le_bytes());
        assert_eq!(&body[16..20], &3u32.to_le_bytes());
        assert_eq!(&body[20..23], b"ab\0");
        assert_eq!(body[23], 0);
        assert_eq!(&body[24..28], &(-1i32).to_le_bytes());
        assert_eq!(body.len(), 28);
    }

    #[cfg(target_pointer_width = "64")]
    #[test]
    fn a_length_past_u32_is_an_error_not_a_wrapped_count() {
        let mut w = Writer::new();
        w.sequence_len(1 << 32);
        w.string("fine");
        assert_eq!(w.finish(), Err(CdrError::TooLong(1 << 32)));
        let mut w = Writer::new();
        w.sequence_len(u32::MAX as usize);
        assert!(w.finish().is_ok());
    }
}
