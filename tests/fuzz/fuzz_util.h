// Helpers of the fuzz targets (docs/fuzzing.md). A target defines LLVMFuzzerTestOneInput; it is
// linked either with libFuzzer (HYBRIDMAP_FUZZ) or with replay_main.cpp, which feeds a corpus
// folder through it once as an ordinary test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hm::fuzz {

// A private scratch folder of this process (under /dev/shm when present, else $TMPDIR or
// /tmp), created on first use and removed at exit. Readers that take a path read from here.
const std::string& ScratchDir();

// Writes the bytes to ScratchDir()/name (truncating) and returns the path.
std::string WriteScratch(const std::string& name, const uint8_t* data, size_t size);

// Runs f; a FormatError (the documented way a parser refuses bad bytes) is fine, anything else
// escapes and aborts the run: an error that names no file is a finding too.
template <typename F>
void ExpectFormatErrorsOnly(F&& f);

}  // namespace hm::fuzz

#include <cstdio>
#include <cstdlib>

#include "formats/error.h"

template <typename F>
void hm::fuzz::ExpectFormatErrorsOnly(F&& f) {
  try {
    f();
  } catch (const hm::formats::FormatError& e) {
    // HM_FUZZ_VERBOSE=1: says why each input was refused (to check what a seed reaches).
    if (std::getenv("HM_FUZZ_VERBOSE")) std::fprintf(stderr, "FormatError: %s\n", e.what());
  }
}
