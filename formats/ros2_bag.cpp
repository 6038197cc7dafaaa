#include "formats/ros2_bag.h"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "formats/error.h"
#include "formats/ros1_bag.h"

namespace hm::formats {
namespace fs = std::filesystem;

namespace {

// "sensor_msgs/msg/Imu" → "sensor_msgs/Imu" (the names import matches).
std::string Ros1Name(const std::string& ros2) {
  const size_t a = ros2.find("/msg/");
  return a == std::string::npos ? ros2 : ros2.substr(0, a) + "/" + ros2.substr(a + 5);
}

// sqlite URI of a file opened immutable (no lock, no journal: a read-only medium is fine).
std::string ImmutableUri(const std::string& path) {
  std::string u = "file:";
  for (char c : fs::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", static_cast<unsigned char>(c));
      u += b;
    } else {
      u += c;
    }
  }
  return u + "?immutable=1";
}

struct Stmt {
  sqlite3_stmt* s = nullptr;
  ~Stmt() { sqlite3_finalize(s); }
};

}  // namespace

struct Ros2BagReader::Impl {
  struct File {
    std::string path;
    sqlite3* db = nullptr;
    std::map<std::string, int64_t> topic_id;  // name → id in this file
  };
  std::vector<File> files;
  std::map<std::string, std::string> format;  // topic → serialization_format
  ~Impl() {
    for (auto& f : files) sqlite3_close(f.db);
  }
};

Ros2BagReader::Ros2BagReader(const std::string& path) : path_(path), impl_(new Impl) {
  std::vector<std::string> dbs;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const std::string meta = (fs::path(path) / "metadata.yaml").string();
    if (!fs::is_regular_file(meta, ec)) {
      throw FormatError(path, 0, "a directory without metadata.yaml: not a ROS 2 bag");
    }
    YAML::Node info;
    try {
      info = YAML::LoadFile(meta)["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      throw FormatError(meta, e.mark.line + 1, "not a rosbag2 metadata.yaml: " + e.msg);
    }
    if (!info.IsMap()) throw FormatError(meta, 0, "missing key 'rosbag2_bagfile_information'");
    const std::string storage = info["storage_identifier"].as<std::string>("");
    if (storage != "sqlite3") {
      throw FormatError(meta, 0,
                        "storage_identifier '" + storage +
                            "': only sqlite3 (.db3) is read; MCAP is not (docs/import.md)");
    }
    if (!info["compression_format"].as<std::string>("").empty()) {
      throw FormatError(meta, 0,
                        "compression_format '" + info["compression_format"].as<std::string>() +
                            "': compressed ROS 2 bags are not read; decompress with ros2 bag "
                            "convert first");
    }
    for (const auto& f : info["relative_file_paths"]) {
      dbs.push_back((fs::path(path) / f.as<std::string>()).string());
    }
    if (dbs.empty()) throw FormatError(meta, 0, "relative_file_paths lists no .db3 file");
  } else {
    dbs.push_back(path);
  }
  std::map<std::string, RosTopicInfo> by_topic;
  bool have_start = false;
  for (const auto& db : dbs) {
    if (!fs::is_regular_file(db, ec)) throw FormatError(db, 0, "no such file");
    file_bytes_ += fs::file_size(db, ec);
    Impl::File f;
    f.path = db;
    if (sqlite3_open_v2(ImmutableUri(db).c_str(), &f.db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                        nullptr) != SQLITE_OK) {
      const std::string why = f.db ? sqlite3_errmsg(f.db) : "out of memory";
      sqlite3_close(f.db);
      throw FormatError(db, 0, "cannot open as sqlite3: " + why);
    }
    impl_->files.push_back(f);
    Impl::File& file = impl_->files.back();
    auto fail = [&](const std::string& what) {
      throw FormatError(db, 0,
                        "not a rosbag2 sqlite3 file (" + what + "): " + sqlite3_errmsg(file.db));
    };
    Stmt q;
    if (sqlite3_prepare_v2(file.db,
                           "SELECT t.id, t.name, t.type, t.serialization_format, "
                           "(SELECT COUNT(*) FROM messages m WHERE m.topic_id = t.id), "
                           "(SELECT MIN(timestamp) FROM messages m WHERE m.topic_id = t.id) "
                           "FROM topics t",
                           -1, &q.s, nullptr) != SQLITE_OK) {
      fail("tables topics, messages");
    }
    int rc;
    while ((rc = sqlite3_step(q.s)) == SQLITE_ROW) {
      const std::string name = reinterpret_cast<const char*>(sqlite3_column_text(q.s, 1));
      const std::string type = Ros1Name(reinterpret_cast<const char*>(sqlite3_column_text(q.s, 2)));
      const std::string format = reinterpret_cast<const char*>(sqlite3_column_text(q.s, 3));
      file.topic_id[name] = sqlite3_column_int64(q.s, 0);
      auto [it, fresh] = by_topic.emplace(name, RosTopicInfo{name, type, "", 0});
      if (!fresh && it->second.datatype != type) {
        throw FormatError(db, 0,
                          "topic " + name + ": type " + type + " here, " + it->second.datatype +
                              " in an earlier file");
      }
      impl_->format[name] = format;
      it->second.messages += size_t(sqlite3_column_int64(q.s, 4));
      if (sqlite3_column_type(q.s, 5) != SQLITE_NULL) {
        const int64_t t = sqlite3_column_int64(q.s, 5);
        start_ns_ = have_start ? std::min(start_ns_, t) : t;
        have_start = true;
      }
    }
    if (rc != SQLITE_DONE) fail("reading topics");
  }
  for (auto& [name, info] : by_topic) topics_.push_back(info);
}

Ros2BagReader::~Ros2BagReader() = default;

void Ros2BagReader::ForEach(const std::vector<std::string>& topics,
                            const std::function<void(const RosBagMessage&)>& fn) const {
  for (const auto& t : topics) {
    auto it = impl_->format.find(t);
    if (it != impl_->format.end() && it->second != "cdr") {
      throw FormatError(
          path_, 0,
          "topic " + t + ": serialization_format '" + it->second + "' (only cdr is decoded)");
    }
  }
  std::map<std::string, size_t> counts;
  std::map<int64_t, const RosTopicInfo*> info;
  for (const auto& file : impl_->files) {
    std::string ids;
    info.clear();
    for (const auto& t : topics) {
      auto id = file.topic_id.find(t);
      const RosTopicInfo* ti = Find(t);
      if (id == file.topic_id.end() || !ti) continue;
      ids += (ids.empty() ? "" : ",") + std::to_string(id->second);
      info[id->second] = ti;
    }
    if (ids.empty()) continue;
    Stmt q;
    const std::string sql = "SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN (" +
                            ids + ") ORDER BY timestamp, id";
    if (sqlite3_prepare_v2(file.db, sql.c_str(), -1, &q.s, nullptr) != SQLITE_OK) {
      throw FormatError(file.path, 0, std::string("messages: ") + sqlite3_errmsg(file.db));
    }
    std::string last = "at the first message";
    int rc;
    while ((rc = sqlite3_step(q.s)) == SQLITE_ROW) {
      const RosTopicInfo* ti = info.at(sqlite3_column_int64(q.s, 0));
      RosBagMessage m;
      m.topic = &ti->topic;
      m.datatype = &ti->datatype;
      m.index = counts[ti->topic]++;
      m.bag_time_ns = sqlite3_column_int64(q.s, 1);
      m.bag_time_s = double(m.bag_time_ns) * 1e-9;
      m.wire = RosWire::kCdr;
      m.data = static_cast<const uint8_t*>(sqlite3_column_blob(q.s, 2));
      m.size = size_t(sqlite3_column_bytes(q.s, 2));
      fn(m);
      last = "after topic " + ti->topic + " message " + std::to_string(m.index);
    }
    if (rc != SQLITE_DONE) {
      throw FormatError(file.path, 0, last + ": corrupt database: " + sqlite3_errmsg(file.db));
    }
  }
}

std::unique_ptr<RosBag> OpenRosBag(const std::string& path) {
  std::error_code ec;
  const bool dir = fs::is_directory(path, ec);
  if (dir || fs::path(path).extension() == ".db3") return std::make_unique<Ros2BagReader>(path);
  return std::make_unique<Ros1BagReader>(path);
}

}  // namespace hm::formats
