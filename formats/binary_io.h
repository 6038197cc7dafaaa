// Little helpers to move typed scalars in and out of raw little-/big-endian bytes.
// Internal to formats/ (PCD, PLY, LAS).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

#include "formats/point_cloud.h"

namespace hm::formats::internal {

inline void SwapBytes(uint8_t* p, int n) {
  for (int i = 0; i < n / 2; ++i) std::swap(p[i], p[n - 1 - i]);
}

// Reads one scalar of type t from p (host order is little-endian on every supported machine).
inline double LoadScalar(const uint8_t* p, ScalarType t, bool big_endian = false) {
  uint8_t b[8];
  int n = ScalarSize(t);
  std::memcpy(b, p, n);
  if (big_endian) SwapBytes(b, n);
  switch (t) {
    case ScalarType::kInt8: {
      int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case ScalarType::kUInt8: {
      uint8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case ScalarType::kInt16: {
      int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case ScalarType::kUInt16: {
      uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case ScalarType::kInt32: {
      int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case ScalarType::kUInt32: {
      uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case ScalarType::kFloat32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case ScalarType::kFloat64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0.0;
}

// Appends one scalar (little-endian) to out, converting with rounding for integer types.
inline void StoreScalar(std::string* out, double v, ScalarType t) {
  auto put = [out](const void* p, size_t n) { out->append(static_cast<const char*>(p), n); };
  auto round_ll = [](double x) { return static_cast<long long>(x < 0 ? x - 0.5 : x + 0.5); };
  switch (t) {
    case ScalarType::kInt8: {
      int8_t x = int8_t(round_ll(v));
      put(&x, 1);
      break;
    }
    case ScalarType::kUInt8: {
      uint8_t x = uint8_t(round_ll(v));
      put(&x, 1);
      break;
    }
    case ScalarType::kInt16: {
      int16_t x = int16_t(round_ll(v));
      put(&x, 2);
      break;
    }
    case ScalarType::kUInt16: {
      uint16_t x = uint16_t(round_ll(v));
      put(&x, 2);
      break;
    }
    case ScalarType::kInt32: {
      int32_t x = int32_t(round_ll(v));
      put(&x, 4);
      break;
    }
    case ScalarType::kUInt32: {
      uint32_t x = uint32_t(round_ll(v));
      put(&x, 4);
      break;
    }
    case ScalarType::kFloat32: {
      float x = float(v);
      put(&x, 4);
      break;
    }
    case ScalarType::kFloat64: {
      put(&v, 8);
      break;
    }
  }
}

}  // namespace hm::formats::internal
