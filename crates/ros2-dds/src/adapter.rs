//! The bridge between rustdds' readers and writers and `ros2-msgs`' codec: rustdds keeps
//! the 4-byte encapsulation header apart (as a representation identifier), so the body is
//! handed over without it, and read back with it put in front again.

use std::marker::PhantomData;

use bytes::Bytes;
use ros2_msgs::{CdrError, Message};
use rustdds::RepresentationIdentifier;
use rustdds::no_key::{Decode, DefaultDecoder, DeserializerAdapter, SerializerAdapter};

/// CDR for one message type.
pub struct CdrAdapter<M>(PhantomData<M>);

/// The decoder of one message type.
pub struct CdrDecoder<M>(PhantomData<M>);

impl<M> Clone for CdrDecoder<M> {
    fn clone(&self) -> Self {
        Self(PhantomData)
    }
}

impl<M: Message> SerializerAdapter<M> for CdrAdapter<M> {
    type Error = CdrError;

    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }

    fn to_bytes(value: &M) -> Result<Bytes, CdrError> {
        let mut bytes = value.to_cdr()?;
        // rustdds writes the encapsulation header itself.
        bytes.drain(..4);
        Ok(Bytes::from(bytes))
    }
}

impl<M: Message> DeserializerAdapter<M> for CdrAdapter<M> {
    type Error = CdrError;
    type Decoded = M;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &[
            RepresentationIdentifier::CDR_LE,
            RepresentationIdentifier::CDR_BE,
        ]
    }

    fn transform_decoded(decoded: M) -> M {
        decoded
    }
}

impl<M: Message> DefaultDecoder<M> for CdrAdapter<M> {
    type Decoder = CdrDecoder<M>;
    const DECODER: Self::Decoder = CdrDecoder(PhantomData);
}

impl<'de, M: Message> Decode<'de, M> for CdrDecoder<M> {
    type Error = CdrError;

    fn decode_bytes(
        self,
        input: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<M, CdrError> {
        let mut framed = Vec::with_capacity(input.len() + 4);
        framed.extend(encoding.to_bytes());
        framed.extend([0, 0]);
        framed.extend(input);
        M::from_cdr(&framed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_msgs::geometry_msgs::{Twist, Vector3};

    #[test]
    fn the_body_goes_out_without_its_header_and_comes_back_whole() {
        let twist = Twist {
            linear: Vector3 {
                x: 0.25,
                y: 0.0,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: -1.5,
            },
        };
        let body = CdrAdapter::<Twist>::to_bytes(&twist).unwrap();
        assert_eq!(body.len(), 6 * 8, "no encapsulation header in the body");
        assert_eq!(&body[..8], &0.25f64.to_le_bytes());
        let back = CdrDecoder::<Twist>(PhantomData)
            .decode_bytes(&body, RepresentationIdentifier::CDR_LE)
            .unwrap();
        assert_eq!(back, twist);
        // The same body read as big-endian is other numbers, not an error or a panic.
        let other = CdrDecoder::<Twist>(PhantomData)
            .decode_bytes(&body, RepresentationIdentifier::CDR_BE)
            .unwrap();
        assert_ne!(other, twist);
        // Truncated: an error.
        let cut = CdrDecoder::<Twist>(PhantomData)
            .decode_bytes(&body[..20], RepresentationIdentifier::CDR_LE);
        assert!(cut.is_err());
    }
}
