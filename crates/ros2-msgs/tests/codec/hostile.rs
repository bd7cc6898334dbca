//! Bytes that are not messages: each is an error, never a panic or a huge allocation.

use std::fmt::Debug;

use proptest::prelude::*;
use ros2_msgs::geometry_msgs::PoseStamped;
use ros2_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use ros2_msgs::sensor_msgs::{JointState, LaserScan};
use ros2_msgs::std_msgs::{self, Header};
use ros2_msgs::tf2_msgs::TFMessage;
use ros2_msgs::visualization_msgs::MarkerArray;
use ros2_msgs::{CdrError, Field, Message, Writer};

use crate::samples::every_sample;

fn every_truncation_fails<M: Message + Debug>(m: M) {
    let bytes = m.to_cdr().unwrap();
    for k in 0..bytes.len() {
        let e = M::from_cdr(&bytes[..k]).unwrap_err();
        if k < 4 {
            assert_eq!(e, CdrError::ShortHeader(k));
        } else {
            assert!(
                matches!(
                    e,
                    CdrError::Truncated { .. } | CdrError::LengthTooLarge { .. }
                ),
                "{} cut at {k}: {e}",
                M::NAME
            );
        }
    }
}

#[test]
fn a_message_cut_at_any_byte_is_an_error() {
    every_sample!(every_truncation_fails);
}

#[test]
fn unknown_encapsulations_are_refused() {
    for head in [[0x00, 0x02], [0x00, 0x03], [0x01, 0x00], [0xff, 0xff]] {
        let bytes = [head[0], head[1], 0, 0, 0, 0, 0, 0];
        assert_eq!(
            std_msgs::String::from_cdr(&bytes),
            Err(CdrError::Encapsulation(head[0], head[1]))
        );
    }
}

/// A `Header` of "map" followed by a `u32` count of `n`, nothing after.
fn header_then_count(n: u32) -> Vec<u8> {
    let mut b = Header::new(Default::default(), "map").to_cdr().unwrap();
    b.extend(n.to_le_bytes());
    b
}

#[test]
fn a_huge_count_is_refused_before_allocating() {
    for n in [1 << 31, u32::MAX, 2] {
        let b = header_then_count(n);
        for e in [
            Path::from_cdr(&b).unwrap_err(),
            JointState::from_cdr(&b).unwrap_err(),
        ] {
            assert!(
                matches!(e, CdrError::LengthTooLarge { count, .. } if count == n),
                "{e}"
            );
        }
        // A tf message's count is its first field.
        let mut tf = vec![0, 1, 0, 0];
        tf.extend(n.to_le_bytes());
        assert!(matches!(
            TFMessage::from_cdr(&tf),
            Err(CdrError::LengthTooLarge { .. })
        ));
    }
}

#[test]
fn a_count_of_doubles_is_checked_against_their_size() {
    // 2 positions claimed, 12 bytes present: more than 2 bytes, fewer than 16.
    let mut w = Writer::new();
    Header::default().encode(&mut w);
    w.sequence_len(0); // no names
    w.sequence_len(2);
    for _ in 0..3 {
        w.u32(0);
    }
    let b = w.finish().unwrap();
    let e = JointState::from_cdr(&b).unwrap_err();
    assert!(
        matches!(
            e,
            CdrError::LengthTooLarge {
                count: 2,
                needed: 16,
                remaining: 12,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn strings_need_their_nul_and_utf8() {
    let mut b = vec![0, 1, 0, 0];
    b.extend(3u32.to_le_bytes());
    b.extend(b"abc");
    assert_eq!(
        std_msgs::String::from_cdr(&b),
        Err(CdrError::MissingNul { at: 8 })
    );
    let mut b = vec![0, 1, 0, 0];
    b.extend(0u32.to_le_bytes());
    assert_eq!(
        std_msgs::String::from_cdr(&b),
        Err(CdrError::MissingNul { at: 8 })
    );
    let mut b = vec![0, 1, 0, 0];
    b.extend(3u32.to_le_bytes());
    b.extend(b"\xff\xfe\0");
    assert_eq!(
        std_msgs::String::from_cdr(&b),
        Err(CdrError::NotUtf8 { at: 8 })
    );
    let mut b = vec![0, 1, 0, 0];
    b.extend(u32::MAX.to_le_bytes());
    assert!(matches!(
        std_msgs::String::from_cdr(&b),
        Err(CdrError::LengthTooLarge { .. })
    ));
}

#[test]
fn a_bool_is_zero_or_one() {
    let mut b = ros2_msgs::visualization_msgs::Marker::default()
        .to_cdr()
        .unwrap();
    let last = b.len() - 1;
    b[last] = 2;
    assert!(matches!(
        ros2_msgs::visualization_msgs::Marker::from_cdr(&b),
        Err(CdrError::BadBool { value: 2, .. })
    ));
}

fn decode_all(bytes: &[u8]) {
    // Only the absence of a panic is checked: some random bytes are messages.
    let _ = Odometry::from_cdr(bytes);
    let _ = LaserScan::from_cdr(bytes);
    let _ = OccupancyGrid::from_cdr(bytes);
    let _ = PoseStamped::from_cdr(bytes);
    let _ = TFMessage::from_cdr(bytes);
    let _ = JointState::from_cdr(bytes);
    let _ = MarkerArray::from_cdr(bytes);
    let _ = Path::from_cdr(bytes);
}

proptest! {
    #[test]
    fn random_bytes_never_panic(le in any::<bool>(), body in proptest::collection::vec(any::<u8>(), 0..400)) {
        let mut bytes = vec![0, u8::from(le), 0, 0];
        bytes.extend(body);
        decode_all(&bytes);
    }

    #[test]
    fn corrupted_messages_never_panic(at in any::<prop::sample::Index>(), byte in any::<u8>()) {
        let mut bytes = crate::samples::marker_array().to_cdr().unwrap();
        let k = at.index(bytes.len());
        bytes[k] = byte;
        decode_all(&bytes);
        let mut tf = crate::samples::tf_message().to_cdr().unwrap();
        let k = at.index(tf.len());
        tf[k] = byte;
        decode_all(&tf);
    }
}
