//! ROS 2 messages as typed Rust structs and the CDR codec they travel in, both ways:
//! what diffbot writes into MCAP files and what its ROS 2 node sends and receives over
//! DDS. No ROS installation is needed.
//!
//! The codec is OMG CDR as ROS 2 uses it (XCDR1): a 4-byte encapsulation header
//! (CDR_LE `00 01` or CDR_BE `00 00`, two option bytes), then every primitive aligned
//! to its own size counted from the end of that header. [`Writer`] writes CDR_LE;
//! [`Reader`] reads either and is safe on any bytes: a bad header, a truncated message,
//! a length larger than what remains (checked before anything is allocated), a string
//! without its NUL or not UTF-8 are each a [`CdrError`], never a panic.
//!
//! The types live in modules named after their ROS 2 packages, with the fields, names
//! and order of their `.msg` files; each is a [`Message`] with its ROS 2 name and the
//! DDS type name ROS 2 gives it.
//!
//! ```
//! use ros2_msgs::geometry_msgs::{Twist, Vector3};
//! use ros2_msgs::{Message, dds_topic_name};
//!
//! let cmd = Twist {
//!     linear: Vector3 { x: 0.2, y: 0.0, z: 0.0 },
//!     angular: Vector3 { x: 0.0, y: 0.0, z: -0.5 },
//! };
//! let bytes = cmd.to_cdr().unwrap();
//! assert_eq!(bytes.len(), 4 + 6 * 8);
//! assert_eq!(Twist::from_cdr(&bytes).unwrap(), cmd);
//! assert_eq!(Twist::dds_type_name(), "geometry_msgs::msg::dds_::Twist_");
//! assert_eq!(dds_topic_name("/cmd_vel").unwrap(), "rt/cmd_vel");
//! // Hostile bytes are an error, not a panic.
//! assert!(Twist::from_cdr(&bytes[..20]).is_err());
//! ```

mod error;
mod field;
mod msgs;
mod names;
mod reader;
mod writer;

pub use error::CdrError;
pub use field::Field;
pub use msgs::*;
pub use names::{TopicNameError, dds_topic_name, dds_type_name};
pub use reader::Reader;
pub use writer::Writer;

/// A ROS 2 message type.
pub trait Message: Field {
    /// Its ROS 2 name, `pkg/msg/Type`.
    const NAME: &'static str;

    /// The message as CDR_LE, encapsulation header included.
    ///
    /// # Errors
    /// [`CdrError::TooLong`] if a string or sequence holds 2³² elements or more.
    fn to_cdr(&self) -> Result<Vec<u8>, CdrError> {
        let mut w = Writer::new();
        self.encode(&mut w);
        w.finish()
    }

    /// The message in `bytes` (CDR_LE or CDR_BE, header included). Bytes after it are
    /// ignored: DDS pads a payload to a multiple of 4.
    ///
    /// # Errors
    /// [`CdrError`] when the bytes are not one.
    fn from_cdr(bytes: &[u8]) -> Result<Self, CdrError> {
        Self::decode(&mut Reader::new(bytes)?)
    }

    /// The DDS type name ROS 2 registers it under, `pkg::msg::dds_::Type_`.
    fn dds_type_name() -> String {
        dds_type_name(Self::NAME)
    }
}
