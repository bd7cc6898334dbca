"""Decodes every channel of a `diffbot robot --mcap` file with the real clients (`mcap`
and `mcap-ros2-support`) and checks it against the run's NAME.live.csv.

usage: check_live_mcap.py RUN.mcap RUN.live.csv

`/ground_truth` and `/odom` must hold one message per row, their stamps and poses the
row's; `/cmd_vel` the command followed. The node's topics (`/plan`, `/tree`,
`/reference`, `/tracking_error`) must be absent. Prints per topic its schema and message
count as JSON; exits 1 with the reason on the first disagreement.
"""
import csv
import json
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def fail(why):
    print(why, file=sys.stderr)
    sys.exit(1)


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def main(bag, live_csv):
    with open(live_csv) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    decoded = {}
    topics = {}
    with open(bag, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            topics.setdefault(channel.topic, {"schema": schema.name, "messages": 0})
            topics[channel.topic]["messages"] += 1
            decoded.setdefault(channel.topic, []).append((message.log_time, msg))
    for gone in ["/plan", "/tree", "/reference", "/tracking_error"]:
        if gone in topics:
            fail(f"{gone} is in a live robot's file")
    for name, keys in [("/ground_truth", ("x", "y", "theta")), ("/odom", ("x_odom", "y_odom", "theta_odom"))]:
        got = decoded.get(name, [])
        if len(got) != len(rows):
            fail(f"{name}: {len(got)} messages for {len(rows)} rows")
        for (stamp, m), r in zip(got, rows):
            t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            p = m.pose.pose
            if abs(t - r["t"]) > 1e-6 or abs(p.position.x - r[keys[0]]) > 1e-9 \
                    or abs(p.position.y - r[keys[1]]) > 1e-9 \
                    or abs(math.remainder(yaw(p.orientation) - r[keys[2]], 2 * math.pi)) > 1e-9:
                fail(f"{name} at {t}: ({p.position.x}, {p.position.y}) against row {r}")
    for (stamp, m), r in zip(decoded.get("/cmd_vel", []), rows):
        if abs(m.twist.linear.x - r["v_cmd"]) > 1e-12 or abs(m.twist.angular.z - r["omega_cmd"]) > 1e-12:
            fail(f"/cmd_vel at {r['t']}: {m.twist} against row {r}")
    print(json.dumps(topics))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail(__doc__)
    main(sys.argv[1], sys.argv[2])
