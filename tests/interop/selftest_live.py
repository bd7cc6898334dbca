"""ros2_robot.py, fake_nav.py and ros2_listener.py against each other, on Cyclone DDS, in a
network namespace that holds only lo (it runs itself again under `unshare -n`; root
needed), so nothing leaves the machine. Cases:
  open    the navigator reaches the goal: robot exit 0, listener exit 0;
  stamped the same with TwistStamped on /cmd_vel, turning on the way;
  room    the navigator drives into the hidden box: robot exit 1, collided.
Each process is waited for with a timeout and killed if it overruns.

    /tmp/diffbot-ci-interop-venv/bin/python tests/interop/selftest_live.py [CASE ...]"""
import json
import os
import subprocess
import sys
import tempfile

import ros2_types as r

HERE = os.path.dirname(os.path.abspath(__file__))
LISTEN = [
    "--expect", "/odom:nav_msgs/msg/Odometry:odom:15:base_footprint",
    "--expect", "/scan:sensor_msgs/msg/LaserScan:base_scan:4",
    "--expect", "/tf:tf2_msgs/msg/TFMessage:odom:15",
    "--expect", "/tf_static:tf2_msgs/msg/TFMessage:base_footprint:0",
    "--expect", "/map:nav_msgs/msg/OccupancyGrid:map:0",
    "--expect", "/diffbot/status:std_msgs/msg/String:-:0",
    "--tf", "odom:base_footprint", "--tf", "base_footprint:base_scan",
]
# name: (domain, world, robot args, navigator args, /cmd_vel expectation, robot exit)
CASES = {
    "open": (81, "open", [], [], "/cmd_vel:geometry_msgs/msg/Twist:-:10", 0),
    "stamped": (82, "open", ["--twist-stamped", "--start", "1,1,3.0", "--goal", "5,3,1.57"],
                ["--twist-stamped"],
                "/cmd_vel:geometry_msgs/msg/TwistStamped:base_footprint:10", 0),
    "room": (83, "room", [], [], "/cmd_vel:geometry_msgs/msg/Twist:-:10", 1),
}


def script(name, *args):
    return [sys.executable, os.path.join(HERE, name), *args]


def wait_all(procs, timeout):
    codes = []
    for p in procs:
        try:
            codes.append(p.wait(timeout=timeout))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            codes.append("timeout")
    return codes


def run_case(name, tmp):
    domain, world, robot_args, nav_args, cmd_expect, want = CASES[name]
    d = str(domain)
    report = os.path.join(tmp, f"{name}.robot.json")
    heard = os.path.join(tmp, f"{name}.listen.json")
    deadline = "60" if want == 0 else "25"
    procs = [
        subprocess.Popen(script("fake_nav.py", "--domain", d, "--deadline", deadline, *nav_args),
                         stdout=subprocess.DEVNULL),
        subprocess.Popen(script("ros2_listener.py", "--domain", d, "--duration", "6",
                                "--json", heard, *LISTEN, "--expect", cmd_expect)),
        subprocess.Popen(script("ros2_robot.py", "--domain", d, "--deadline", deadline,
                                "--world", world, "--json", report, *robot_args)),
    ]
    nav, listener, robot = wait_all(procs, float(deadline) + 15)
    with open(report, encoding="utf-8") as f:
        got = json.load(f)
    ok = robot == want and listener == 0 and got["collided"] == (want != 0)
    print(f"{name}: robot exit {robot} (want {want}), listener {listener}, navigator {nav}, "
          f"collided {got['collided']}, min clearance {got['min_clearance']:.3f} m, "
          f"goal error {got['goal_error']:.3f} m -> {'ok' if ok else 'FAIL'}", flush=True)
    return ok


def main(argv):
    names = argv or list(CASES)
    if os.environ.get("SELFTEST_IN_NETNS") != "1":
        env = dict(os.environ, SELFTEST_IN_NETNS="1")
        cmd = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh",
               sys.executable, os.path.abspath(__file__), *names]
        return subprocess.call(cmd, env=env)
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["CYCLONEDDS_URI"] = r.write_loopback_config(os.path.join(tmp, "lo.xml"))
        results = [run_case(n, tmp) for n in names]
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
