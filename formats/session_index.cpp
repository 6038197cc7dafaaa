#include "formats/session_index.h"

#include "formats/atomic_file.h"
#include "formats/error.h"

namespace hm::formats {
namespace {

nlohmann::json Matrix(const Eigen::Isometry3d& T) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) a.push_back(T.matrix()(r, c));
  }
  return a;
}

Eigen::Isometry3d MatrixFrom(const nlohmann::json& a) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = a.at(4 * r + c).get<double>();
  }
  Eigen::Isometry3d T;
  T.matrix() = M;
  return T;
}

}  // namespace

nlohmann::json SessionIndexToJson(const SessionIndex& s) {
  nlohmann::json j;
  j["session_root"] = s.session_root;
  j["session_yaml"] = s.session_yaml;
  j["imu_csv"] = s.imu_csv;
  j["frames"] = nlohmann::json::array();
  for (const auto& f : s.frames) {
    j["frames"].push_back({{"id", f.id},
                           {"stamp", f.stamp},
                           {"path", f.path},
                           {"points", f.points},
                           {"t_min", f.t_min},
                           {"t_max", f.t_max}});
  }
  j["images"] = nlohmann::json::array();
  for (const auto& im : s.images) {
    j["images"].push_back(
        {{"stamp", im.stamp}, {"path", im.path}, {"exposure_us", im.exposure_us}});
  }
  j["stations"] = nlohmann::json::array();
  for (const auto& st : s.stations) {
    nlohmann::json e = {{"id", st.id}, {"has_pose", st.has_pose}};
    if (st.has_pose) e["map_from_base"] = Matrix(st.map_from_base);
    e["scans"] = nlohmann::json::array();
    for (const auto& sc : st.scans) {
      e["scans"].push_back({{"state", sc.state},
                            {"pitch_deg", sc.pitch_deg},
                            {"yaw_deg", sc.yaw_deg},
                            {"stamp_start", sc.stamp_start},
                            {"stamp_end", sc.stamp_end},
                            {"path", sc.path},
                            {"points", sc.points}});
    }
    e["images"] = nlohmann::json::array();
    for (const auto& im : st.images) {
      e["images"].push_back(
          {{"state", im.state}, {"path", im.path}, {"exposure_us", im.exposure_us}});
    }
    j["stations"].push_back(e);
  }
  j["tls"] = {{"present", s.tls.present},
              {"yaml_path", s.tls.yaml_path},
              {"scan_paths", s.tls.scan_paths},
              {"scan_formats", s.tls.scan_formats}};
  j["has_truth"] = s.has_truth;
  j["truth_dir"] = s.truth_dir;
  return j;
}

SessionIndex SessionIndexFromJson(const nlohmann::json& j, const std::string& file) {
  try {
    SessionIndex s;
    s.session_root = j.at("session_root").get<std::string>();
    s.session_yaml = j.at("session_yaml").get<std::string>();
    s.imu_csv = j.at("imu_csv").get<std::string>();
    for (const auto& f : j.at("frames")) {
      s.frames.push_back({f.at("id").get<long long>(), f.at("stamp").get<double>(),
                          f.at("path").get<std::string>(), f.at("points").get<long long>(),
                          f.at("t_min").get<double>(), f.at("t_max").get<double>()});
    }
    for (const auto& im : j.at("images")) {
      s.images.push_back({im.at("stamp").get<double>(), im.at("path").get<std::string>(),
                          im.at("exposure_us").get<double>()});
    }
    for (const auto& e : j.at("stations")) {
      IndexedStation st;
      st.id = e.at("id").get<std::string>();
      st.has_pose = e.at("has_pose").get<bool>();
      if (st.has_pose) st.map_from_base = MatrixFrom(e.at("map_from_base"));
      for (const auto& sc : e.at("scans")) {
        st.scans.push_back({sc.at("state").get<int>(), sc.at("pitch_deg").get<double>(),
                            sc.at("yaw_deg").get<double>(), sc.at("stamp_start").get<double>(),
                            sc.at("stamp_end").get<double>(), sc.at("path").get<std::string>(),
                            sc.at("points").get<long long>()});
      }
      for (const auto& im : e.at("images")) {
        st.images.push_back({im.at("state").get<int>(), im.at("path").get<std::string>(),
                             im.at("exposure_us").get<double>()});
      }
      s.stations.push_back(st);
    }
    const auto& t = j.at("tls");
    s.tls.present = t.at("present").get<bool>();
    s.tls.yaml_path = t.at("yaml_path").get<std::string>();
    s.tls.scan_paths = t.at("scan_paths").get<std::vector<std::string>>();
    s.tls.scan_formats = t.at("scan_formats").get<std::vector<std::string>>();
    s.has_truth = j.at("has_truth").get<bool>();
    s.truth_dir = j.at("truth_dir").get<std::string>();
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(file, 0, std::string("bad session index: ") + e.what());
  }
}

void WriteSessionIndex(const std::string& path, const SessionIndex& s) {
  WriteFileAtomic(path, SessionIndexToJson(s).dump(1) + "\n");
}

SessionIndex ReadSessionIndex(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(path, 0, std::string("JSON syntax error: ") + e.what());
  }
  return SessionIndexFromJson(j, path);
}

}  // namespace hm::formats
