// LASzip's arithmetic coder, models and integer compressor (see laz_coder.h). The constants are
// those of the format: 32-bit interval renormalised below 2^24, bit models with a 13-bit
// probability and counts halved beyond 2^13, symbol models with a 15-bit distribution and
// counts halved beyond 2^15, both re-estimated on a cycle growing by 5/4 up to a bound.
#include "formats/laz_coder.h"

#include <algorithm>

namespace hm::formats::laz {
namespace {

using namespace coder;  // NOLINT: the format's constants, declared in the header
constexpr uint32_t kBitMaxCount = 1u << kBitShift;
constexpr uint32_t kSymMaxCount = 1u << kSymShift;

}  // namespace

void BitModel::Reset() {
  bit_0_count = 1;
  bit_count = 2;
  bit_0_prob = 1u << (kBitShift - 1);
  update_cycle = bits_until_update = 4;
}

void BitModel::Update() {
  if ((bit_count += update_cycle) > kBitMaxCount) {
    bit_count = (bit_count + 1) >> 1;
    bit_0_count = (bit_0_count + 1) >> 1;
    if (bit_0_count == bit_count) ++bit_count;
  }
  const uint32_t scale = 0x80000000u / bit_count;
  bit_0_prob = (bit_0_count * scale) >> (31 - kBitShift);
  update_cycle = std::min<uint32_t>((5 * update_cycle) >> 2, 64);
  bits_until_update = update_cycle;
}

SymbolModel::SymbolModel(uint32_t symbols) : symbols_(symbols) {
  distribution.resize(symbols);
  counts.resize(symbols);
  last_symbol = symbols - 1;
  if (symbols > 16) {
    uint32_t table_bits = 3;
    while (symbols > (1u << (table_bits + 2))) ++table_bits;
    table_shift = kSymShift - table_bits;
    table.resize((1u << table_bits) + 2);
  }
  Reset();
}

void SymbolModel::Reset() {
  std::fill(counts.begin(), counts.end(), 1u);
  total_count = 0;
  update_cycle = symbols_;
  Update();
  symbols_until_update = update_cycle = (symbols_ + 6) >> 1;
}

void SymbolModel::Update() {
  if ((total_count += update_cycle) > kSymMaxCount) {
    total_count = 0;
    for (uint32_t& c : counts) {
      c = (c + 1) >> 1;
      total_count += c;
    }
  }
  const uint32_t scale = 0x80000000u / total_count;
  uint32_t sum = 0;
  for (uint32_t s = 0; s < symbols_; ++s) {
    distribution[s] = (scale * sum) >> (31 - kSymShift);
    sum += counts[s];
  }
  if (!table.empty()) {
    // table[t]: the symbol whose interval holds t << table_shift.
    uint32_t s = 0;
    for (uint32_t t = 0; t < table.size(); ++t) {
      const uint32_t v = t << table_shift;
      while (s + 1 < symbols_ && distribution[s + 1] <= v) ++s;
      table[t] = s;
    }
  }
  update_cycle = std::min<uint32_t>((5 * update_cycle) >> 2, (symbols_ + 6) << 3);
  symbols_until_update = update_cycle;
}

// --- Encoder -------------------------------------------------------------------------------

void Encoder::Reset() {
  out_.clear();
  base_ = 0;
  length_ = kMaxLength;
}

void Encoder::WriteBits(uint32_t bits, uint32_t value) {
  if (bits > 19) {
    WriteShort(value & 0xFFFF);
    value >>= 16;
    bits -= 16;
  }
  const uint32_t init = base_;
  base_ += value * (length_ >>= bits);
  if (init > base_) PropagateCarry();
  if (length_ < kMinLength) Renormalize();
}

void Encoder::WriteShort(uint32_t value) {
  const uint32_t init = base_;
  base_ += value * (length_ >>= 16);
  if (init > base_) PropagateCarry();
  if (length_ < kMinLength) Renormalize();
}

void Encoder::WriteInt(uint32_t value) {
  WriteShort(value & 0xFFFF);
  WriteShort(value >> 16);
}

void Encoder::Done() {
  const uint32_t init = base_;
  bool another_byte = true;
  if (length_ > 2 * kMinLength) {
    base_ += kMinLength;
    length_ = kMinLength >> 1;
  } else {
    base_ += kMinLength >> 1;
    length_ = kMinLength >> 9;
    another_byte = false;
  }
  if (init > base_) PropagateCarry();
  Renormalize();
  out_.append(another_byte ? 3 : 2, '\0');
}

// --- Decoder -------------------------------------------------------------------------------

Decoder::Decoder(const uint8_t* begin, const uint8_t* end) : p_(begin), end_(end) {
  length_ = kMaxLength;
  for (int i = 0; i < 4; ++i) value_ = (value_ << 8) | NextByte();
}

uint32_t Decoder::ReadBits(uint32_t bits) {
  if (bits > 19) {
    const uint32_t low = ReadShort();
    return (ReadBits(bits - 16) << 16) | low;
  }
  const uint32_t sym = value_ / (length_ >>= bits);
  value_ -= length_ * sym;
  if (length_ < kMinLength) Renormalize();
  return sym;
}

uint32_t Decoder::ReadShort() {
  const uint32_t sym = value_ / (length_ >>= 16);
  value_ -= length_ * sym;
  if (length_ < kMinLength) Renormalize();
  return sym;
}

uint32_t Decoder::ReadInt() {
  const uint32_t low = ReadShort();
  return (ReadShort() << 16) | low;
}

// --- IntegerCoder --------------------------------------------------------------------------

IntegerCoder::IntegerCoder(uint32_t bits, uint32_t contexts) {
  if (bits > 0 && bits < 32) {
    corr_bits_ = bits;
    corr_range_ = 1u << bits;
    corr_min_ = -static_cast<int32_t>(corr_range_ / 2);
    corr_max_ = static_cast<int32_t>(corr_min_ + corr_range_ - 1);
  } else {
    corr_bits_ = 32;
    corr_range_ = 0;
    corr_min_ = INT32_MIN;
    corr_max_ = INT32_MAX;
  }
  bits_.assign(contexts, SymbolModel(corr_bits_ + 1));
  correctors_.resize(corr_bits_ + 1);  // [0] unused: k == 0 is coded with a bit model
}

void IntegerCoder::Reset() {
  for (SymbolModel& m : bits_) m.Reset();
  corrector0_.Reset();
  for (auto& m : correctors_) m.reset();
  k_ = 0;
}

void IntegerCoder::Compress(Encoder& enc, int32_t pred, int32_t real, uint32_t context) {
  // The corrector in two's complement, folded into [corr_min, corr_max].
  int64_t c = static_cast<int64_t>(real) - pred;
  if (corr_range_ != 0) {
    if (c < corr_min_) c += corr_range_;
    if (c > corr_max_) c -= corr_range_;
  } else {
    c = static_cast<int32_t>(static_cast<uint32_t>(c));
  }
  const int32_t corr = static_cast<int32_t>(c);
  // k = bits needed for |c| - (c > 0): correctors -2^(k-1)+1..-2^(k-1)... share one k.
  uint32_t c1 = corr <= 0 ? 0u - static_cast<uint32_t>(corr) : static_cast<uint32_t>(corr) - 1;
  uint32_t k = 0;
  while (c1) {
    c1 >>= 1;
    ++k;
  }
  k_ = k;
  enc.EncodeSymbol(bits_[context], k);
  if (k == 0) {
    enc.EncodeBit(corrector0_, static_cast<uint32_t>(corr));
    return;
  }
  if (k == 32) return;  // only INT32_MIN needs 32 bits; k alone identifies it
  // Map the corrector onto 0 .. 2^k - 1: negatives below, positives above 2^(k-1).
  uint32_t v = corr < 0 ? static_cast<uint32_t>(corr + static_cast<int32_t>((1u << k) - 1))
                        : static_cast<uint32_t>(corr - 1);
  if (k <= kBitsHigh) {
    enc.EncodeSymbol(Corrector(k), v);
  } else {
    const uint32_t low_bits = k - kBitsHigh;
    enc.EncodeSymbol(Corrector(k), v >> low_bits);
    enc.WriteBits(low_bits, v & ((1u << low_bits) - 1));
  }
}

int32_t IntegerCoder::Decompress(Decoder& dec, int32_t pred, uint32_t context) {
  const uint32_t k = dec.DecodeSymbol(bits_[context]);
  k_ = k;
  int32_t corr;
  if (k == 0) {
    corr = static_cast<int32_t>(dec.DecodeBit(corrector0_));
  } else if (k < 32) {
    uint32_t v;
    if (k <= kBitsHigh) {
      v = dec.DecodeSymbol(Corrector(k));
    } else {
      const uint32_t low_bits = k - kBitsHigh;
      v = dec.DecodeSymbol(Corrector(k)) << low_bits;
      v |= dec.ReadBits(low_bits);
    }
    if (v >= (1u << (k - 1))) {
      corr = static_cast<int32_t>(v + 1);
    } else {
      corr = static_cast<int32_t>(v - ((1u << k) - 1));
    }
  } else {
    corr = corr_min_;
  }
  uint32_t real = static_cast<uint32_t>(pred) + static_cast<uint32_t>(corr);
  if (corr_range_ != 0) {
    const int32_t r = static_cast<int32_t>(real);
    if (r < 0) {
      real += corr_range_;
    } else if (real >= corr_range_) {
      real -= corr_range_;
    }
  }
  return static_cast<int32_t>(real);
}

}  // namespace hm::formats::laz
