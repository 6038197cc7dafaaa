// The parts of the POINT14 / RGB14 item codecs that encoder (laz_chunk.cpp) and decoder
// (laz_chunk_decode.cpp) share: record layout, the streaming median, the context tables.
#include <cstring>

#include "formats/laz_chunk.h"

namespace hm::formats::laz {
namespace detail {

uint32_t ReturnMap6(uint32_t n, uint32_t r) {
  // LASzip's number_return_map_6ctx: single, first, last, intermediate and the oddities of
  // files that count returns from 0 or swap n and r, on 16 x 16 entries.
  static constexpr uint8_t kMap[16][16] = {{0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5},
                                           {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
                                           {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3},
                                           {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
                                           {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
                                           {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
                                           {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4},
                                           {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
                                           {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4},
                                           {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
                                           {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4},
                                           {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
                                           {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4},
                                           {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
                                           {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5},
                                           {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};
  return kMap[n & 15][r & 15];
}

Point14Context::Point14Context(const Point14& from) : last(from) {
  changed.fill(SymbolModel(128));
  last_intensity.fill(from.intensity);
  last_z.fill(from.z);
  gps_time[0] = from.gps_bits;
}

}  // namespace detail

Point14 Point14::Parse(const uint8_t* r) {
  Point14 p;
  std::memcpy(&p.x, r, 4);
  std::memcpy(&p.y, r + 4, 4);
  std::memcpy(&p.z, r + 8, 4);
  std::memcpy(&p.intensity, r + 12, 2);
  p.return_number = r[14] & 15;
  p.number_of_returns = r[14] >> 4;
  p.class_flags = r[15] & 15;
  p.channel = (r[15] >> 4) & 3;
  p.scan_direction = (r[15] >> 6) & 1;
  p.edge = r[15] >> 7;
  p.classification = r[16];
  p.user_data = r[17];
  std::memcpy(&p.scan_angle, r + 18, 2);
  std::memcpy(&p.point_source, r + 20, 2);
  std::memcpy(&p.gps_bits, r + 22, 8);
  return p;
}

void Point14::Store(uint8_t* r) const {
  std::memcpy(r, &x, 4);
  std::memcpy(r + 4, &y, 4);
  std::memcpy(r + 8, &z, 4);
  std::memcpy(r + 12, &intensity, 2);
  r[14] = static_cast<uint8_t>(return_number | (number_of_returns << 4));
  r[15] = static_cast<uint8_t>(class_flags | (channel << 4) | (scan_direction << 6) | (edge << 7));
  r[16] = classification;
  r[17] = user_data;
  std::memcpy(r + 18, &scan_angle, 2);
  std::memcpy(r + 20, &point_source, 2);
  std::memcpy(r + 22, &gps_bits, 8);
}

void Median5::add(int32_t x) {
  std::array<int32_t, 5>& v = v_;
  if (high_) {
    if (x < v[2]) {
      v[4] = v[3];
      v[3] = v[2];
      if (x < v[0]) {
        v[2] = v[1];
        v[1] = v[0];
        v[0] = x;
      } else if (x < v[1]) {
        v[2] = v[1];
        v[1] = x;
      } else {
        v[2] = x;
      }
    } else {
      if (x < v[3]) {
        v[4] = v[3];
        v[3] = x;
      } else {
        v[4] = x;
      }
      high_ = false;
    }
  } else if (v[2] < x) {
    v[0] = v[1];
    v[1] = v[2];
    if (v[4] < x) {
      v[2] = v[3];
      v[3] = v[4];
      v[4] = x;
    } else if (v[3] < x) {
      v[2] = v[3];
      v[3] = x;
    } else {
      v[2] = x;
    }
  } else {
    if (v[1] < x) {
      v[0] = v[1];
      v[1] = x;
    } else {
      v[0] = x;
    }
    high_ = true;
  }
}

}  // namespace hm::formats::laz
