// Clouds in another tool's field layout (docs/session-format.md, "Clouds from other tools").
#include <filesystem>
#include <map>

#include "formats/atomic_file.h"
#include "formats/cloud_fields.h"
#include "formats/pcd.h"
#include "stages/ingest/ingest.h"

namespace hm::ingest {
namespace fs = std::filesystem;

// Clouds in another tool's field layout get mapped copies under W/ingest/mapped/ (same relative
// path), which the index names instead; the raw files stay as they are.
void WriteMappedClouds(const std::string& session, SessionReadResult* r, RunContext& ctx) {
  std::map<std::string, std::string> moved;
  std::map<std::string, int> rules;
  const fs::path root = fs::canonical(session);
  for (const auto& m : r->mapped) {
    formats::PointCloud c = formats::ReadPcd(m.path);
    formats::MapForeignFields(&c, m.stamp);
    const fs::path out =
        fs::absolute(ctx.StagePath("mapped/" + fs::relative(m.path, root).string()));
    formats::MakeDirs(out.parent_path().string());
    formats::WritePcd(out.string(), c);
    ctx.AddOutput(out.string());
    moved[m.path] = out.string();
    ++rules[m.rule];
  }
  for (auto& f : r->index.frames) f.path = moved.count(f.path) ? moved[f.path] : f.path;
  for (auto& s : r->index.stations) {
    for (auto& sc : s.scans) sc.path = moved.count(sc.path) ? moved[sc.path] : sc.path;
  }
  for (const auto& [rule, n] : rules) {
    ctx.log().warn("{} cloud(s) in another tool's field layout, mapped ({}); copies in {}", n, rule,
                   ctx.StagePath("mapped/"));
    r->summary["mapped_fields"][rule] = n;
  }
}

}  // namespace hm::ingest
