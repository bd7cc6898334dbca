//! Byte layouts worked out by hand from the CDR rules, not from the writer.

use ros2_msgs::Message;
use ros2_msgs::builtin_interfaces::Time;
use ros2_msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion, Twist, Vector3};
use ros2_msgs::sensor_msgs::LaserScan;
use ros2_msgs::std_msgs::Header;

fn le64(xs: &[f64]) -> Vec<u8> {
    xs.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[test]
fn a_twist_is_the_header_and_six_little_endian_doubles() {
    let t = Twist {
        linear: Vector3 {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        },
        angular: Vector3 {
            x: -1.0,
            y: -2.0,
            z: 0.5,
        },
    };
    let mut want = vec![0x00, 0x01, 0x00, 0x00];
    want.extend(le64(&[1.0, 2.0, 3.0, -1.0, -2.0, 0.5]));
    assert_eq!(t.to_cdr().unwrap(), want);
}

fn pose_stamped() -> PoseStamped {
    PoseStamped {
        header: Header::new(Time { sec: 7, nanosec: 9 }, "ab"),
        pose: Pose {
            position: Point {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.5,
                w: -0.5,
            },
        },
    }
}

#[test]
fn a_header_string_pads_the_next_double_to_eight_past_the_encapsulation() {
    let mut want = vec![0x00, 0x01, 0x00, 0x00];
    want.extend(7i32.to_le_bytes()); // body 0
    want.extend(9u32.to_le_bytes()); // body 4
    want.extend(3u32.to_le_bytes()); // body 8: "ab" and its NUL
    want.extend(b"ab\0"); // body 12..15
    want.push(0); // body 15: pad to 16
    want.extend(le64(&[1.0, 2.0, 3.0, 0.0, 0.0, 0.5, -0.5]));
    assert_eq!(want.len(), 4 + 16 + 7 * 8);
    assert_eq!(pose_stamped().to_cdr().unwrap(), want);
}

#[test]
fn a_scan_pads_its_floats_to_four_and_counts_its_sequences() {
    let s = LaserScan {
        header: Header::new(Time { sec: 1, nanosec: 2 }, "l"),
        angle_min: 0.5,
        ranges: vec![1.5, 2.5],
        ..LaserScan::default()
    };
    let mut want = vec![0x00, 0x01, 0x00, 0x00];
    want.extend(1i32.to_le_bytes());
    want.extend(2u32.to_le_bytes());
    want.extend(2u32.to_le_bytes());
    want.extend(b"l\0\0\0"); // "l", NUL, two bytes of padding
    for x in [0.5f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0] {
        want.extend(x.to_le_bytes());
    }
    want.extend(2u32.to_le_bytes());
    want.extend(1.5f32.to_le_bytes());
    want.extend(2.5f32.to_le_bytes());
    want.extend(0u32.to_le_bytes());
    assert_eq!(s.to_cdr().unwrap(), want);
}

#[test]
fn big_endian_messages_decode() {
    // CDR_BE with nonzero option bytes, which are ignored.
    let mut be = vec![0x00, 0x00, 0x12, 0x34];
    be.extend(7i32.to_be_bytes());
    be.extend(9u32.to_be_bytes());
    be.extend(3u32.to_be_bytes());
    be.extend(b"ab\0");
    be.push(0);
    for x in [1.0f64, 2.0, 3.0, 0.0, 0.0, 0.5, -0.5] {
        be.extend(x.to_be_bytes());
    }
    assert_eq!(PoseStamped::from_cdr(&be).unwrap(), pose_stamped());
    // The same bytes read as little-endian are not that message.
    be[1] = 0x01;
    assert_ne!(PoseStamped::from_cdr(&be).ok(), Some(pose_stamped()));
}

#[test]
fn big_endian_sequences_and_floats_decode() {
    let mut be = vec![0x00, 0x00, 0x00, 0x00];
    be.extend(0i32.to_be_bytes());
    be.extend(0u32.to_be_bytes());
    be.extend(1u32.to_be_bytes());
    be.extend(b"\0\0\0\0"); // "": the NUL, then pad to 4
    for x in [0.25f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0] {
        be.extend(x.to_be_bytes());
    }
    be.extend(2u32.to_be_bytes());
    be.extend(1.5f32.to_be_bytes());
    be.extend(2.5f32.to_be_bytes());
    be.extend(0u32.to_be_bytes());
    let s = LaserScan::from_cdr(&be).unwrap();
    assert_eq!((s.angle_min, s.ranges), (0.25, vec![1.5, 2.5]));
}
