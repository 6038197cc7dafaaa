#!/usr/bin/python3
"""Baseline of bench/import_bench.sh: Debian's python3-rosbag (the ROS reference implementation)
reading every message of a bag and deserializing it with the classes genpy generates from the
bag's own definitions: what a Python script converting a bag does before writing a file."""
import sys

import rosbag

n = 0
with rosbag.Bag(sys.argv[1]) as bag:
    for _topic, msg, _t in bag.read_messages():
        n += 1
print(n, "messages")
