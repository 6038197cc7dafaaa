#include "formats/cloud_fields.h"

namespace hm::formats {

std::string MapForeignFields(PointCloud* cloud, double stamp_s) {
  std::string done;
  auto note = [&](const std::string& s) { done += (done.empty() ? "" : ", ") + s; };
  if (!cloud->Find("intensity")) {
    if (const ScalarField* r = cloud->Find("reflectivity")) {
      std::vector<double> v = r->values;
      cloud->AddField("intensity", ScalarType::kFloat32).values = std::move(v);
      note("reflectivity -> intensity");
    }
  }
  if (!cloud->Find("t")) {
    struct Rule {
      const char* name;
      double scale;   // value × scale = seconds
      bool absolute;  // seconds on the session clock (minus stamp_s)
      const char* doc;
    };
    static const Rule kRules[] = {{"offset_time", 1e-9, false, "offset_time [ns]"},
                                  {"timestamp", 1e-9, true, "timestamp [ns, absolute]"},
                                  {"time", 1.0, false, "time [s]"},
                                  {"curvature", 1e-3, false, "curvature [ms, FAST-LIO]"}};
    for (const Rule& r : kRules) {
      const ScalarField* f = cloud->Find(r.name);
      if (!f) continue;
      std::vector<double> t(f->values.size());
      for (size_t i = 0; i < t.size(); ++i) {
        t[i] = f->values[i] * r.scale - (r.absolute ? stamp_s : 0.0);
      }
      cloud->AddField("t", ScalarType::kFloat32).values = std::move(t);
      note(std::string(r.doc) + " -> t");
      break;
    }
  }
  return done;
}

}  // namespace hm::formats
