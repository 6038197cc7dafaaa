// LAZ chunk decoder for PDRF 6/7 (POINT14 v3 + RGB14 v3 layered items); the mirror of
// laz_chunk.cpp's encoder, step for step.
#include <cstring>
#include <optional>

#include "formats/laz_chunk.h"

namespace hm::formats::laz {
namespace {

using detail::Point14Context;
using detail::Rgb14Context;

enum Layer { kXY, kZ, kClass, kFlags, kIntensity, kAngle, kUser, kSource, kGps, kRgb, kLayers };

uint32_t U32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

class ChunkDecoder {
 public:
  ChunkDecoder(const Point14& first, const uint16_t* rgb, const uint8_t* layers,
               const uint32_t* sizes, int count)
      : current_(first.channel), rgb_current_(first.channel) {
    points_[current_] = std::make_unique<Point14Context>(first);
    if (rgb != nullptr) rgbs_[current_] = std::make_unique<Rgb14Context>(rgb);
    if (sizes[kXY] == 0) throw CorruptData("the channel/returns/XY layer is empty");
    for (int i = 0; i < count; ++i) {
      if (sizes[i] != 0) dec_[i].emplace(layers, layers + sizes[i]);
      layers += sizes[i];
    }
  }
  Point14 Next();
  void NextRgb(uint16_t* rgb);

 private:
  void Gps(Point14Context& c);

  std::array<std::optional<Decoder>, kLayers> dec_;
  std::array<std::unique_ptr<Point14Context>, 4> points_;
  std::array<std::unique_ptr<Rgb14Context>, 4> rgbs_;
  uint32_t current_, rgb_current_;
  uint32_t item_context_ = 0;  // the context POINT14 hands RGB14 for the current point
};

Point14 ChunkDecoder::Next() {
  Point14Context& prev = *points_[current_];
  const uint32_t lpr = (prev.last.return_number == 1 ? 1 : 0) |
                       (prev.last.return_number >= prev.last.number_of_returns ? 2 : 0) |
                       (prev.last_gps_change ? 4 : 0);
  Decoder& xy = *dec_[kXY];
  const uint32_t changed = xy.DecodeSymbol(prev.changed[lpr]);
  item_context_ = 0;  // RGB14 sees the channel only on a point where it changes (LASzip)
  if (changed & 64) {
    const uint32_t sc = (current_ + xy.DecodeSymbol(prev.channel) + 1) & 3;
    if (!points_[sc]) points_[sc] = std::make_unique<Point14Context>(prev.last);
    current_ = sc;
    item_context_ = sc;
    points_[sc]->last.channel = static_cast<uint8_t>(sc);
  }
  Point14Context& c = *points_[current_];
  Point14& p = c.last;  // decoded in place: unchanged fields keep the last point's values
  const bool gps_change = changed & 16, angle_change = changed & 8;
  const uint32_t last_n = p.number_of_returns, last_r = p.return_number;
  uint32_t n = last_n, r = last_r;
  if (changed & 4) n = xy.DecodeSymbol(c.Lazy(c.number_of_returns[last_n], 16));
  switch (changed & 3) {
    case 1:
      r = (last_r + 1) & 15;
      break;
    case 2:
      r = (last_r + 15) & 15;
      break;
    case 3:
      if (gps_change) {
        r = xy.DecodeSymbol(c.Lazy(c.return_number[last_r], 16));
      } else {
        r = (last_r + xy.DecodeSymbol(c.return_gps_same) + 2) & 15;
      }
      break;
    default:
      break;
  }
  p.number_of_returns = static_cast<uint8_t>(n);
  p.return_number = static_cast<uint8_t>(r);
  const uint32_t m = detail::ReturnMap6(n, r), l = detail::ReturnLevel8(n, r);
  const uint32_t cpr = (r == 1 ? 1 : 0) | (r >= n ? 2 : 0);
  const uint32_t idx = (m << 1) | (gps_change ? 1 : 0);
  const uint32_t single = n == 1 ? 1 : 0;
  const int32_t dx = c.dx.Decompress(xy, c.median_x[idx].get(), single);
  p.x = static_cast<int32_t>(uint32_t(p.x) + uint32_t(dx));
  c.median_x[idx].add(dx);
  const uint32_t kx = c.dx.k();
  const int32_t dy =
      c.dy.Decompress(xy, c.median_y[idx].get(), single + (kx < 20 ? (kx & ~1u) : 20));
  p.y = static_cast<int32_t>(uint32_t(p.y) + uint32_t(dy));
  c.median_y[idx].add(dy);
  // A layer of zero bytes (LASzip writes them for fields constant over the chunk) leaves the
  // field at the last point's value.
  if (dec_[kZ]) {
    const uint32_t kz = (c.dx.k() + c.dy.k()) / 2;
    p.z = c.z.Decompress(*dec_[kZ], c.last_z[l], single + (kz < 18 ? (kz & ~1u) : 18));
    c.last_z[l] = p.z;
  }
  if (dec_[kClass]) {
    const uint32_t ccc = ((p.classification & 0x1F) << 1) + (cpr == 3 ? 1 : 0);
    p.classification =
        static_cast<uint8_t>(dec_[kClass]->DecodeSymbol(c.Lazy(c.classification[ccc], 256)));
  }
  if (dec_[kFlags]) {
    const uint32_t flags = dec_[kFlags]->DecodeSymbol(c.Lazy(c.flags[p.flags6()], 64));
    p.edge = (flags >> 5) & 1;
    p.scan_direction = (flags >> 4) & 1;
    p.class_flags = flags & 15;
  }
  if (dec_[kIntensity]) {
    const uint32_t ii = (cpr << 1) | (gps_change ? 1 : 0);
    p.intensity =
        static_cast<uint16_t>(c.intensity.Decompress(*dec_[kIntensity], c.last_intensity[ii], cpr));
    c.last_intensity[ii] = p.intensity;
  }
  if (angle_change && dec_[kAngle]) {
    p.scan_angle =
        static_cast<int16_t>(c.scan_angle.Decompress(*dec_[kAngle], p.scan_angle, gps_change));
  }
  if (dec_[kUser]) {
    p.user_data =
        static_cast<uint8_t>(dec_[kUser]->DecodeSymbol(c.Lazy(c.user_data[p.user_data / 4], 256)));
  }
  if ((changed & 32) && dec_[kSource]) {
    p.point_source =
        static_cast<uint16_t>(c.point_source.Decompress(*dec_[kSource], p.point_source, 0));
  }
  if (gps_change && dec_[kGps]) {
    Gps(c);
    p.gps_bits = c.gps_time[c.gps_last];
  }
  c.last_gps_change = gps_change;
  return p;
}

void ChunkDecoder::Gps(Point14Context& c) {
  Decoder& d = *dec_[kGps];
  for (;;) {
    const uint32_t s = c.gps_last;
    auto full = [&]() {
      const uint32_t high =
          static_cast<uint32_t>(c.gps.Decompress(d, static_cast<int32_t>(c.gps_time[s] >> 32), 8));
      c.gps_next = (c.gps_next + 1) & 3;
      c.gps_last = c.gps_next;
      c.gps_time[c.gps_last] = (uint64_t(high) << 32) | d.ReadInt();
      c.gps_diff[c.gps_last] = 0;
      c.gps_extreme[c.gps_last] = 0;
    };
    if (c.gps_diff[s] == 0) {
      const uint32_t multi = d.DecodeSymbol(c.gps_0diff);
      if (multi == 0) {
        c.gps_diff[s] = c.gps.Decompress(d, 0, 0);
        c.gps_time[s] += static_cast<uint64_t>(static_cast<int64_t>(c.gps_diff[s]));
        c.gps_extreme[s] = 0;
      } else if (multi == 1) {
        full();
      } else {
        c.gps_last = (s + multi - 1) & 3;
        continue;
      }
      return;
    }
    const uint32_t multi = d.DecodeSymbol(c.gps_multi);
    auto times = [&](int32_t k) {
      return static_cast<int32_t>(uint32_t(k) * uint32_t(c.gps_diff[s]));
    };
    auto extreme = [&](int32_t diff) {
      if (++c.gps_extreme[s] > 3) {
        c.gps_diff[s] = diff;
        c.gps_extreme[s] = 0;
      }
    };
    int32_t diff;
    if (multi == 1) {
      diff = c.gps.Decompress(d, c.gps_diff[s], 1);
      c.gps_extreme[s] = 0;
    } else if (multi == 0) {
      diff = c.gps.Decompress(d, 0, 7);
      extreme(diff);
    } else if (multi < 500) {
      diff = c.gps.Decompress(d, times(int32_t(multi)), multi < 10 ? 2 : 3);
    } else if (multi == 500) {
      diff = c.gps.Decompress(d, times(500), 4);
      extreme(diff);
    } else if (multi < 510) {
      diff = c.gps.Decompress(d, times(500 - int32_t(multi)), 5);
    } else if (multi == 510) {
      diff = c.gps.Decompress(d, times(-10), 6);
      extreme(diff);
    } else if (multi == 511) {
      full();
      return;
    } else {
      c.gps_last = (s + multi - 511) & 3;
      continue;
    }
    c.gps_time[s] += static_cast<uint64_t>(static_cast<int64_t>(diff));
    return;
  }
}

void ChunkDecoder::NextRgb(uint16_t* rgb) {
  uint16_t* last = rgbs_[rgb_current_]->last.data();
  if (rgb_current_ != item_context_) {
    rgb_current_ = item_context_;
    if (!rgbs_[rgb_current_]) {
      rgbs_[rgb_current_] = std::make_unique<Rgb14Context>(last);
      last = rgbs_[rgb_current_]->last.data();
    }
  }
  if (!dec_[kRgb]) {
    std::memcpy(rgb, last, 6);
    return;
  }
  Rgb14Context& c = *rgbs_[rgb_current_];
  Decoder& d = *dec_[kRgb];
  const uint32_t sym = d.DecodeSymbol(c.used);
  auto get = [&](int k, int base) { return uint16_t((d.DecodeSymbol(c.diff[k]) + base) & 0xFF); };
  auto lo = [](uint16_t v) { return int(v & 0xFF); };
  auto hi = [](uint16_t v) { return int(v >> 8); };
  uint16_t r = (sym & 1) ? get(0, lo(last[0])) : uint16_t(lo(last[0]));
  r |= ((sym & 2) ? get(1, hi(last[0])) : uint16_t(hi(last[0]))) << 8;
  uint16_t g = r, b = r;
  if (sym & 64) {
    int diff = lo(r) - lo(last[0]);
    g = (sym & 4) ? get(2, detail::Clamp8(diff + lo(last[1]))) : uint16_t(lo(last[1]));
    if (sym & 16) {
      diff = (diff + lo(g) - lo(last[1])) / 2;
      b = get(4, detail::Clamp8(diff + lo(last[2])));
    } else {
      b = uint16_t(lo(last[2]));
    }
    diff = hi(r) - hi(last[0]);
    g |= ((sym & 8) ? get(3, detail::Clamp8(diff + hi(last[1]))) : uint16_t(hi(last[1]))) << 8;
    if (sym & 32) {
      diff = (diff + hi(g) - hi(last[1])) / 2;
      b |= get(5, detail::Clamp8(diff + hi(last[2]))) << 8;
    } else {
      b |= uint16_t(hi(last[2])) << 8;
    }
  }
  rgb[0] = r;
  rgb[1] = g;
  rgb[2] = b;
  std::memcpy(last, rgb, 6);
}

}  // namespace

void DecodeChunk(const uint8_t* data, size_t size, size_t count, size_t record_size,
                 uint8_t* records) {
  if (count == 0) return;
  const bool rgb = record_size == kPoint14Size + kRgb14Size;
  const int layers = rgb ? kLayers : kPoint14Layers;
  if (size < record_size) throw CorruptData("chunk shorter than its first point");
  std::memcpy(records, data, record_size);
  if (count == 1) return;  // LASzip readers stop after the raw point of a one-point chunk
  const size_t head = record_size + 4 + 4 * size_t(layers);
  if (size < head) throw CorruptData("chunk ends inside its layer table");
  const uint32_t n = U32(data + record_size);
  if (n != count) {
    throw CorruptData("chunk holds " + std::to_string(n) + " points, the chunk table says " +
                      std::to_string(count));
  }
  uint32_t sizes[kLayers];
  uint64_t total = head;
  for (int i = 0; i < layers; ++i) {
    sizes[i] = U32(data + record_size + 4 + 4 * i);
    total += sizes[i];
  }
  if (total > size) {
    throw CorruptData("layers need " + std::to_string(total) + " bytes, the chunk has " +
                      std::to_string(size));
  }
  uint16_t color[3];
  if (rgb) std::memcpy(color, data + kPoint14Size, 6);
  ChunkDecoder dec(Point14::Parse(data), rgb ? color : nullptr, data + head, sizes, layers);
  for (size_t i = 1; i < count; ++i) {
    uint8_t* out = records + i * record_size;
    dec.Next().Store(out);
    if (rgb) {
      dec.NextRgb(color);
      std::memcpy(out + kPoint14Size, color, 6);
    }
  }
}

}  // namespace hm::formats::laz
