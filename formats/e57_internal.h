// Internals of the E57 reader and writer (formats/e57*.cpp): CRC-32C, the paged file layer
// (1024-byte physical pages, each 1020 bytes of data then the page's CRC-32C stored
// big-endian), and the little-endian bit packing of the standard's bitPackCodec.
// Offsets named "physical" count every byte of the file; "logical" ones skip the checksums.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace hm::formats {
class AtomicFile;
}

namespace hm::formats::e57 {

constexpr uint64_t kPageSize = 1024;      // physical page [bytes]
constexpr uint64_t kPageData = 1020;      // data bytes per page (then 4 bytes of CRC)
constexpr uint64_t kFileHeaderSize = 48;  // ASTM-E57 signature .. pageSize
constexpr uint64_t kSectionHeaderSize = 32;
constexpr uint64_t kMaxPacket = 65536;  // a packet's logical length fits in uint16 + 1

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as E57 checksums its pages.
uint32_t Crc32c(const uint8_t* data, size_t size);

inline uint64_t LogicalFromPhysical(uint64_t physical) {
  return (physical / kPageSize) * kPageData + physical % kPageSize;
}
inline uint64_t PhysicalFromLogical(uint64_t logical) {
  return (logical / kPageData) * kPageSize + logical % kPageData;
}
// True when a physical offset points into a page's data (not into its checksum).
inline bool IsDataOffset(uint64_t physical) { return physical % kPageSize < kPageData; }

template <typename T>
T LoadLe(const uint8_t* p) {
  T v = 0;
  for (size_t i = 0; i < sizeof(T); ++i) v |= T(p[i]) << (8 * i);
  return v;
}
template <typename T>
void StoreLe(std::string* out, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) out->push_back(char(uint8_t(uint64_t(v) >> (8 * i))));
}

// Reads logical bytes of an E57 file, verifying the CRC of every page it loads: a mismatch is
// a FormatError naming the page. Pages are loaded in blocks and cached.
class PagedReader {
 public:
  // Throws FormatError when the file cannot be opened or its size is not a whole number of
  // pages.
  explicit PagedReader(const std::string& path);
  uint64_t physical_size() const { return size_; }
  uint64_t logical_size() const { return (size_ / kPageSize) * kPageData; }
  // Copies n logical bytes from `logical`; throws FormatError (naming `what`) past the end.
  void Read(uint64_t logical, size_t n, uint8_t* out, const std::string& what);
  std::string Read(uint64_t logical, size_t n, const std::string& what);
  const std::string& path() const { return path_; }

 private:
  void Load(uint64_t page);

  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
  uint64_t block_first_ = 0, block_pages_ = 0;  // cached pages [first, first + pages)
  std::vector<uint8_t> block_;                  // physical bytes of the cached pages
};

// Appends logical bytes to an E57 file through AtomicFile, writing each page with its CRC as
// it fills. Page 0 (which holds the file header) is kept and written last by Finish().
class PagedWriter {
 public:
  explicit PagedWriter(AtomicFile* file);
  uint64_t logical_position() const { return position_; }
  void Append(const std::string& bytes);
  // Pads to a whole page, overwrites the first 48 logical bytes with `header`, writes page 0
  // and returns the physical length of the file.
  uint64_t Finish(const std::string& header);

 private:
  void FlushPage();

  AtomicFile* file_;
  uint64_t position_ = 0;  // logical bytes appended
  std::string page_;       // the current page's data (< 1020 bytes)
  std::string page0_;      // page 0 once full
};

// One field's bytestream: bytes arriving packet after packet, values read LSB first.
class BitReader {
 public:
  void Append(const uint8_t* p, size_t n) { bytes_.insert(bytes_.end(), p, p + n); }
  // Whole values of `bits` bits still unread.
  uint64_t Available(int bits) const {
    return bits == 0 ? UINT64_MAX : (bytes_.size() * 8 - bit_) / uint64_t(bits);
  }
  // Reads one value of 1..64 bits; the caller checked Available().
  uint64_t Take(int bits);
  // Reads `size` raw bytes (a Float value); the stream is byte aligned for floats.
  const uint8_t* TakeBytes(size_t size) {
    const uint8_t* p = bytes_.data() + bit_ / 8;
    bit_ += size * 8;
    return p;
  }
  // Drops the bytes already read (keeps a partly read byte).
  void Compact();

 private:
  std::vector<uint8_t> bytes_;
  uint64_t bit_ = 0;  // next bit to read
};

// Packs values LSB first into a byte string.
class BitWriter {
 public:
  void Put(uint64_t value, int bits);
  // The bytes so far, the last one padded with zero bits; clears the writer.
  std::string Take();

 private:
  std::string bytes_;
  uint64_t acc_ = 0;
  int acc_bits_ = 0;
};

// Bits of the standard's bitPackCodec for an integer range [min, max]: ceil(log2(range + 1)).
int BitsForRange(int64_t min, int64_t max);

}  // namespace hm::formats::e57
