// A small open-addressing hash index (64-bit key → 32-bit value, linear probing, Fibonacci
// hashing) for the per-point voxel look-ups of the coarse stage. std::unordered_map allocates a
// node per key and chases a pointer per look-up; with ~35 million look-ups in a demo run that
// was a tenth of the stage's time. Keys are packed voxel indices (PackKey); no erase.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace hm::coarse {

// Three voxel indices in 64 bits, 21 bits each (|index| < 2^20, e.g. ±52 km at 5 cm). Distinct
// indices within that range give distinct keys, and never the empty marker ~0.
inline uint64_t PackKey(int64_t x, int64_t y, int64_t z) {
  const int64_t offset = int64_t{1} << 20, mask = (int64_t{1} << 21) - 1;
  return static_cast<uint64_t>(((x + offset) & mask) | (((y + offset) & mask) << 21) |
                               (((z + offset) & mask) << 42));
}

class FlatIndex {
 public:
  // Room for `expected` keys before the first growth.
  explicit FlatIndex(size_t expected = 64) { Rehash(Capacity(expected)); }

  // The value stored under key, inserting `value` when the key is new; second = inserted. The
  // pointer stays valid until the next insertion.
  std::pair<uint32_t*, bool> TryEmplace(uint64_t key, uint32_t value) {
    if (2 * (size_ + 1) > keys_.size()) Rehash(2 * keys_.size());
    size_t i = Slot(key);
    while (keys_[i] != kEmpty) {
      if (keys_[i] == key) return {&values_[i], false};
      i = (i + 1) & mask_;
    }
    keys_[i] = key;
    values_[i] = value;
    ++size_;
    return {&values_[i], true};
  }

  size_t size() const { return size_; }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};

  static size_t Capacity(size_t expected) {
    size_t c = 16;
    while (c < 2 * expected) c *= 2;
    return c;
  }
  size_t Slot(uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  void Rehash(size_t capacity) {
    std::vector<uint64_t> keys(capacity, kEmpty);
    std::vector<uint32_t> values(capacity, 0);
    keys.swap(keys_);
    values.swap(values_);
    mask_ = capacity - 1;
    shift_ = 64;
    for (size_t c = capacity; c > 1; c /= 2) --shift_;
    size_ = 0;
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] != kEmpty) TryEmplace(keys[i], values[i]);
    }
  }

  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t size_ = 0, mask_ = 0;
  int shift_ = 64;
};

}  // namespace hm::coarse
