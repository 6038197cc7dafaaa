#!/usr/bin/python3
"""Reads ROS 1 bags with Debian's python3-rosbag (the ROS reference implementation), as a check
of bags this project writes (`hybridmap simulate --bag`): every connection's md5sum must be the
one genpy computes from the message definition the connection carries, and every message must
deserialize with the classes genpy generates from that definition. Prints a JSON summary per bag
for the test to compare with the session folder the bags came from.

  check_bags.py BAG...
"""
import json
import sys

import genpy.dynamic
import rosbag


def summary(path):
    out = {"topics": {}, "md5_ok": True}
    with rosbag.Bag(path) as bag:
        for c in bag._connections.values():
            classes = genpy.dynamic.generate_dynamic(c.datatype, c.msg_def)
            md5 = classes[c.datatype]._md5sum
            if md5 != c.md5sum:
                out["md5_ok"] = False
                print("%s: topic %s: md5 %s, genpy gives %s" % (path, c.topic, c.md5sum, md5),
                      file=sys.stderr)
        for topic, msg, t in bag.read_messages():
            s = out["topics"].setdefault(topic, {"type": msg._type, "count": 0})
            s["count"] += 1
            stamp = msg.header.stamp.to_nsec() if hasattr(msg, "header") else None
            if stamp is not None and stamp != t.to_nsec():
                s["stamp_ne_bag_time"] = s.get("stamp_ne_bag_time", 0) + 1
            if s["count"] > 1:
                continue
            s["first_stamp_ns"] = stamp
            if msg._type == "livox_ros_driver2/CustomMsg":
                p = msg.points[0]
                s["first"] = {"point_num": msg.point_num, "n": len(msg.points),
                              "timebase": msg.timebase, "offset_time": p.offset_time,
                              "xyz": [p.x, p.y, p.z], "reflectivity": p.reflectivity}
            elif msg._type == "sensor_msgs/PointCloud2":
                s["first"] = {"width": msg.width, "point_step": msg.point_step,
                              "fields": [f.name for f in msg.fields]}
            elif msg._type == "sensor_msgs/Imu":
                a, g = msg.linear_acceleration, msg.angular_velocity
                s["first"] = {"gyro": [g.x, g.y, g.z], "acc": [a.x, a.y, a.z]}
            elif msg._type == "sensor_msgs/CompressedImage":
                s["first"] = {"format": msg.format, "bytes": len(msg.data)}
            elif msg._type == "sensor_msgs/JointState":
                s["first"] = {"name": list(msg.name), "position": list(msg.position)}
            elif msg._type == "geometry_msgs/PoseStamped":
                p, q = msg.pose.position, msg.pose.orientation
                s["first"] = {"position": [p.x, p.y, p.z], "orientation": [q.x, q.y, q.z, q.w]}
            elif msg._type == "std_msgs/Float64":
                s["first"] = {"data": msg.data}
    return out


def main():
    result = {p: summary(p) for p in sys.argv[1:]}
    json.dump(result, sys.stdout, indent=1, sort_keys=True)
    print()
    return 0 if all(r["md5_ok"] for r in result.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
