// One LAZ chunk of point data record format 6 or 7, compressed as LASzip's layered items
// POINT14 v3 and RGB14 v3 (compressor 3, "layered chunked"). A chunk is: the first record raw;
// the number of points (u32); the byte count of every layer (u32 each: POINT14's nine, then
// RGB14's one); the layers' bytes in the same order. Each layer is an independent arithmetic
// code stream, so a reader may skip the layers it does not need.
//
// The per-point logic follows the decoder of the "LAZ specification 1.4": four contexts, one per
// scanner channel, each holding the channel's last point and its own models; a point is
// predicted from the last point of its channel (a channel seen for the first time starts from
// the previous point), with contexts chosen by return number / number of returns and whether
// the GPS time changed. The encoder keeps exactly the decoder's state, so that every choice it
// makes is one the decoder reproduces. Internal to formats/.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "formats/laz_coder.h"

namespace hm::formats::laz {

constexpr size_t kPoint14Size = 30;  // PDRF 6 record (the POINT14 item)
constexpr size_t kRgb14Size = 6;     // the RGB14 item appended by PDRF 7
constexpr int kPoint14Layers = 9;    // channel/returns/XY, Z, class, flags, intensity,
                                     // scan angle, user data, point source, GPS time

// The fields of a POINT14 item (R15 "Point Data Record Format 6").
struct Point14 {
  int32_t x = 0, y = 0, z = 0;
  uint16_t intensity = 0;
  uint8_t return_number = 0, number_of_returns = 0;
  uint8_t class_flags = 0, channel = 0, scan_direction = 0, edge = 0;
  uint8_t classification = 0, user_data = 0;
  int16_t scan_angle = 0;
  uint16_t point_source = 0;
  uint64_t gps_bits = 0;  // the IEEE-754 bit pattern: LASzip codes GPS time as an integer

  static Point14 Parse(const uint8_t* record);
  void Store(uint8_t* record) const;
  uint32_t flags6() const { return (edge << 5) | (scan_direction << 4) | class_flags; }
};

// LASzip's running median of the last five values (a cheap insertion into a sorted window).
class Median5 {
 public:
  int32_t get() const { return v_[2]; }
  void add(int32_t x);

 private:
  std::array<int32_t, 5> v_{};
  bool high_ = true;
};

// Compresses `count` >= 1 records of `record_size` bytes (30: PDRF 6, 36: PDRF 7) into `out`
// (cleared first). Records longer than the items (extra bytes) are not supported.
void EncodeChunk(const uint8_t* records, size_t count, size_t record_size, std::string* out);

// Decompresses a chunk of `size` bytes holding `count` points into `records`
// (count * record_size bytes). Throws CorruptData when the chunk is truncated, its point count
// disagrees with `count`, or a layer's code runs past its bytes.
void DecodeChunk(const uint8_t* data, size_t size, size_t count, size_t record_size,
                 uint8_t* records);

namespace detail {

// Scanner-channel context of the POINT14 item: the channel's last point and its models.
struct Point14Context {
  explicit Point14Context(const Point14& from);
  SymbolModel& Lazy(std::unique_ptr<SymbolModel>& m, uint32_t symbols) {
    if (!m) m = std::make_unique<SymbolModel>(symbols);
    return *m;
  }

  Point14 last;
  bool last_gps_change = false;
  std::array<uint16_t, 8> last_intensity{};
  std::array<int32_t, 8> last_z{};
  std::array<Median5, 12> median_x{}, median_y{};
  std::array<SymbolModel, 8> changed;
  SymbolModel channel{3}, return_gps_same{13};
  std::array<std::unique_ptr<SymbolModel>, 16> number_of_returns, return_number;
  std::array<std::unique_ptr<SymbolModel>, 64> classification, flags, user_data;
  IntegerCoder dx{32, 2}, dy{32, 22}, z{32, 20}, intensity{16, 4}, scan_angle{16, 2},
      point_source{16, 1}, gps{32, 9};
  // GPS time: up to four interleaved sequences, each with its last time and time step.
  SymbolModel gps_multi{515}, gps_0diff{5};
  uint32_t gps_last = 0, gps_next = 0;
  std::array<uint64_t, 4> gps_time{};
  std::array<int32_t, 4> gps_diff{}, gps_extreme{};
};

// Scanner-channel context of the RGB14 item.
struct Rgb14Context {
  explicit Rgb14Context(const uint16_t* from) { last = {from[0], from[1], from[2]}; }
  std::array<uint16_t, 3> last{};
  SymbolModel used{128};
  std::array<SymbolModel, 6> diff{SymbolModel(256), SymbolModel(256), SymbolModel(256),
                                  SymbolModel(256), SymbolModel(256), SymbolModel(256)};
};

// The 6-context map of (number of returns, return number) used for the XY medians.
uint32_t ReturnMap6(uint32_t n, uint32_t r);
// |n - r| capped at 7: the context of the Z prediction.
inline uint32_t ReturnLevel8(uint32_t n, uint32_t r) {
  return std::min<uint32_t>(n > r ? n - r : r - n, 7);
}

inline bool FitsInt32(int64_t v) { return v == static_cast<int32_t>(v); }
inline uint8_t Clamp8(int v) { return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

}  // namespace detail
}  // namespace hm::formats::laz
