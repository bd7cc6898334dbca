"""Decodes every channel of a diffbot MCAP file with the real clients (`mcap` and
`mcap-ros2-support`) and checks it against the run's track log.

usage: check_mcap.py RUN.mcap RUN.track.csv [LAYOUT.json] [--scans RUN.scans.csv]

With a Foxglove layout, every topic its 3D panel shows must be in the file and every
plotted field (`/topic.a.b`) must be a number in that topic's decoded messages.

With a scans file, `/scan` must hold one `sensor_msgs/LaserScan` per row, its stamp and
ranges the row's.

Prints one JSON object: per topic its schema and message count. Exits 1 with the reason
on the first disagreement.
"""
import csv
import json
import math
import struct
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

PER_STEP = {
    "/odom": "nav_msgs/msg/Odometry",
    "/ground_truth": "nav_msgs/msg/Odometry",
    "/reference": "geometry_msgs/msg/PoseStamped",
    "/cmd_vel": "geometry_msgs/msg/TwistStamped",
    "/cmd_vel_actual": "geometry_msgs/msg/TwistStamped",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tracking_error": "diffbot_msgs/msg/TrackingError",
}
LATCHED = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/plan": "nav_msgs/msg/Path",
    "/obstacles": "visualization_msgs/msg/MarkerArray",
    "/tree": "visualization_msgs/msg/MarkerArray",
}


def fail(why):
    print(why, file=sys.stderr)
    sys.exit(1)


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def close(a, b, what, tol=1e-9):
    if abs(a - b) > tol:
        fail(f"{what}: {a} in the MCAP file, {b} in the track log")


def same_angle(a, b, what):
    close(math.atan2(math.sin(a - b), math.cos(a - b)), 0.0, what, 1e-9)


def check_layout(path, decoded):
    with open(path) as f:
        panels = json.load(f)["configById"]
    for pid, panel in panels.items():
        for topic in panel.get("topics", {}):
            if topic not in decoded:
                fail(f"layout {pid}: topic {topic} is not in the file")
        for entry in panel.get("paths", []):
            topic, *fields = entry["value"].split(".")
            if topic not in decoded:
                fail(f"layout {pid}: {entry['value']}: no topic {topic}")
            value = decoded[topic]["messages"][-1][1]
            for name in fields:
                if not hasattr(value, name):
                    fail(f"layout {pid}: {entry['value']}: no field {name}")
                value = getattr(value, name)
            if not isinstance(value, (int, float)):
                fail(f"layout {pid}: {entry['value']} is not a number")


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def check_scans(path, decoded):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if "/scan" not in decoded or decoded["/scan"]["schema"] != "sensor_msgs/msg/LaserScan":
        fail("/scan: missing")
    scans = decoded["/scan"]["messages"]
    if len(scans) != len(rows):
        fail(f"/scan: {len(scans)} messages, {len(rows)} rows in {path}")
    for k in (0, -1):
        _, scan = scans[k]
        row = rows[k]
        stamp = scan.header.stamp.sec + scan.header.stamp.nanosec / 1e9
        close(stamp, float(row["t"]), f"scan {k} stamp", 1e-9)
        # The file's ranges are float32, as the CSV's shortest round-trip text is.
        ranges = [f32(float(row[f"range_{i}"])) for i in range(len(scan.ranges))]
        if len(ranges) != len(scan.ranges) or f"range_{len(ranges)}" in row:
            fail(f"scan {k}: {len(scan.ranges)} ranges")
        for i, (a, b) in enumerate(zip(scan.ranges, ranges)):
            if not (a == b or (math.isnan(a) and math.isnan(b))):
                fail(f"scan {k} range {i}: {a} in the MCAP file, {b} in {path}")
        if not scan.range_min < scan.range_max:
            fail(f"scan {k}: range {scan.range_min}..{scan.range_max}")


def check_localization(rows, decoded):
    """AMCL's topics: one estimate and one cloud per update, in the map frame, the
    estimate the track log's at that instant and its covariance a covariance."""
    if "/amcl_pose" not in decoded:
        return
    kinds = {"/amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
             "/particle_cloud": "geometry_msgs/msg/PoseArray"}
    for topic, kind in kinds.items():
        if decoded.get(topic, {}).get("schema") != kind:
            fail(f"{topic}: not {kind}")
    poses, clouds = decoded["/amcl_pose"]["messages"], decoded["/particle_cloud"]["messages"]
    if len(poses) != len(clouds) or not poses:
        fail(f"{len(poses)} /amcl_pose for {len(clouds)} /particle_cloud")
    by_t = {round(float(r["t"]), 9): r for r in rows}
    for (t_ns, p), (_, c) in zip(poses, clouds):
        if p.header.frame_id != "map" or c.header.frame_id != "map" or not c.poses:
            fail("/amcl_pose or /particle_cloud: not in the map frame, or empty")
        row = by_t.get(round(t_ns / 1e9, 9))
        if row is None:
            fail(f"/amcl_pose at {t_ns} ns: no row then")
        q = p.pose.pose
        close(q.position.x, float(row["x_est"]), "/amcl_pose x", 1e-6)
        close(q.position.y, float(row["y_est"]), "/amcl_pose y", 1e-6)
        cov = p.pose.covariance
        if not (cov[0] >= 0 and cov[7] >= 0 and cov[35] >= 0 and abs(cov[1] - cov[6]) < 1e-12):
            fail(f"/amcl_pose covariance {cov[:8]}...")


def main():
    args = sys.argv[1:]
    scans = None
    if "--scans" in args:
        i = args.index("--scans")
        scans = args[i + 1]
        del args[i:i + 2]
    bag, track = args[0], args[1]
    with open(track, newline="") as f:
        rows = list(csv.DictReader(f))
    decoded = {}
    with open(bag, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        if header.profile != "ros2":
            fail(f"profile {header.profile!r}, not ros2")
        for schema, channel, message, ros in reader.iter_decoded_messages():
            if schema.encoding != "ros2msg" or channel.message_encoding != "cdr":
                fail(f"{channel.topic}: {schema.encoding}/{channel.message_encoding}")
            entry = decoded.setdefault(channel.topic, {"schema": schema.name, "messages": []})
            entry["messages"].append((message.log_time, ros))
    for topic, kind in {**PER_STEP, **LATCHED}.items():
        if topic not in decoded:
            fail(f"{topic}: missing")
        if decoded[topic]["schema"] != kind:
            fail(f"{topic}: schema {decoded[topic]['schema']}, expected {kind}")
        want = len(rows) if topic in PER_STEP else 1
        if len(decoded[topic]["messages"]) != want:
            fail(f"{topic}: {len(decoded[topic]['messages'])} messages, expected {want}")
    for k in (0, -1):
        row = rows[k]
        t_ns, truth = decoded["/ground_truth"]["messages"][k]
        close(t_ns / 1e9, float(row["t"]), f"row {k} stamp", 1e-9)
        stamp = truth.header.stamp.sec + truth.header.stamp.nanosec / 1e9
        close(stamp, float(row["t"]), f"row {k} header stamp", 1e-9)
        p = truth.pose.pose
        close(p.position.x, float(row["x"]), f"row {k} /ground_truth x")
        close(p.position.y, float(row["y"]), f"row {k} /ground_truth y")
        same_angle(yaw(p.orientation), float(row["theta"]), f"row {k} /ground_truth theta")
        _, odom = decoded["/odom"]["messages"][k]
        o = odom.pose.pose
        close(o.position.x, float(row["odom_x"]), f"row {k} /odom x")
        close(o.position.y, float(row["odom_y"]), f"row {k} /odom y")
        same_angle(yaw(o.orientation), float(row["odom_theta"]), f"row {k} /odom theta")
        _, cmd = decoded["/cmd_vel"]["messages"][k]
        close(cmd.twist.linear.x, float(row["v"]), f"row {k} /cmd_vel v")
        close(cmd.twist.angular.z, float(row["omega"]), f"row {k} /cmd_vel omega")
        _, err = decoded["/tracking_error"]["messages"][k]
        close(err.position_error, float(row["position_error"]), f"row {k} position error", 1e-9)
        # map -> odom composed with odom -> base_footprint is the truth, or the
        # localizer's estimate when the robot localized.
        want = ("x_est", "y_est") if "x_est" in row else ("x", "y")
        _, tf = decoded["/tf"]["messages"][k]
        frames = [(x.header.frame_id, x.child_frame_id) for x in tf.transforms]
        if frames != [("map", "odom"), ("odom", "base_footprint")]:
            fail(f"/tf frames {frames}")
        m, b = tf.transforms[0].transform, tf.transforms[1].transform
        a = yaw(m.rotation)
        x = m.translation.x + math.cos(a) * b.translation.x - math.sin(a) * b.translation.y
        y = m.translation.y + math.sin(a) * b.translation.x + math.cos(a) * b.translation.y
        close(x, float(row[want[0]]), f"row {k} map->base x", 1e-9)
        close(y, float(row[want[1]]), f"row {k} map->base y", 1e-9)
    check_localization(rows, decoded)
    if "/walkers" in decoded:
        people = decoded["/walkers"]["messages"]
        if len(people) != len(rows) or not people[0][1].markers:
            fail(f"/walkers: {len(people)} messages for {len(rows)} rows")
    if len(args) > 2:
        check_layout(args[2], decoded)
    if scans:
        check_scans(scans, decoded)
    grid = decoded["/map"]["messages"][0][1]
    if len(grid.data) != grid.info.width * grid.info.height or grid.info.width == 0:
        fail("/map: data does not fill width x height")
    print(json.dumps({t: {"schema": d["schema"], "messages": len(d["messages"])}
                      for t, d in sorted(decoded.items())}))


main()
