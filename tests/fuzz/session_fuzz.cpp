// The raw session's own files as ingest reads them (stages/ingest/): session.yaml, the CSV
// indexes, station.yaml and tls.yaml. An input is "<file>\n<bytes>": <file> is one of kFiles,
// <bytes> replace that file in a small valid session (session_base/, copied to scratch once)
// and the whole folder is read as `hybridmap ingest` does. Everything else stays valid, so the
// bytes reach the code past the parse: rows, paths, stamps, the checks across files.
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "formats/session.h"
#include "stages/common/options.h"
#include "stages/ingest/ingest.h"
#include "tests/fuzz/fuzz_util.h"

namespace {
namespace fs = std::filesystem;

const char* const kFiles[] = {"session.yaml",
                              "lidar/frames.csv",
                              "imu.csv",
                              "camera/images.csv",
                              "stations/S01/station.yaml",
                              "stations/S01/scans.csv",
                              "stations/S01/images.csv",
                              "tls/tls.yaml"};

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteAll(const fs::path& p, const char* data, size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(data, std::streamsize(size));
}

struct Fixture {
  fs::path root = fs::path(hm::fuzz::ScratchDir()) / "session";
  std::map<std::string, std::string> originals;
  hm::ingest::IngestOptions options = hm::DefaultOptions<hm::ingest::IngestOptions>(
      "ingest", {"max_problems_per_file=5", "min_points_per_cloud=5"});
  std::shared_ptr<spdlog::logger> log =
      std::make_shared<spdlog::logger>("fuzz", std::make_shared<spdlog::sinks::null_sink_mt>());
  Fixture() {
    fs::copy(HM_FUZZ_SESSION_BASE, root, fs::copy_options::recursive);
    for (const char* f : kFiles) originals[f] = ReadAll(root / f);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Fixture fx;
  const char* text = reinterpret_cast<const char*>(data);
  const char* nl = static_cast<const char*>(std::memchr(text, '\n', size));
  if (nl == nullptr) return 0;
  const std::string name(text, nl);
  if (!fx.originals.count(name)) return 0;
  WriteAll(fx.root / name, nl + 1, size - size_t(nl + 1 - text));
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    hm::formats::Diagnostics diag;
    hm::ingest::ReadSession(fx.root.string(), fx.options, &diag, fx.log.get());
    if (std::getenv("HM_FUZZ_VERBOSE")) {
      for (const auto& p : diag.problems()) std::fprintf(stderr, "%s\n", p.ToString().c_str());
    }
  });
  const std::string& orig = fx.originals[name];
  WriteAll(fx.root / name, orig.data(), orig.size());
  return 0;
}
