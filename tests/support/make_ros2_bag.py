#!/usr/bin/python3
"""Writes ROS 2 bags (rosbag2's sqlite3 storage: a directory with metadata.yaml and one .db3) for
`hybridmap import`'s tests, with Python's sqlite3 and a CDR encoder written here from the rules
ROS 2 bags follow (OMG CDR little-endian behind the 4-byte encapsulation header 00 01 00 00;
each primitive aligned to its own size counted from the end of that header; string = uint32
length including the NUL, the bytes, the NUL; sequence = uint32 count then the elements;
builtin_interfaces/Time = int32 sec + uint32 nanosec; std_msgs/Header = stamp + frame_id, no
seq). The table layout is rosbag2_storage_default_plugins' (topics, messages). The message
content is make_bags.py's (the same room, gimbal states and images), so both routes can be
compared. Independent of our C++ code, but written by the same project: see docs/import.md.

  make_ros2_bag.py --out DIR     → DIR/run_ros2/, DIR/station_ros2/, DIR/ros2_truth.json
"""
import argparse
import json
import math
import os
import random
import sqlite3
import struct

from make_bags import STATES, T0, frame_points, gimbal_at, gray_jpeg, ns


class Cdr:
    def __init__(self):
        self.b = bytearray(b"\x00\x01\x00\x00")  # CDR_LE, options 0

    def align(self, n):
        while (len(self.b) - 4) % n:
            self.b.append(0)

    def put(self, fmt, *v):
        self.align(struct.calcsize("<" + fmt[0]))
        self.b += struct.pack("<" + fmt, *v)

    def string(self, s):
        data = s.encode() + b"\x00"
        self.put("I", len(data))
        self.b += data

    def header(self, t_ns, frame):
        self.put("i", t_ns // 10**9)
        self.put("I", t_ns % 10**9)
        self.string(frame)


def custom_msg(t_ns, pts):
    c = Cdr()
    c.header(t_ns, "livox_frame")
    c.put("Q", t_ns)  # timebase
    c.put("I", len(pts))
    c.put("B", 0)  # lidar_id
    c.b += b"\x00\x00\x00"  # rsvd uint8[3]
    c.put("I", len(pts))
    for (o, x, y, z, r, g, ln) in pts:  # CustomPoint: offset_time aligned to 4 each time
        c.put("I", o)
        c.put("f", x)
        c.put("f", y)
        c.put("f", z)
        c.b += bytes([r, g, ln])
    return bytes(c.b)


def imu_msg(t_ns, rng):
    c = Cdr()
    c.header(t_ns, "livox_frame")
    for v in (0.0, 0.0, 0.0, 1.0):
        c.put("d", v)
    gyro = [rng.gauss(0, 0.002) for _ in range(3)]
    acc = [rng.gauss(0, 0.002), rng.gauss(0, 0.002), 1.0 + rng.gauss(0, 0.002)]
    for vec in (None, gyro, None, acc, None):
        if vec is None:  # a covariance (float64[9]) between the vectors
            for _ in range(9):
                c.put("d", 0.0)
        else:
            for v in vec:
                c.put("d", v)
    return bytes(c.b), gyro, acc


def compressed_image(t_ns, data):
    c = Cdr()
    c.header(t_ns, "camera")
    c.string("jpeg")
    c.put("I", len(data))
    c.b += data
    return bytes(c.b)


def joint_state(t_ns, names, positions):
    c = Cdr()
    c.header(t_ns, "gimbal")
    c.put("I", len(names))
    for n in names:
        c.string(n)
    for seq in (positions, [], []):  # position, velocity, effort
        c.put("I", len(seq))
        for v in seq:
            c.put("d", v)
    return bytes(c.b)


def pose_stamped(t_ns, xyz, quat):
    c = Cdr()
    c.header(t_ns, "map")
    for v in list(xyz) + list(quat):
        c.put("d", v)
    return bytes(c.b)


def float64(v):
    c = Cdr()
    c.put("d", v)
    return bytes(c.b)


TYPES = {"/livox/lidar": "livox_ros_driver2/msg/CustomMsg", "/livox/imu": "sensor_msgs/msg/Imu",
         "/camera/image/compressed": "sensor_msgs/msg/CompressedImage",
         "/camera/exposure": "std_msgs/msg/Float64",
         "/gimbal/joint_states": "sensor_msgs/msg/JointState",
         "/robot/pose": "geometry_msgs/msg/PoseStamped"}


def write_bag(folder, msgs):
    """msgs: (topic, receive time [ns], CDR bytes). rosbag2's sqlite3 schema and metadata."""
    os.makedirs(folder)
    name = os.path.basename(folder) + "_0.db3"
    db = sqlite3.connect(os.path.join(folder, name))
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT "
               "NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
               "timestamp INTEGER NOT NULL, data BLOB NOT NULL)")
    topics = sorted({m[0] for m in msgs})
    for i, t in enumerate(topics, start=1):
        db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (i, t, TYPES[t]))
    msgs = sorted(msgs, key=lambda m: (m[1], m[0]))
    for topic, t, data in msgs:
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (topics.index(topic) + 1, t, data))
    db.commit()
    db.close()
    counts = {t: sum(1 for m in msgs if m[0] == t) for t in topics}
    with open(os.path.join(folder, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                "  duration:\n    nanoseconds: %d\n  starting_time:\n"
                "    nanoseconds_since_epoch: %d\n  message_count: %d\n"
                "  topics_with_message_count:\n"
                % (msgs[-1][1] - msgs[0][1], msgs[0][1], len(msgs)))
        for t in topics:
            f.write("    - topic_metadata:\n        name: %s\n        type: %s\n"
                    "        serialization_format: cdr\n        offered_qos_profiles: ''\n"
                    "      message_count: %d\n" % (t, TYPES[t], counts[t]))
        f.write("  compression_format: ''\n  compression_mode: ''\n"
                "  relative_file_paths:\n    - %s\n" % name)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--rows", type=int, default=48)
    ap.add_argument("--cols", type=int, default=64)
    a = ap.parse_args()
    truth = {"t0": T0}
    rng = random.Random(7)
    msgs = []
    for i in range(20):  # the mobile run: 2 s of 10 Hz frames, IMU 200 Hz, 2 images
        t = ns(T0 + 0.1 * i)
        pts = frame_points(rng, 400, 100_000_000)
        if i == 3:
            truth["frame3"] = {"n": len(pts), "xyz0": pts[0][1:4], "offset200": pts[200][0],
                               "reflectivity5": pts[5][4]}
        msgs.append(("/livox/lidar", t + 100_000_000, custom_msg(t, pts)))
    for i in range(441):
        t = ns(T0 - 0.1 + 0.005 * i)
        data, gyro, acc = imu_msg(t, rng)
        if i == 10:
            truth["imu10"] = {"gyro": gyro, "acc": acc}
        msgs.append(("/livox/imu", t + 1_000_000, data))
    for i, t_s in enumerate((T0 + 0.5, T0 + 1.5)):
        t = ns(t_s)
        msgs.append(("/camera/exposure", t - 50_000_000, float64(2000.0 * (i + 1))))
        msgs.append(("/camera/image/compressed", t + 20_000_000,
                     compressed_image(t, gray_jpeg(a.rows, a.cols, 60 + 40 * i))))
    write_bag(os.path.join(a.out, "run_ros2"), msgs)

    rng = random.Random(11)
    ts0 = T0 + 100.0
    msgs = []
    for i in range(56):  # the station: 3 gimbal states, encoders at 50 Hz, 3 images a state
        t = ns(ts0 + 0.1 * i)
        msgs.append(("/livox/lidar", t + 100_000_000,
                     custom_msg(t, frame_points(rng, 500, 100_000_000))))
    for i in range(276):
        t_s = 0.02 * i
        yaw, pitch = gimbal_at(t_s)
        msgs.append(("/gimbal/joint_states", ns(ts0 + t_s) + 500_000,
                     joint_state(ns(ts0 + t_s), ["pitch", "roll_lock", "yaw"],
                                 [math.radians(pitch), 0.0, math.radians(yaw)])))
    for k, (_, _, s0, _) in enumerate(STATES):
        for e in range(3):
            t = ns(ts0 + s0 + 0.3 + 0.3 * e)
            msgs.append(("/camera/exposure", t - 10_000_000, float64(500.0 * 4**e)))
            msgs.append(("/camera/image/compressed", t + 20_000_000,
                         compressed_image(t, gray_jpeg(a.rows, a.cols, 40 + 50 * e))))
    truth["pose"] = {"xyz": [1.5, -2.25, 0.0], "quat": [0.0, 0.0, math.sin(0.25), math.cos(0.25)]}
    msgs.append(("/robot/pose", ns(ts0) + 1_000_000,
                 pose_stamped(ns(ts0), truth["pose"]["xyz"], truth["pose"]["quat"])))
    write_bag(os.path.join(a.out, "station_ros2"), msgs)
    with open(os.path.join(a.out, "ros2_truth.json"), "w") as f:
        json.dump(truth, f, indent=1)


if __name__ == "__main__":
    main()
