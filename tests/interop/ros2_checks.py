"""Whether a decoded ROS 2 message holds together, beyond decoding: what a consumer (RViz,
Nav2, a base controller) would trip over. Each check returns problem strings, [] if none;
the strings carry no numbers that change per message, so the listener can count repeats."""
import math

import ros2_types as r

# diffbot's /diffbot/status words (docs: `WORD` or `WORD: detail`).
STATUS_WORDS = (
    "waiting", "accepted", "following", "replanning", "blocked", "reached", "gave_up",
    "stopped",
)
UNIT_TOLERANCE = 1e-3


def _finite(*values):
    return all(math.isfinite(v) for v in values)


def _pose(pose, what):
    p, q = pose.position, pose.orientation
    if not _finite(p.x, p.y, p.z, q.x, q.y, q.z, q.w):
        return [f"{what}: non-finite pose"]
    if abs(r.quaternion_norm(q) - 1.0) > UNIT_TOLERANCE:
        return [f"{what}: orientation is not a unit quaternion"]
    return []


def _twist(t, what):
    ok = _finite(t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z)
    return [] if ok else [f"{what}: non-finite twist"]


def check_odometry(msg):
    out = _pose(msg.pose.pose, "pose") + _twist(msg.twist.twist, "twist")
    if not _finite(*msg.pose.covariance, *msg.twist.covariance):
        out.append("non-finite covariance")
    return out


def check_path(msg):
    out = []
    for ps in msg.poses:
        if ps.header.frame_id not in ("", msg.header.frame_id):
            out.append(f"a pose in frame {ps.header.frame_id!r} in a path in "
                       f"{msg.header.frame_id!r}")
        out.extend(_pose(ps.pose, "path pose"))
    return sorted(set(out))


def check_grid(msg):
    info, out = msg.info, []
    if not (math.isfinite(info.resolution) and info.resolution > 0):
        out.append("resolution not positive")
    if len(msg.data) != info.width * info.height:
        out.append("data length is not width x height")
    if any(v < -1 or v > 100 for v in msg.data):
        out.append("cell value outside -1..100")
    return out + _pose(info.origin, "origin")


def check_scan(msg):
    out = []
    if not (msg.angle_increment > 0 and math.isfinite(msg.angle_increment)):
        return ["angle_increment not positive"]
    beams = int(round((msg.angle_max - msg.angle_min) / msg.angle_increment)) + 1
    if len(msg.ranges) != beams:
        out.append("ranges do not fill angle_min..angle_max")
    if msg.intensities and len(msg.intensities) != len(msg.ranges):
        out.append("intensities and ranges differ in length")
    if not (0 <= msg.range_min < msg.range_max):
        out.append("range_min..range_max empty")
    # REP 117: +-inf and NaN are the ways to say "no return"; a finite reading must be
    # in range.
    if any(math.isfinite(d) and not (msg.range_min <= d <= msg.range_max) for d in msg.ranges):
        out.append("finite range outside range_min..range_max")
    return out


def check_joints(msg):
    n = len(msg.name)
    if any(len(s) not in (0, n) for s in (msg.position, msg.velocity, msg.effort)):
        return ["position/velocity/effort not as long as name"]
    return []


def check_tf(msg):
    out = []
    for t in msg.transforms:
        tr, q = t.transform.translation, t.transform.rotation
        if not t.child_frame_id or t.child_frame_id == t.header.frame_id:
            out.append(f"transform {t.header.frame_id!r} -> {t.child_frame_id!r}")
        if not _finite(tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w):
            out.append("non-finite transform")
        elif abs(r.quaternion_norm(q) - 1.0) > UNIT_TOLERANCE:
            out.append("rotation is not a unit quaternion")
    return out


def check_status(msg):
    word = msg.data.split(":", 1)[0].strip()
    return [] if word in STATUS_WORDS else [f"status word {word!r} not one of {STATUS_WORDS}"]


CHECKS = {
    r.Odometry: check_odometry,
    r.Path: check_path,
    r.OccupancyGrid: check_grid,
    r.LaserScan: check_scan,
    r.JointState: check_joints,
    r.TFMessage: check_tf,
    r.PoseStamped: lambda m: _pose(m.pose, "pose"),
    r.PoseWithCovarianceStamped: lambda m: _pose(m.pose.pose, "pose"),
    r.PoseArray: lambda m: [p for q in m.poses for p in _pose(q, "a pose")],
    r.Twist: lambda m: _twist(m, "twist"),
    r.TwistStamped: lambda m: _twist(m.twist, "twist"),
}


def check_message(topic, msg):
    if topic == "/diffbot/status" and isinstance(msg, r.String):
        return check_status(msg)
    check = CHECKS.get(type(msg))
    return check(msg) if check else []
