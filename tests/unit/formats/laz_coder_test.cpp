// LASzip's arithmetic coder and integer compressor (formats/laz_coder.h): what is encoded
// decodes back exactly, and the decoder stops at the end of its bytes.
#include "formats/laz_coder.h"

#include <gtest/gtest.h>

#include <climits>
#include <cstdint>
#include <random>
#include <vector>

namespace hm::formats {
namespace {

TEST(LazCoder, RoundTripsBitsSymbolsRawBitsAndIntegers) {
  std::mt19937 rng(3);
  laz::Encoder enc;
  laz::BitModel bit;
  laz::SymbolModel small(5), big(300);
  laz::IntegerCoder i32(32, 3), i16(16, 2);
  struct Op {
    int kind;
    uint32_t value, extra;
  };
  std::vector<Op> ops;
  const int32_t extremes[] = {INT32_MIN, INT32_MAX, 0, -1, 1, 255, 256, -256, 1 << 20};
  for (int i = 0; i < 50000; ++i) {
    Op op{static_cast<int>(rng() % 6), static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
    if (op.kind == 0) op.value = rng() % 10 == 0;  // a skewed bit
    if (op.kind == 1) op.value = rng() % 4 ? 2 : rng() % 5;
    if (op.kind == 2) op.value = rng() % 300;
    if (op.kind == 3) op.extra = 1 + rng() % 32;
    if (op.kind == 4 && rng() % 4 == 0) op.value = static_cast<uint32_t>(extremes[rng() % 9]);
    ops.push_back(op);
    switch (op.kind) {
      case 0:
        enc.EncodeBit(bit, op.value);
        break;
      case 1:
        enc.EncodeSymbol(small, op.value);
        break;
      case 2:
        enc.EncodeSymbol(big, op.value);
        break;
      case 3:
        if (op.extra < 32) op.value &= (1u << op.extra) - 1;
        ops.back() = op;
        enc.WriteBits(op.extra, op.value);
        break;
      case 4:
        i32.Compress(enc, int32_t(op.extra), int32_t(op.value), op.extra % 3);
        break;
      default:
        i16.Compress(enc, int32_t(op.extra % 65536), int32_t(op.value % 65536), op.extra % 2);
    }
  }
  enc.Done();
  const auto* p = reinterpret_cast<const uint8_t*>(enc.bytes().data());
  laz::Decoder dec(p, p + enc.bytes().size());
  bit.Reset();
  small.Reset();
  big.Reset();
  i32.Reset();
  i16.Reset();
  for (size_t i = 0; i < ops.size(); ++i) {
    const Op& op = ops[i];
    switch (op.kind) {
      case 0:
        ASSERT_EQ(dec.DecodeBit(bit), op.value) << i;
        break;
      case 1:
        ASSERT_EQ(dec.DecodeSymbol(small), op.value) << i;
        break;
      case 2:
        ASSERT_EQ(dec.DecodeSymbol(big), op.value) << i;
        break;
      case 3:
        ASSERT_EQ(dec.ReadBits(op.extra), op.value) << i;
        break;
      case 4:
        ASSERT_EQ(i32.Decompress(dec, int32_t(op.extra), op.extra % 3), int32_t(op.value)) << i;
        break;
      default:
        ASSERT_EQ(i16.Decompress(dec, int32_t(op.extra % 65536), op.extra % 2),
                  int32_t(op.value % 65536))
            << i;
    }
  }
  // The decoder consumed exactly what the encoder wrote; one more byte is past the end.
  EXPECT_THROW(dec.ReadBits(32), laz::CorruptData);
}

}  // namespace
}  // namespace hm::formats
