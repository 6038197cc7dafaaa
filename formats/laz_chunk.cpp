// LAZ chunk encoder for PDRF 6/7 (POINT14 v3 + RGB14 v3 layered items); see laz_chunk.h. The
// decoder is in laz_chunk_decode.cpp; both walk the same contexts in the same order.
#include "formats/laz_chunk.h"

#include <cmath>
#include <cstring>

namespace hm::formats::laz {
namespace {

using detail::Point14Context;
using detail::Rgb14Context;

enum Layer { kXY, kZ, kClass, kFlags, kIntensity, kAngle, kUser, kSource, kGps, kRgb, kLayers };

class ChunkEncoder {
 public:
  ChunkEncoder(const Point14& first, const uint16_t* rgb, const std::array<bool, kLayers>& empty)
      : empty_(empty), current_(first.channel), rgb_current_(first.channel) {
    points_[current_] = std::make_unique<Point14Context>(first);
    if (rgb != nullptr) rgbs_[current_] = std::make_unique<Rgb14Context>(rgb);
  }
  void Add(const Point14& p, const uint16_t* rgb);
  void Finish(uint32_t count, bool has_rgb, std::string* out);

 private:
  void Gps(Point14Context& c, uint64_t t);
  void Rgb(const uint16_t* rgb);

  std::array<Encoder, kLayers> enc_;
  std::array<bool, kLayers> empty_;  // layers of fields constant over the chunk
  std::array<std::unique_ptr<Point14Context>, 4> points_;
  std::array<std::unique_ptr<Rgb14Context>, 4> rgbs_;
  uint32_t current_;           // the POINT14 context (scanner channel) of the last point
  uint32_t rgb_current_;       // the RGB14 context
  uint32_t item_context_ = 0;  // the context POINT14 hands RGB14 for the current point
};

void ChunkEncoder::Add(const Point14& p, const uint16_t* rgb) {
  Point14Context& prev = *points_[current_];
  const uint32_t lpr = (prev.last.return_number == 1 ? 1 : 0) |
                       (prev.last.return_number >= prev.last.number_of_returns ? 2 : 0) |
                       (prev.last_gps_change ? 4 : 0);
  const uint32_t sc = p.channel;
  // The decoder compares with the last point of the new channel, or of the previous point's
  // channel when this channel has not been seen in the chunk yet.
  const Point14& last = points_[sc] ? points_[sc]->last : prev.last;
  const bool gps_change = p.gps_bits != last.gps_bits;
  const bool source_change = p.point_source != last.point_source;
  const bool angle_change = p.scan_angle != last.scan_angle;
  const uint32_t n = p.number_of_returns, r = p.return_number;
  const uint32_t last_n = last.number_of_returns, last_r = last.return_number;
  uint32_t rbits = 3;
  if (r == last_r) {
    rbits = 0;
  } else if (r == ((last_r + 1) & 15)) {
    rbits = 1;
  } else if (r == ((last_r + 15) & 15)) {
    rbits = 2;
  }
  const uint32_t changed = rbits | (n != last_n ? 4 : 0) | (angle_change ? 8 : 0) |
                           (gps_change ? 16 : 0) | (source_change ? 32 : 0) |
                           (sc != current_ ? 64 : 0);
  Encoder& xy = enc_[kXY];
  xy.EncodeSymbol(prev.changed[lpr], changed);
  // LASzip hands the other items (RGB14) the scanner channel only on a point where it changes,
  // context 0 on every other point: a quirk of the reference that the format now includes.
  item_context_ = sc != current_ ? sc : 0;
  if (sc != current_) {
    xy.EncodeSymbol(prev.channel, ((sc + 4 - current_) & 3) - 1);
    if (!points_[sc]) points_[sc] = std::make_unique<Point14Context>(prev.last);
    current_ = sc;
  }
  Point14Context& c = *points_[sc];
  if (n != last_n) xy.EncodeSymbol(c.Lazy(c.number_of_returns[last_n], 16), n);
  if (rbits == 3) {
    if (gps_change) {
      xy.EncodeSymbol(c.Lazy(c.return_number[last_r], 16), r);
    } else {
      xy.EncodeSymbol(c.return_gps_same, ((r + 16 - last_r) & 15) - 2);
    }
  }
  const uint32_t m = detail::ReturnMap6(n, r), l = detail::ReturnLevel8(n, r);
  const uint32_t cpr = (r == 1 ? 1 : 0) | (r >= n ? 2 : 0);
  const uint32_t idx = (m << 1) | (gps_change ? 1 : 0);
  const uint32_t single = n == 1 ? 1 : 0;
  const int32_t dx = static_cast<int32_t>(static_cast<uint32_t>(p.x) - uint32_t(c.last.x));
  c.dx.Compress(xy, c.median_x[idx].get(), dx, single);
  c.median_x[idx].add(dx);
  const uint32_t kx = c.dx.k();
  const int32_t dy = static_cast<int32_t>(static_cast<uint32_t>(p.y) - uint32_t(c.last.y));
  c.dy.Compress(xy, c.median_y[idx].get(), dy, single + (kx < 20 ? (kx & ~1u) : 20));
  c.median_y[idx].add(dy);
  // Fields constant over the chunk get an empty layer; the decoder keeps the first value.
  if (!empty_[kZ]) {
    const uint32_t kz = (c.dx.k() + c.dy.k()) / 2;
    c.z.Compress(enc_[kZ], c.last_z[l], p.z, single + (kz < 18 ? (kz & ~1u) : 18));
    c.last_z[l] = p.z;
  }
  if (!empty_[kClass]) {
    const uint32_t ccc = ((c.last.classification & 0x1F) << 1) + (cpr == 3 ? 1 : 0);
    enc_[kClass].EncodeSymbol(c.Lazy(c.classification[ccc], 256), p.classification);
  }
  if (!empty_[kFlags]) {
    enc_[kFlags].EncodeSymbol(c.Lazy(c.flags[c.last.flags6()], 64), p.flags6());
  }
  if (!empty_[kIntensity]) {
    const uint32_t ii = (cpr << 1) | (gps_change ? 1 : 0);
    c.intensity.Compress(enc_[kIntensity], c.last_intensity[ii], p.intensity, cpr);
    c.last_intensity[ii] = p.intensity;
  }
  if (angle_change)
    c.scan_angle.Compress(enc_[kAngle], c.last.scan_angle, p.scan_angle, gps_change);
  if (!empty_[kUser]) {
    enc_[kUser].EncodeSymbol(c.Lazy(c.user_data[c.last.user_data / 4], 256), p.user_data);
  }
  if (source_change) c.point_source.Compress(enc_[kSource], c.last.point_source, p.point_source, 0);
  if (gps_change) Gps(c, p.gps_bits);
  c.last = p;
  c.last_gps_change = gps_change;
  if (rgb != nullptr) Rgb(rgb);
}

void ChunkEncoder::Gps(Point14Context& c, uint64_t t) {
  Encoder& e = enc_[kGps];
  for (;;) {
    const uint32_t s = c.gps_last;
    const int64_t d = static_cast<int64_t>(t - c.gps_time[s]);
    // Another of the four sequences within 32 bits of t: switch to it and code from there.
    auto other = [&]() -> int {
      for (uint32_t i = 1; i < 4; ++i) {
        if (detail::FitsInt32(static_cast<int64_t>(t - c.gps_time[(s + i) & 3]))) return int(i);
      }
      return 0;
    };
    auto full = [&](SymbolModel& model, uint32_t sym) {
      e.EncodeSymbol(model, sym);
      c.gps.Compress(e, static_cast<int32_t>(c.gps_time[s] >> 32), static_cast<int32_t>(t >> 32),
                     8);
      e.WriteInt(static_cast<uint32_t>(t));
      c.gps_next = (c.gps_next + 1) & 3;
      c.gps_last = c.gps_next;
      c.gps_time[c.gps_last] = t;
      c.gps_diff[c.gps_last] = 0;
      c.gps_extreme[c.gps_last] = 0;
    };
    if (c.gps_diff[s] == 0) {
      if (detail::FitsInt32(d)) {
        e.EncodeSymbol(c.gps_0diff, 0);
        c.gps.Compress(e, 0, static_cast<int32_t>(d), 0);
        c.gps_diff[s] = static_cast<int32_t>(d);
        c.gps_time[s] = t;
        c.gps_extreme[s] = 0;
        return;
      }
      if (int i = other()) {
        e.EncodeSymbol(c.gps_0diff, uint32_t(i) + 1);
        c.gps_last = (s + uint32_t(i)) & 3;
        continue;
      }
      full(c.gps_0diff, 1);
      return;
    }
    if (!detail::FitsInt32(d)) {
      if (int i = other()) {
        e.EncodeSymbol(c.gps_multi, 511 + uint32_t(i));
        c.gps_last = (s + uint32_t(i)) & 3;
        continue;
      }
      full(c.gps_multi, 511);
      return;
    }
    // The step as a multiple of the sequence's last step; any multiple decodes, a good one
    // leaves a small corrector.
    const int32_t d32 = static_cast<int32_t>(d);
    const double ratio = static_cast<double>(d32) / c.gps_diff[s];
    const int32_t multi =
        ratio >= 1000 ? 1000 : (ratio <= -1000 ? -1000 : int32_t(std::lround(ratio)));
    auto times = [&](int32_t k) {
      return static_cast<int32_t>(uint32_t(k) * uint32_t(c.gps_diff[s]));
    };
    auto extreme = [&]() {
      if (++c.gps_extreme[s] > 3) {
        c.gps_diff[s] = d32;
        c.gps_extreme[s] = 0;
      }
    };
    if (multi == 1) {
      e.EncodeSymbol(c.gps_multi, 1);
      c.gps.Compress(e, c.gps_diff[s], d32, 1);
      c.gps_extreme[s] = 0;
    } else if (multi > 1 && multi < 500) {
      e.EncodeSymbol(c.gps_multi, uint32_t(multi));
      c.gps.Compress(e, times(multi), d32, multi < 10 ? 2 : 3);
    } else if (multi >= 500) {
      e.EncodeSymbol(c.gps_multi, 500);
      c.gps.Compress(e, times(500), d32, 4);
      extreme();
    } else if (multi < 0 && multi > -10) {
      e.EncodeSymbol(c.gps_multi, uint32_t(500 - multi));
      c.gps.Compress(e, times(multi), d32, 5);
    } else if (multi <= -10) {
      e.EncodeSymbol(c.gps_multi, 510);
      c.gps.Compress(e, times(-10), d32, 6);
      extreme();
    } else {  // multi == 0
      e.EncodeSymbol(c.gps_multi, 0);
      c.gps.Compress(e, 0, d32, 7);
      extreme();
    }
    c.gps_time[s] = t;
    return;
  }
}

void ChunkEncoder::Rgb(const uint16_t* rgb) {
  // LASzip's RGB14 context switch: a new channel copies the previous channel's last colour;
  // switching back to a channel seen before predicts this one point from the previous
  // channel's last colour (and stores it there) - the decoder does so, so must we.
  uint16_t* last = rgbs_[rgb_current_]->last.data();
  if (rgb_current_ != item_context_) {
    rgb_current_ = item_context_;
    if (!rgbs_[rgb_current_]) {
      rgbs_[rgb_current_] = std::make_unique<Rgb14Context>(last);
      last = rgbs_[rgb_current_]->last.data();
    }
  }
  if (empty_[kRgb]) return;
  Rgb14Context& c = *rgbs_[rgb_current_];
  Encoder& e = enc_[kRgb];
  auto lo = [](uint16_t v) { return int(v & 0xFF); };
  auto hi = [](uint16_t v) { return int(v >> 8); };
  const uint32_t sym = (lo(last[0]) != lo(rgb[0]) ? 1 : 0) | (hi(last[0]) != hi(rgb[0]) ? 2 : 0) |
                       (lo(last[1]) != lo(rgb[1]) ? 4 : 0) | (hi(last[1]) != hi(rgb[1]) ? 8 : 0) |
                       (lo(last[2]) != lo(rgb[2]) ? 16 : 0) | (hi(last[2]) != hi(rgb[2]) ? 32 : 0) |
                       (rgb[0] != rgb[1] || rgb[0] != rgb[2] ? 64 : 0);
  e.EncodeSymbol(c.used, sym);
  auto put = [&](int k, int v) { e.EncodeSymbol(c.diff[k], uint32_t(v & 0xFF)); };
  if (sym & 1) put(0, lo(rgb[0]) - lo(last[0]));
  if (sym & 2) put(1, hi(rgb[0]) - hi(last[0]));
  if (sym & 64) {
    int d = lo(rgb[0]) - lo(last[0]);
    if (sym & 4) put(2, lo(rgb[1]) - detail::Clamp8(d + lo(last[1])));
    if (sym & 16) {
      const int d2 = (d + lo(rgb[1]) - lo(last[1])) / 2;
      put(4, lo(rgb[2]) - detail::Clamp8(d2 + lo(last[2])));
    }
    d = hi(rgb[0]) - hi(last[0]);
    if (sym & 8) put(3, hi(rgb[1]) - detail::Clamp8(d + hi(last[1])));
    if (sym & 32) {
      const int d2 = (d + hi(rgb[1]) - hi(last[1])) / 2;
      put(5, hi(rgb[2]) - detail::Clamp8(d2 + hi(last[2])));
    }
  }
  std::memcpy(last, rgb, 6);
}

void ChunkEncoder::Finish(uint32_t count, bool has_rgb, std::string* out) {
  const int layers = has_rgb ? kLayers : kPoint14Layers;
  char b[4];
  std::memcpy(b, &count, 4);
  out->append(b, 4);
  for (int i = 0; i < layers; ++i) {
    if (!empty_[i]) enc_[i].Done();
    const uint32_t n = empty_[i] ? 0 : static_cast<uint32_t>(enc_[i].bytes().size());
    std::memcpy(b, &n, 4);
    out->append(b, 4);
  }
  for (int i = 0; i < layers; ++i) {
    if (!empty_[i]) out->append(enc_[i].bytes());
  }
}

}  // namespace

void EncodeChunk(const uint8_t* records, size_t count, size_t record_size, std::string* out) {
  out->clear();
  const bool rgb = record_size == kPoint14Size + kRgb14Size;
  auto rgb_of = [&](size_t i, uint16_t* c) {
    std::memcpy(c, records + i * record_size + kPoint14Size, 6);
    return c;
  };
  // A layer is left empty when its field never changes in the chunk (as LASzip does).
  const Point14 first = Point14::Parse(records);
  std::array<bool, kLayers> empty;
  empty.fill(true);
  empty[kXY] = false;
  for (size_t i = 1; i < count; ++i) {
    const uint8_t* r = records + i * record_size;
    const Point14 p = Point14::Parse(r);
    empty[kZ] = empty[kZ] && p.z == first.z;
    empty[kClass] = empty[kClass] && p.classification == first.classification;
    empty[kFlags] = empty[kFlags] && p.flags6() == first.flags6();
    empty[kIntensity] = empty[kIntensity] && p.intensity == first.intensity;
    empty[kAngle] = empty[kAngle] && p.scan_angle == first.scan_angle;
    empty[kUser] = empty[kUser] && p.user_data == first.user_data;
    empty[kSource] = empty[kSource] && p.point_source == first.point_source;
    empty[kGps] = empty[kGps] && p.gps_bits == first.gps_bits;
    empty[kRgb] =
        empty[kRgb] && (!rgb || std::memcmp(r + kPoint14Size, records + kPoint14Size, 6) == 0);
  }
  uint16_t color[3];
  out->append(reinterpret_cast<const char*>(records), record_size);  // the first point, raw
  ChunkEncoder enc(first, rgb ? rgb_of(0, color) : nullptr, empty);
  for (size_t i = 1; i < count; ++i) {
    enc.Add(Point14::Parse(records + i * record_size), rgb ? rgb_of(i, color) : nullptr);
  }
  enc.Finish(static_cast<uint32_t>(count), rgb, out);
}

}  // namespace hm::formats::laz
