"""A checker of what a ROS 2 node publishes, from a Cyclone DDS participant that is not the
node's: for each expected topic, that messages come and decode, at what rate, in which
frame, with stamps that do not go back, and that their contents hold together (a scan's
ranges fill its angles, a map's cells fill its size, quaternions are unit, ...).

    ros2_listener.py --domain 77 --duration 5 --json out.json \\
        --expect /odom:nav_msgs/msg/Odometry:odom:15:base_footprint \\
        --expect /map:nav_msgs/msg/OccupancyGrid:map:0 --tf odom:base_footprint

--expect TOPIC:TYPE:FRAME:MINHZ[:CHILD]: FRAME '-' leaves the frame unchecked; MINHZ 0
asks for one message at least; CHILD, for Odometry, the child_frame_id wanted.
--tf PARENT:CHILD: a transform that must be seen on /tf or /tf_static.
Latched topics (/map, /tf_static, /diffbot/status, /amcl_pose) are read reliable and transient local,
so the sample published before this listener joined still arrives; every other topic
best effort, which matches reliable and best-effort writers alike.
Exit 0 iff every check passed. Run with CYCLONEDDS_URI confining Cyclone to loopback."""
import argparse
import json
import math
import sys
import time
from dataclasses import dataclass

from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

import ros2_types as r
from ros2_checks import check_message

LATCHED = ("/map", "/tf_static", "/diffbot/status", "/amcl_pose")
TF_TOPICS = ("/tf", "/tf_static")
POLL = 0.005
# Cyclone's QoS policy ids (dds_qos_policy_id_t) of the policies that commonly keep a
# ROS reader and writer apart.
POLICY_NAMES = {2: "durability", 4: "deadline", 8: "liveliness", 10: "partition",
                11: "reliability", 12: "destination order", 24: "type consistency",
                25: "data representation"}


@dataclass
class Expect:
    topic: str
    type_name: str
    cls: type
    frame: str  # None: not checked
    min_hz: float
    child: str  # None: not checked


def parse_expect(text):
    parts = text.split(":")
    if len(parts) not in (4, 5):
        raise argparse.ArgumentTypeError(f"want TOPIC:TYPE:FRAME:MINHZ[:CHILD], got {text!r}")
    topic, type_name, frame, hz = parts[:4]
    if type_name not in r.TYPES:
        raise argparse.ArgumentTypeError(f"unknown type {type_name!r}; known: {sorted(r.TYPES)}")
    try:
        min_hz = float(hz)
    except ValueError:
        raise argparse.ArgumentTypeError(f"MINHZ {hz!r} is not a number") from None
    if not math.isfinite(min_hz) or min_hz < 0:
        raise argparse.ArgumentTypeError(f"MINHZ {hz!r} must be >= 0")
    topic = "/" + topic.lstrip("/")
    child = parts[4] if len(parts) == 5 and parts[4] != "-" else None
    return Expect(topic, type_name, r.TYPES[type_name], None if frame == "-" else frame,
                  min_hz, child)


def parse_tf(text):
    parts = text.split(":")
    if len(parts) != 2 or not all(parts):
        raise argparse.ArgumentTypeError(f"want PARENT:CHILD, got {text!r}")
    return tuple(parts)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--json", metavar="OUT")
    p.add_argument("--expect", type=parse_expect, action="append", default=[])
    p.add_argument("--tf", type=parse_tf, action="append", default=[])
    args = p.parse_args(argv)
    if not args.expect and not args.tf:
        p.error("nothing to check: give --expect or --tf")
    return args


def reader_qos(topic):
    return r.qos_latched(10) if topic in LATCHED else r.qos_any_volatile(100)


class TopicCheck:
    """The observations of one topic."""

    def __init__(self, expect, reader, hidden=False):
        self.expect = expect
        self.reader = reader
        # A /tf or /tf_static read only for --tf: not reported as a topic of its own.
        self.hidden = hidden
        self.count = 0
        self.first = self.last = None
        self.frames = []
        self.children = []
        self.monotonic = True
        self.last_stamp = {}
        self.problems = {}
        self.transforms = set()

    def problem(self, text):
        self.problems[text] = self.problems.get(text, 0) + 1

    def poll(self, now):
        try:
            samples = self.reader.take(100)
        except Exception as e:  # a sample that would not decode
            self.problem(f"decode: {type(e).__name__}: {e}")
            return
        for msg in samples:
            if isinstance(msg, self.expect.cls):
                self.on_message(msg, now)

    def on_message(self, msg, now):
        self.count += 1
        self.first = now if self.first is None else self.first
        self.last = now
        for key, frame, stamp in stamped_parts(msg):
            if frame is not None and frame not in self.frames:
                self.frames.append(frame)
            if frame is not None and self.expect.frame is not None and frame != self.expect.frame:
                self.problem(f"frame {frame!r}, want {self.expect.frame!r}")
            t = r.stamp_to_seconds(stamp)
            if key in self.last_stamp and t < self.last_stamp[key]:
                self.monotonic = False
                self.problem(f"stamp went back {self.last_stamp[key] - t:.6f} s")
            self.last_stamp[key] = t
        if isinstance(msg, r.TFMessage):
            self.transforms.update((tf.header.frame_id, tf.child_frame_id) for tf in msg.transforms)
        if isinstance(msg, r.Odometry):
            self.on_odometry(msg)
        for text in check_message(self.expect.topic, msg):
            self.problem(text)

    def on_odometry(self, msg):
        child = msg.child_frame_id
        if child not in self.children:
            self.children.append(child)
        want = self.expect.child
        if want is not None and child != want:
            self.problem(f"child_frame_id {child!r}, want {want!r}")
        if want is None and (not child or child == msg.header.frame_id):
            self.problem(f"child_frame_id {child!r} with frame {msg.header.frame_id!r}")

    def rate(self):
        if self.count < 2 or self.last <= self.first:
            return None
        return (self.count - 1) / (self.last - self.first)

    def result(self):
        e, rate = self.expect, self.rate()
        problems = dict(self.problems)
        if self.count == 0:
            problems["no message"] = 1
        elif e.min_hz > 0 and (rate is None or rate < e.min_hz):
            shown = "n/a" if rate is None else f"{rate:.2f}"
            problems[f"rate {shown} Hz < {e.min_hz} Hz"] = 1
        problems.update(self.qos_problems())
        out = {
            "type": e.type_name,
            "count": self.count,
            "rate_hz": rate,
            "frames": self.frames,
            "stamps_monotonic": self.monotonic,
            "writers": self.reader.get_subscription_matched_status().total_count,
            "problems": [k if n == 1 else f"{k} (x{n})" for k, n in problems.items()],
        }
        if e.cls is r.Odometry:
            out["child_frames"] = self.children
        out["ok"] = not out["problems"]
        return out

    def qos_problems(self):
        # A writer whose QoS cannot serve this reader (e.g. /map volatile) never matches:
        # name the reason rather than only "no message".
        st = self.reader.get_requested_incompatible_qos_status()
        if st.total_count:
            policy = POLICY_NAMES.get(st.last_policy_id, f"policy id {st.last_policy_id}")
            return {f"incompatible QoS ({policy}) with {st.total_count} writer(s)": 1}
        return {}


def stamped_parts(msg):
    """(key, frame, stamp) for each stamp in msg: the key keeps each transform's stamps
    apart, since a TFMessage interleaves frames."""
    if isinstance(msg, r.TFMessage):
        return [((t.header.frame_id, t.child_frame_id), t.header.frame_id, t.header.stamp)
                for t in msg.transforms]
    if isinstance(msg, r.Clock):
        return [(None, None, msg.clock)]
    h = getattr(msg, "header", None)
    return [(None, h.frame_id, h.stamp)] if isinstance(h, r.Header) else []


def make_checks(dp, args):
    def check(e, hidden=False):
        topic = Topic(dp, r.dds_topic(e.topic), e.cls)
        return TopicCheck(e, DataReader(dp, topic, qos=reader_qos(e.topic)), hidden)

    checks = [check(e) for e in args.expect]
    if args.tf:
        listed = {e.topic for e in args.expect}
        for topic in TF_TOPICS:
            if topic not in listed:
                e = Expect(topic, "tf2_msgs/msg/TFMessage", r.TFMessage, None, 0.0, None)
                checks.append(check(e, hidden=True))
    return checks


def listen(checks, duration):
    end = time.monotonic() + duration
    while time.monotonic() < end:
        now = time.monotonic()
        for c in checks:
            c.poll(now)
        time.sleep(POLL)


def build_report(checks, args, duration):
    topics = {c.expect.topic: c.result() for c in checks if not c.hidden}
    seen = set().union(*(c.transforms for c in checks if c.expect.topic in TF_TOPICS))
    tf = {f"{p}:{ch}": (p, ch) in seen for p, ch in args.tf}
    ok = all(t["ok"] for t in topics.values()) and all(tf.values())
    return {"ok": ok, "duration": duration, "topics": topics, "tf": tf,
            "tf_seen": sorted(f"{p}:{ch}" for p, ch in seen)}


def main(argv=None):
    args = parse_args(argv)
    dp = DomainParticipant(args.domain)
    checks = make_checks(dp, args)
    listen(checks, args.duration)
    report = build_report(checks, args, args.duration)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            f.write(json.dumps(report, indent=2) + "\n")
    for name, t in report["topics"].items():
        rate = "-" if t["rate_hz"] is None else f"{t['rate_hz']:.1f} Hz"
        state = "ok" if t["ok"] else "FAIL " + "; ".join(t["problems"])
        print(f"{name}: {t['count']} msgs, {rate}, frames {t['frames']}: {state}", flush=True)
    for pair, seen in report["tf"].items():
        print(f"tf {pair}: {'seen' if seen else 'FAIL not seen'}", flush=True)
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
