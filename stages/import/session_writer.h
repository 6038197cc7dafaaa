// What import writes into the session folder, apart from walking the bags: the rig file turned
// into session.yaml, PCD clouds from LiDAR frames, images from camera messages, and the checks
// every configured topic passes before a message is read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "formats/pcd.h"
#include "formats/ros_bag.h"
#include "formats/session.h"
#include "stages/import/lidar_points.h"

namespace hm::importer {

// RIG.yaml: the rig: section of session.yaml, optionally roi, georeference, calibration,
// session_id, site, recorded_at. Missing ids come from the bag's start time. Throws
// formats::FormatError listing every problem with the rig file's line.
formats::SessionMeta ReadRig(const std::string& path, double bag_start_s);

// Checks that `topic` has messages of one of `types` with the md5 ROS computes for that type;
// returns the type (ROS 2 bags record no md5: their type name alone). Throws formats::FormatError
// naming the bag and topic ("empty topic", "unsupported type", "md5 mismatch").
std::string CheckTopic(const formats::RosBag& bag, const std::string& topic,
                       const std::vector<std::string>& types, const std::string& option);

// A payload file (cloud, image) inside the hidden output folder: a plain write, no fsync per
// file; the folder's rename is what makes the import atomic, and SyncFolder() puts every file
// on disk before it. Throws formats::FormatError naming the file.
void WritePayload(const std::string& path, const std::string& bytes);
void SyncFolder(const std::string& dir);

// "topic T message N (type)": where a message problem is, for error texts.
std::string MessageWhere(const formats::RosBagMessage& m);

// Header stamps of one topic must strictly increase (the session's CSVs need it).
class StampOrder {
 public:
  // Throws formats::FormatError(bag, 0, "<where>: stamp ... is not after ...").
  void Next(const std::string& bag, const formats::RosBagMessage& m, int64_t stamp_ns);

 private:
  bool have_ = false;
  int64_t last_ns_ = 0;
};

// Points with t_ns_from (an absolute time [ns]) subtracted from their absolute times, as a
// cloud with fields intensity and, when the frame has time, t [s since t_ns_from].
void AppendPoints(const LidarFrame& f, int64_t t0_ns, int64_t t_min_ns, int64_t t_max_ns,
                  formats::PointCloud* cloud);
formats::PointCloud EmptyCloud(bool with_time);

// Image bytes as written: CompressedImage data as is (JPEG or PNG by its magic bytes),
// Image rgb8/bgr8/mono8 as PNG. *ext is "jpg" or "png". Throws formats::RosDecodeError for
// another encoding or format.
std::string ImageBytes(const std::string& datatype, const uint8_t* data, size_t size,
                       formats::RosWire wire, int64_t* stamp_ns, std::string* ext);

}  // namespace hm::importer
