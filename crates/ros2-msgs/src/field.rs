//! What can be a message's field, and how each kind is written and read.

use crate::{CdrError, Reader, Writer};

/// A type CDR can carry: a primitive, a string, a sequence, a fixed array or a message.
pub trait Field: Sized {
    /// Bytes it takes on the wire at least (padding aside): what a claimed sequence
    /// length is checked against before anything is allocated.
    const WIRE_MIN: usize;

    /// Appends `self` to `w`.
    fn encode(&self, w: &mut Writer);

    /// Reads one from `r`.
    ///
    /// # Errors
    /// [`CdrError`] when the bytes are not one.
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError>;

    /// Appends the elements of a sequence, its count written already. Bytes override
    /// this to copy in one go.
    fn encode_all(items: &[Self], w: &mut Writer) {
        for x in items {
            x.encode(w);
        }
    }

    /// Reads the `n` elements of a sequence, `n` checked against what remains already.
    ///
    /// # Errors
    /// [`CdrError`] when the bytes are not `n` of them.
    fn decode_all(r: &mut Reader<'_>, n: usize) -> Result<Vec<Self>, CdrError> {
        // Reserving is safe only when the in-memory element is no larger than its least
        // wire size (the count was checked against the latter); otherwise let it grow
        // with what is actually decoded.
        let mut out = if size_of::<Self>() <= Self::WIRE_MIN {
            Vec::with_capacity(n)
        } else {
            Vec::new()
        };
        for _ in 0..n {
            out.push(Self::decode(r)?);
        }
        Ok(out)
    }
}

macro_rules! primitive {
    ($($ty:ident),*) => {$(
        impl Field for $ty {
            const WIRE_MIN: usize = size_of::<$ty>();
            fn encode(&self, w: &mut Writer) {
                w.$ty(*self);
            }
            fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
                r.$ty()
            }
        }
    )*};
}

primitive!(bool, i16, u16, i32, u32, i64, u64, f32, f64);

impl Field for u8 {
    const WIRE_MIN: usize = 1;
    fn encode(&self, w: &mut Writer) {
        w.u8(*self);
    }
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
        r.u8()
    }
    fn encode_all(items: &[Self], w: &mut Writer) {
        w.raw(items);
    }
    fn decode_all(r: &mut Reader<'_>, n: usize) -> Result<Vec<Self>, CdrError> {
        Ok(r.take(n)?.to_vec())
    }
}

impl Field for i8 {
    const WIRE_MIN: usize = 1;
    fn encode(&self, w: &mut Writer) {
        w.i8(*self);
    }
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
        r.i8()
    }
    fn encode_all(items: &[Self], w: &mut Writer) {
        for x in items {
            w.i8(*x);
        }
    }
    fn decode_all(r: &mut Reader<'_>, n: usize) -> Result<Vec<Self>, CdrError> {
        Ok(r.take(n)?.iter().map(|b| i8::from_le_bytes([*b])).collect())
    }
}

impl Field for String {
    // The length and the NUL.
    const WIRE_MIN: usize = 5;
    fn encode(&self, w: &mut Writer) {
        w.string(self);
    }
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
        r.string()
    }
}

impl<T: Field> Field for Vec<T> {
    const WIRE_MIN: usize = 4;
    fn encode(&self, w: &mut Writer) {
        w.sequence_len(self.len());
        T::encode_all(self, w);
    }
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
        // Every element takes a byte at least, even one of an empty message (ROS 2
        // gives those a dummy `uint8`).
        let n = r.sequence_len(T::WIRE_MIN.max(1))?;
        T::decode_all(r, n)
    }
}

impl<T: Field + Copy + Default, const N: usize> Field for [T; N] {
    const WIRE_MIN: usize = N * T::WIRE_MIN;
    fn encode(&self, w: &mut Writer) {
        for x in self {
            x.encode(w);
        }
    }
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
        let mut out = [T::default(); N];
        for x in &mut out {
            *x = T::decode(r)?;
        }
        Ok(out)
    }
}

/// Defines a message: the struct, its fields in the order of its `.msg`, and its
/// [`Field`](crate::Field) and [`Message`](crate::Message) impls.
macro_rules! message {
    ($(
        $(#[$m:meta])*
        $name:ident = $ros:literal {
            $($(#[$fm:meta])* $field:ident: $ty:ty),* $(,)?
        }
    )*) => {$(
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            $($(#[$fm])* pub $field: $ty,)*
        }

        impl $crate::Field for $name {
            const WIRE_MIN: usize = 0 $(+ <$ty as $crate::Field>::WIRE_MIN)*;
            fn encode(&self, w: &mut $crate::Writer) {
                $($crate::Field::encode(&self.$field, w);)*
            }
            fn decode(r: &mut $crate::Reader<'_>) -> Result<Self, $crate::CdrError> {
                Ok(Self { $($field: $crate::Field::decode(r)?,)* })
            }
        }

        impl $crate::Message for $name {
            const NAME: &'static str = $ros;
        }
    )*};
}
pub(crate) use message;
