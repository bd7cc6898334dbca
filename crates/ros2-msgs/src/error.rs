//! What can go wrong reading or writing CDR.

/// Why bytes are not a message (or a message cannot be bytes). Offsets count from the
/// start of the buffer, header included, so they point into what was received.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// Fewer bytes than the 4-byte encapsulation header.
    #[error("CDR buffer of {0} bytes is shorter than its 4-byte encapsulation header")]
    ShortHeader(usize),
    /// An encapsulation other than plain CDR (XCDR1) in either byte order.
    #[error(
        "unsupported CDR encapsulation {0:#04x} {1:#04x} (only CDR_BE 0x00 0x00 and CDR_LE 0x00 0x01)"
    )]
    Encapsulation(u8, u8),
    /// The message ends before a field does.
    #[error("CDR message truncated: {needed} bytes needed at offset {at}, {remaining} remain")]
    Truncated {
        /// Where the field starts.
        at: usize,
        /// Bytes it needs.
        needed: usize,
        /// Bytes left.
        remaining: usize,
    },
    /// A string or sequence length that the bytes left cannot hold.
    #[error("length {count} at offset {at} needs at least {needed} bytes, only {remaining} remain")]
    LengthTooLarge {
        /// Where the elements start.
        at: usize,
        /// The length read.
        count: u32,
        /// Bytes that many elements take at least.
        needed: u64,
        /// Bytes left.
        remaining: usize,
    },
    /// A string whose last counted byte is not NUL (or whose length is 0).
    #[error("string at offset {at} does not end in NUL")]
    MissingNul {
        /// Where its characters start.
        at: usize,
    },
    /// A string that is not UTF-8.
    #[error("string at offset {at} is not UTF-8")]
    NotUtf8 {
        /// Where its characters start.
        at: usize,
    },
    /// A `bool` byte other than 0 or 1.
    #[error("bool at offset {at} is {value}, neither 0 nor 1")]
    BadBool {
        /// Where it is.
        at: usize,
        /// The byte.
        value: u8,
    },
    /// A string or sequence too long for CDR's 32-bit length, when writing.
    #[error("{0} elements do not fit CDR's 32-bit length")]
    TooLong(usize),
}
