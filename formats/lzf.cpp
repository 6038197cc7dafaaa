// LZF (libLZF's format), the codec of PCD's binary_compressed bodies; declared in pcd.h.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "formats/pcd.h"

namespace hm::formats {

std::string LzfCompress(const std::string& in) {
  const uint8_t* ip = reinterpret_cast<const uint8_t*>(in.data());
  const size_t n = in.size();
  std::string out;
  out.reserve(n + n / 32 + 16);
  constexpr int kHashBits = 14;
  std::vector<int64_t> table(size_t(1) << kHashBits, -1);
  size_t lit_start = 0;
  auto flush_literals = [&](size_t end) {
    while (lit_start < end) {
      size_t run = std::min<size_t>(32, end - lit_start);
      out.push_back(static_cast<char>(run - 1));
      out.append(in, lit_start, run);
      lit_start += run;
    }
  };
  size_t i = 0;
  while (i + 2 < n) {
    uint32_t v = (uint32_t(ip[i]) << 16) | (uint32_t(ip[i + 1]) << 8) | ip[i + 2];
    uint32_t hsh = ((v * 2654435761u) >> (32 - kHashBits)) & ((1u << kHashBits) - 1);
    int64_t ref = table[hsh];
    table[hsh] = static_cast<int64_t>(i);
    size_t off = ref >= 0 ? i - static_cast<size_t>(ref) - 1 : 0;
    if (ref >= 0 && off < 8192 && std::memcmp(ip + ref, ip + i, 3) == 0) {
      size_t len = 3;
      const size_t max_len = std::min<size_t>(264, n - i);
      while (len < max_len && ip[ref + len] == ip[i + len]) ++len;
      flush_literals(i);
      size_t l = len - 2;
      if (l < 7) {
        out.push_back(static_cast<char>((l << 5) | (off >> 8)));
      } else {
        out.push_back(static_cast<char>((7 << 5) | (off >> 8)));
        out.push_back(static_cast<char>(l - 7));
      }
      out.push_back(static_cast<char>(off & 0xff));
      i += len;
      lit_start = i;
    } else {
      ++i;
    }
  }
  flush_literals(n);
  return out;
}

std::string LzfDecompress(const std::string& in, size_t expected_size) {
  std::string out;
  out.reserve(expected_size);
  const uint8_t* p = reinterpret_cast<const uint8_t*>(in.data());
  size_t i = 0, n = in.size();
  while (i < n) {
    unsigned ctrl = p[i++];
    if (ctrl < 32) {
      size_t run = ctrl + 1;
      if (i + run > n) throw std::runtime_error("LZF literal run past end of data");
      out.append(in, i, run);
      i += run;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (i >= n) throw std::runtime_error("LZF stream truncated");
        len += p[i++];
      }
      if (i >= n) throw std::runtime_error("LZF stream truncated");
      size_t back = ((ctrl & 0x1f) << 8) + p[i++] + 1;
      if (back > out.size()) throw std::runtime_error("LZF back reference before start");
      size_t from = out.size() - back;
      for (size_t k = 0; k < len + 2; ++k) out.push_back(out[from + k]);
    }
    if (out.size() > expected_size) throw std::runtime_error("LZF output larger than declared");
  }
  if (out.size() != expected_size) throw std::runtime_error("LZF output size mismatch");
  return out;
}

}  // namespace hm::formats
