#!/usr/bin/env python3
"""Reads a Waymark bag with the official MCAP readers (mcap, mcap-ros2-support) and with
rosbags (ROS 2 Humble's type store, not the bag's own schemas), and checks it against the run's
trajectory.csv:

- every topic with its ROS 2 type, in metadata.yaml, in the MCAP and as rosbags sees it;
- message counts equal to each sensor's rate times the run's time (from the sampling rule:
  sample n of a sensor at rate r with phase p is due at floor((n + p) * 1e6 / r) us);
- stamps monotonic on every topic, header stamps equal to log times;
- the estimate, the truth and the commands equal to trajectory.csv's columns within the CSV's
  rounding (1e-6).

Usage: read_bag.py BAG TRAJECTORY_CSV. Exit 0 when every check holds, 1 with the failures,
3 when a reader is not installed (the Rust test turns that into a skip, or a failure under CI).
"""
import csv
import math
import sys
import tomllib
from pathlib import Path

try:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
except ImportError as e:  # pragma: no cover - what the skip says
    print(f"missing Python package: {e.name} (pip install mcap mcap-ros2-support rosbags)")
    sys.exit(3)

TYPES = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/imu": "sensor_msgs/msg/Imu",
    "/hall_bar": "std_msgs/msg/UInt32",
    "/odometry/filtered": "nav_msgs/msg/Odometry",
    "/ground_truth/odom": "nav_msgs/msg/Odometry",
    "/cmd_vel": "geometry_msgs/msg/TwistStamped",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/route": "nav_msgs/msg/Path",
    "/markers": "visualization_msgs/msg/MarkerArray",
    "/rosout": "rcl_interfaces/msg/Log",
}

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def due_count(rate_hz, end_us, phase=0.0):
    n = 0
    while math.floor((n + phase) * 1e6 / rate_hz) <= end_us:
        n += 1
    return n


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def main(bag, trajectory):
    bag = Path(bag)
    rows = list(csv.DictReader(open(trajectory)))
    by_us = {int(r["t_us"]): r for r in rows}
    mcap_path = next(bag.glob("*.mcap"))

    # 1. The official MCAP reader, decoding with the schemas the bag carries.
    stamps = {}
    counts = {}
    scenario = None
    values = {"/odometry/filtered": {}, "/ground_truth/odom": {}, "/cmd_vel": {}}
    with open(mcap_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for attachment in reader.iter_attachments():
            if attachment.name == "scenario.toml":
                scenario = tomllib.loads(attachment.data.decode())
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            topic = channel.topic
            expected = TYPES.get(topic, "sensor_msgs/msg/Range" if topic.startswith("/sonar/") else None)
            check(schema.name == expected, f"{topic}: type {schema.name}, expected {expected}")
            counts[topic] = counts.get(topic, 0) + 1
            stamps.setdefault(topic, []).append(message.log_time)
            header = getattr(decoded, "header", None)
            if header is not None and topic not in ("/route", "/markers"):
                stamp_ns = header.stamp.sec * 10**9 + header.stamp.nanosec
                check(stamp_ns == message.log_time, f"{topic}: header stamp {stamp_ns} != log time {message.log_time}")
            if topic in values:
                values[topic][message.log_time // 1000] = decoded
    check(scenario is not None, "no scenario.toml attachment")
    for topic, ts in stamps.items():
        check(all(a <= b for a, b in zip(ts, ts[1:])), f"{topic}: stamps not monotonic")

    # 2. Counts from the sensors' rates and the run's time.
    end_us = int(rows[-1]["t_us"])
    s = scenario["sensors"]
    dt_us = round(scenario["dt_s"] * 1e6)
    ticks = end_us // dt_us + 1
    check(counts.get("/joint_states") == due_count(s["encoders"]["rate_hz"], end_us), f"/joint_states: {counts.get('/joint_states')} messages")
    check(counts.get("/imu") == due_count(s["imu"]["rate_hz"], end_us), f"/imu: {counts.get('/imu')} messages")
    check(counts.get("/hall_bar") == due_count(s["hall_bar"]["rate_hz"], end_us), f"/hall_bar: {counts.get('/hall_bar')} messages")
    for topic in ("/odometry/filtered", "/ground_truth/odom", "/cmd_vel", "/tf"):
        check(counts.get(topic) == ticks, f"{topic}: {counts.get(topic)} messages, expected one a tick ({ticks})")
    for topic in ("/tf_static", "/route", "/markers"):
        check(counts.get(topic) == 1, f"{topic}: {counts.get(topic)} messages, expected 1")
    avoidance = scenario.get("avoidance", {}).get("enabled", False)
    sonars = s["ultrasonic"]
    n = sonars.get("count", len(sonars.get("angles_deg", [])))
    for i in range(n if avoidance else 0):
        topic = f"/sonar/s{i:02d}"
        expected = due_count(sonars["rate_hz"], end_us, i / n)
        check(counts.get(topic) == expected, f"{topic}: {counts.get(topic)} messages, expected {expected}")

    # 3. Values against trajectory.csv (rounded there to 1e-6).
    def near(a, b, what, tol=1.5e-6):
        check(abs(a - b) <= tol, f"{what}: {a} vs {b}")

    for t_us, row in by_us.items():
        est = values["/odometry/filtered"].get(t_us)
        tru = values["/ground_truth/odom"].get(t_us)
        cmd = values["/cmd_vel"].get(t_us)
        if est is None or tru is None or cmd is None:
            failures.append(f"t_us {t_us}: no estimate, truth or command logged")
            continue
        near(est.pose.pose.position.x, float(row["est_x_m"]), f"est x at {t_us}")
        near(est.pose.pose.position.y, float(row["est_y_m"]), f"est y at {t_us}")
        d = math.degrees(yaw(est.pose.pose.orientation)) - float(row["est_heading_deg"])
        near((d + 180) % 360 - 180, 0.0, f"est heading at {t_us}", 1e-5)
        near(math.sqrt(est.pose.covariance[0]), float(row["est_x_std_m"]), f"est x std at {t_us}")
        near(tru.pose.pose.position.x, float(row["true_x_m"]), f"true x at {t_us}")
        near(tru.pose.pose.position.y, float(row["true_y_m"]), f"true y at {t_us}")
        near(cmd.twist.linear.x, float(row["cmd_v_mps"]), f"cmd v at {t_us}")
        near(math.degrees(cmd.twist.angular.z), float(row["cmd_omega_dps"]), f"cmd omega at {t_us}", 1e-5)

    # 4. rosbags: the bag folder and metadata.yaml, deserialised with Humble's own definitions.
    store = get_typestore(Stores.ROS2_HUMBLE)
    seen = {}
    with Reader(bag) as reader:
        for c in reader.connections:
            expected = TYPES.get(c.topic, "sensor_msgs/msg/Range" if c.topic.startswith("/sonar/") else None)
            check(c.msgtype == expected, f"rosbags: {c.topic} is {c.msgtype}")
            check(c.msgcount == counts.get(c.topic), f"rosbags: {c.topic} metadata count {c.msgcount} vs {counts.get(c.topic)}")
        for connection, timestamp, raw in reader.messages():
            msg = store.deserialize_cdr(raw, connection.msgtype)
            seen[connection.topic] = seen.get(connection.topic, 0) + 1
            if connection.topic == "/odometry/filtered":
                ref = values["/odometry/filtered"][timestamp // 1000]
                check(msg.pose.pose.position.x == ref.pose.pose.position.x, f"rosbags: estimate at {timestamp} differs")
            if connection.topic.startswith("/sonar/"):
                check(msg.radiation_type == 0 and msg.field_of_view > 0, f"rosbags: {connection.topic} not ULTRASOUND with a field of view")
                check(math.isnan(msg.range) or math.isinf(msg.range) or msg.min_range <= msg.range <= msg.max_range,
                      f"rosbags: {connection.topic} range {msg.range} outside [min, max] and not ±Inf (REP-117)")
            if connection.topic == "/imu":
                check(msg.orientation_covariance[0] == -1.0, "rosbags: /imu orientation covariance[0] is not -1")
    check(seen == counts, f"rosbags read {seen}, mcap read {counts}")

    if failures:
        print(f"{len(failures)} failures; the first 20:")
        for f in failures[:20]:
            print("  " + f)
        return 1
    print(f"ok: {sum(counts.values())} messages on {len(counts)} topics, {len(by_us)} rows compared")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
