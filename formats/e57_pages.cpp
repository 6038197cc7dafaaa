// The paged layer and bit packing of E57 (formats/e57_internal.h).
#include <array>
#include <cstdio>
#include <cstring>

#include "formats/atomic_file.h"
#include "formats/e57_internal.h"
#include "formats/error.h"

namespace hm::formats::e57 {
namespace {

constexpr uint64_t kBlockPages = 256;  // pages read per disk access (256 KiB)

const std::array<uint32_t, 256>& CrcTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

std::string Hex(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

// The checksum sits big-endian at the end of the page (as libE57-era writers store it).
uint32_t StoredCrc(const uint8_t* page) {
  return (uint32_t(page[1020]) << 24) | (uint32_t(page[1021]) << 16) | (uint32_t(page[1022]) << 8) |
         uint32_t(page[1023]);
}

}  // namespace

uint32_t Crc32c(const uint8_t* data, size_t size) {
  const auto& t = CrcTable();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = t[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

PagedReader::PagedReader(const std::string& path) : path_(path) {
  in_.open(path, std::ios::binary);
  if (!in_) throw FormatError(path, 0, "cannot open");
  in_.seekg(0, std::ios::end);
  size_ = uint64_t(in_.tellg());
  if (size_ == 0) throw FormatError(path, 0, "empty file (not E57)");
  if (size_ % kPageSize != 0) {
    throw FormatError(path, 0,
                      "file size " + std::to_string(size_) +
                          " bytes is not a whole number of 1024-byte E57 pages (truncated?)");
  }
}

void PagedReader::Load(uint64_t page) {
  const uint64_t pages = size_ / kPageSize;
  block_first_ = page;
  block_pages_ = std::min(kBlockPages, pages - page);
  block_.resize(block_pages_ * kPageSize);
  in_.clear();
  in_.seekg(std::streamoff(page * kPageSize));
  in_.read(reinterpret_cast<char*>(block_.data()), std::streamsize(block_.size()));
  if (!in_) throw FormatError(path_, 0, "read error at page " + std::to_string(page));
  for (uint64_t i = 0; i < block_pages_; ++i) {
    const uint8_t* p = block_.data() + i * kPageSize;
    const uint32_t stored = StoredCrc(p), computed = Crc32c(p, kPageData);
    if (stored != computed) {
      const uint64_t bad = page + i;
      block_pages_ = 0;
      throw FormatError(
          path_, 0,
          "page " + std::to_string(bad) + " (bytes " + std::to_string(bad * kPageSize) + ".." +
              std::to_string(bad * kPageSize + kPageSize - 1) + "): CRC-32C mismatch (stored " +
              Hex(stored) + ", computed " + Hex(computed) + "); the file is corrupt");
    }
  }
}

void PagedReader::Read(uint64_t logical, size_t n, uint8_t* out, const std::string& what) {
  if (logical + n > logical_size() || logical + n < logical) {
    throw FormatError(path_, 0,
                      what + " at logical offset " + std::to_string(logical) + " (+" +
                          std::to_string(n) + " bytes) runs past the end of the file");
  }
  while (n > 0) {
    const uint64_t page = logical / kPageData, in_page = logical % kPageData;
    if (page < block_first_ || page >= block_first_ + block_pages_) Load(page);
    const size_t take = size_t(std::min<uint64_t>(n, kPageData - in_page));
    std::memcpy(out, block_.data() + (page - block_first_) * kPageSize + in_page, take);
    out += take;
    n -= take;
    logical += take;
  }
}

std::string PagedReader::Read(uint64_t logical, size_t n, const std::string& what) {
  std::string s(n, '\0');
  Read(logical, n, reinterpret_cast<uint8_t*>(s.data()), what);
  return s;
}

PagedWriter::PagedWriter(AtomicFile* file) : file_(file) { page_.reserve(kPageData); }

void PagedWriter::FlushPage() {
  page_.resize(kPageData, '\0');
  const uint32_t crc = Crc32c(reinterpret_cast<const uint8_t*>(page_.data()), kPageData);
  for (int i = 3; i >= 0; --i) page_.push_back(char(uint8_t(crc >> (8 * i))));
  if (position_ <= kPageData && page0_.empty()) {
    // Page 0 holds the header, known only at the end: a placeholder now, the page at Finish.
    page0_ = page_;
    file_->stream().write(std::string(kPageSize, '\0').data(), kPageSize);
  } else {
    file_->stream().write(page_.data(), kPageSize);
  }
  page_.clear();
}

void PagedWriter::Append(const std::string& bytes) {
  size_t at = 0;
  while (at < bytes.size()) {
    const size_t take = std::min(bytes.size() - at, size_t(kPageData) - page_.size());
    page_.append(bytes, at, take);
    at += take;
    position_ += take;
    if (page_.size() == kPageData) FlushPage();
  }
}

uint64_t PagedWriter::Finish(const std::string& header) {
  if (!page_.empty()) {
    position_ += kPageData - page_.size();
    page_.resize(kPageData, '\0');
    FlushPage();
  }
  const uint64_t pages = position_ / kPageData;
  std::string& p0 = page0_;
  p0.replace(0, header.size(), header);
  p0.resize(kPageData);
  const uint32_t crc = Crc32c(reinterpret_cast<const uint8_t*>(p0.data()), kPageData);
  for (int i = 3; i >= 0; --i) p0.push_back(char(uint8_t(crc >> (8 * i))));
  file_->stream().seekp(0);
  file_->stream().write(p0.data(), kPageSize);
  file_->stream().seekp(0, std::ios::end);
  return pages * kPageSize;
}

uint64_t BitReader::Take(int bits) {
  uint64_t result = 0;
  int got = 0;
  const uint8_t* d = bytes_.data();
  // Fast path: eight bytes hold the value (bits + shift <= 64).
  const uint64_t byte = bit_ >> 3;
  const int shift = int(bit_ & 7);
  if (bits + shift <= 64 && byte + 8 <= bytes_.size()) {
    uint64_t w;
    std::memcpy(&w, d + byte, 8);  // little-endian host (as every supported machine)
    w >>= shift;
    bit_ += uint64_t(bits);
    return bits == 64 ? w : w & ((uint64_t(1) << bits) - 1);
  }
  while (got < bits) {
    const uint64_t b = bit_ >> 3;
    const int off = int(bit_ & 7);
    const int take = std::min(8 - off, bits - got);
    const uint64_t v = (uint64_t(d[b]) >> off) & ((1u << take) - 1);
    result |= v << got;
    got += take;
    bit_ += uint64_t(take);
  }
  return result;
}

void BitReader::Compact() {
  const size_t whole = size_t(bit_ / 8);
  if (whole == 0) return;
  bytes_.erase(bytes_.begin(), bytes_.begin() + std::ptrdiff_t(whole));
  bit_ -= uint64_t(whole) * 8;
}

void BitWriter::Put(uint64_t value, int bits) {
  if (bits == 0) return;
  if (bits < 64) value &= (uint64_t(1) << bits) - 1;
  // Feed the accumulator in pieces so that it never overflows 64 bits.
  while (bits > 0) {
    const int room = 64 - acc_bits_;
    const int take = std::min(room, bits);
    const uint64_t part = take == 64 ? value : value & ((uint64_t(1) << take) - 1);
    acc_ |= part << acc_bits_;
    acc_bits_ += take;
    value = take == 64 ? 0 : value >> take;
    bits -= take;
    while (acc_bits_ >= 8) {
      bytes_.push_back(char(uint8_t(acc_)));
      acc_ >>= 8;
      acc_bits_ -= 8;
    }
  }
}

std::string BitWriter::Take() {
  if (acc_bits_ > 0) bytes_.push_back(char(uint8_t(acc_)));
  acc_ = 0;
  acc_bits_ = 0;
  std::string out;
  out.swap(bytes_);
  return out;
}

int BitsForRange(int64_t min, int64_t max) {
  const uint64_t range = uint64_t(max) - uint64_t(min);
  int bits = 0;
  while (bits < 64 && (range >> bits) != 0) ++bits;
  return bits;
}

}  // namespace hm::formats::e57
