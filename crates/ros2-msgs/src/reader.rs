//! The CDR reader: XCDR1 in either byte order, checked at every step, so that bytes
//! off the wire can be anything.

use crate::CdrError;

const HEADER_LEN: usize = 4;

/// A message being decoded. Every read checks what remains first; a length is
/// checked against the bytes left before anything is allocated for it.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    buf: &'a [u8],
    /// Offset in `buf` of the next byte (header included).
    pos: usize,
    big_endian: bool,
}

macro_rules! aligned {
    ($($(#[$m:meta])* $name:ident: $ty:ty),* $(,)?) => {$(
        $(#[$m])*
        ///
        /// # Errors
        /// [`CdrError::Truncated`] when the message ends first.
        pub fn $name(&mut self) -> Result<$ty, CdrError> {
            let b = self.aligned_array::<{ size_of::<$ty>() }>()?;
            Ok(if self.big_endian { <$ty>::from_be_bytes(b) } else { <$ty>::from_le_bytes(b) })
        }
    )*};
}

impl<'a> Reader<'a> {
    /// A reader of `buf`, which starts with the encapsulation header: CDR_BE
    /// (0x00 0x00) or CDR_LE (0x00 0x01); the two option bytes are ignored.
    ///
    /// # Errors
    /// [`CdrError::ShortHeader`] or [`CdrError::Encapsulation`].
    pub fn new(buf: &'a [u8]) -> Result<Self, CdrError> {
        let big_endian = match buf {
            [0x00, 0x00, _, _, ..] => true,
            [0x00, 0x01, _, _, ..] => false,
            [a, b, _, _, ..] => return Err(CdrError::Encapsulation(*a, *b)),
            _ => return Err(CdrError::ShortHeader(buf.len())),
        };
        Ok(Self {
            buf,
            pos: HEADER_LEN,
            big_endian,
        })
    }

    /// Whether the message is big-endian (CDR_BE).
    pub fn is_big_endian(&self) -> bool {
        self.big_endian
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    pub(crate) fn take(&mut self, n: usize) -> Result<&'a [u8], CdrError> {
        if n > self.remaining() {
            return Err(CdrError::Truncated {
                at: self.pos,
                needed: n,
                remaining: self.remaining(),
            });
        }
        let out = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(out)
    }

    fn align(&mut self, size: usize) -> Result<(), CdrError> {
        let pad = (size - (self.pos - HEADER_LEN) % size) % size;
        self.take(pad).map(|_| ())
    }

    fn aligned_array<const N: usize>(&mut self) -> Result<[u8; N], CdrError> {
        self.align(N)?;
        let mut out = [0; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    /// An `int8`.
    ///
    /// # Errors
    /// [`CdrError::Truncated`] when the message ends first.
    pub fn i8(&mut self) -> Result<i8, CdrError> {
        Ok(i8::from_le_bytes(self.aligned_array::<1>()?))
    }

    /// A `uint8`.
    ///
    /// # Errors
    /// [`CdrError::Truncated`] when the message ends first.
    pub fn u8(&mut self) -> Result<u8, CdrError> {
        Ok(self.aligned_array::<1>()?[0])
    }

    /// A `bool`, which must be 0 or 1.
    ///
    /// # Errors
    /// [`CdrError::Truncated`], or [`CdrError::BadBool`] for any other byte.
    pub fn bool(&mut self) -> Result<bool, CdrError> {
        let at = self.pos;
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            value => Err(CdrError::BadBool { at, value }),
        }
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

    /// A sequence's element count, checked: `count` elements of at least `min_size`
    /// bytes each must fit in what remains.
    ///
    /// # Errors
    /// [`CdrError::Truncated`] or [`CdrError::LengthTooLarge`].
    pub fn sequence_len(&mut self, min_size: usize) -> Result<usize, CdrError> {
        let count = self.u32()?;
        let needed = u64::from(count) * min_size as u64;
        if needed > self.remaining() as u64 {
            return Err(CdrError::LengthTooLarge {
                at: self.pos,
                count,
                needed,
                remaining: self.remaining(),
            });
        }
        // Fits in what remains, so in a usize.
        Ok(count as usize)
    }

    /// A `string`: a length counting the NUL, the UTF-8 bytes, the NUL.
    ///
    /// # Errors
    /// [`CdrError::Truncated`], [`CdrError::LengthTooLarge`], [`CdrError::MissingNul`]
    /// or [`CdrError::NotUtf8`].
    pub fn string(&mut self) -> Result<String, CdrError> {
        let n = self.sequence_len(1)?;
        let at = self.pos;
        let bytes = self.take(n)?;
        let Some((0, text)) = bytes.split_last() else {
            return Err(CdrError::MissingNul { at });
        };
        let text = std::str::from_utf8(text).map_err(|_| CdrError::NotUtf8 { at })?;
        Ok(text.to_owned())
    }

    /// A byte sequence (`uint8[]`).
    ///
    /// # Errors
    /// [`CdrError::Truncated`] or [`CdrError::LengthTooLarge`].
    pub fn bytes(&mut self) -> Result<Vec<u8>, CdrError> {
        let n = self.sequence_len(1)?;
        Ok(self.take(n)?.to_vec())
    }
}
