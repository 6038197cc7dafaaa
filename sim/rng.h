// Reproducible random streams: every component (frame, image row, station, ...) gets its own
// std::mt19937_64 seeded from (session seed, component tag, index), so results do not depend
// on thread count or on the order in which OpenMP runs loop iterations.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace hm::sim {

inline uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// FNV-1a of the tag, mixed with the seed and the index.
inline uint64_t StreamSeed(uint64_t seed, const std::string& tag, uint64_t index = 0) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : tag) h = (h ^ ch) * 1099511628211ULL;
  return SplitMix(SplitMix(seed ^ h) ^ SplitMix(index + 0x51ed2701ULL));
}

inline std::mt19937_64 Stream(uint64_t seed, const std::string& tag, uint64_t index = 0) {
  return std::mt19937_64(StreamSeed(seed, tag, index));
}

}  // namespace hm::sim
