//! The OMG CDR encoding ROS 2 messages travel in (XCDR1, little-endian): a 4-byte
//! encapsulation header, then every primitive aligned to its own size counted from the
//! end of that header, strings as a `u32` length that counts the closing NUL, sequences
//! as a `u32` count before their elements, fixed arrays without one.

/// A message being encoded.
#[derive(Debug, Clone)]
pub(crate) struct Cdr {
    buf: Vec<u8>,
}

/// CDR_LE: plain CDR, little-endian, no options.
const HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

impl Cdr {
    pub(crate) fn new() -> Self {
        Self {
            buf: HEADER.to_vec(),
        }
    }

    /// The encoded message.
    pub(crate) fn finish(self) -> Vec<u8> {
        self.buf
    }

    fn align(&mut self, size: usize) {
        while !(self.buf.len() - HEADER.len()).is_multiple_of(size) {
            self.buf.push(0);
        }
    }

    pub(crate) fn i8(&mut self, v: i8) {
        self.buf.extend(v.to_le_bytes());
    }

    pub(crate) fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    pub(crate) fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend(v.to_le_bytes());
    }

    pub(crate) fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend(v.to_le_bytes());
    }

    pub(crate) fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend(v.to_le_bytes());
    }

    pub(crate) fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend(v.to_le_bytes());
    }

    /// A sequence's element count.
    pub(crate) fn len(&mut self, n: usize) {
        self.u32(u32::try_from(n).expect("no message holds 2³² elements"));
    }

    pub(crate) fn string(&mut self, s: &str) {
        self.len(s.len() + 1);
        self.buf.extend(s.as_bytes());
        self.buf.push(0);
    }

    /// A byte sequence (`uint8[]`, `int8[]`).
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        self.len(b.len());
        self.buf.extend(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_align_from_the_end_of_the_header() {
        let mut c = Cdr::new();
        c.bool(true); // offset 0
        c.f64(1.0); // padded to 8
        c.string("ab"); // length 3 at 16, then "ab\0"
        c.i32(-1); // padded from 23 to 24
        let b = c.finish();
        assert_eq!(&b[..4], &HEADER);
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
}
