#include "actuation/signal_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace chicane::actuation {

namespace {

std::uint64_t LoadLittle(const std::uint8_t* d) noexcept {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | d[i];
  return v;
}
void StoreLittle(std::uint64_t v, std::uint8_t* d) noexcept {
  for (int i = 0; i < 8; ++i) {
    d[i] = static_cast<std::uint8_t>(v & 0xFFu);
    v >>= 8;
  }
}
std::uint64_t LoadBig(const std::uint8_t* d) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[i];
  return v;
}
void StoreBig(std::uint64_t v, std::uint8_t* d) noexcept {
  for (int i = 7; i >= 0; --i) {
    d[i] = static_cast<std::uint8_t>(v & 0xFFu);
    v >>= 8;
  }
}

int Severity(EncodeStatus s) { return static_cast<int>(s); }

}  // namespace

const char* ToString(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kOutOfRange: return "out_of_range";
    case DecodeStatus::kNotPresent: return "not_present";
    case DecodeStatus::kWrongLength: return "wrong_length";
    case DecodeStatus::kUnknownId: return "unknown_id";
    case DecodeStatus::kNotData: return "not_data";
  }
  return "?";
}

const char* ToString(EncodeStatus s) {
  switch (s) {
    case EncodeStatus::kOk: return "ok";
    case EncodeStatus::kClampedToRange: return "clamped_to_range";
    case EncodeStatus::kClampedToBits: return "clamped_to_bits";
    case EncodeStatus::kNotFinite: return "not_finite";
  }
  return "?";
}

SignalCodec::SignalCodec(const DbcSignal& s, std::uint32_t message_dlc)
    : order_(s.byte_order),
      type_(s.value_type),
      signed_(s.is_signed),
      range_set_(s.range_set),
      length_(s.length_bits),
      factor_(s.factor),
      offset_(s.offset),
      min_(s.minimum),
      max_(s.maximum) {
  if (message_dlc > kCanMaxDataBytes)
    throw std::runtime_error("signal " + s.name + ": messages longer than 8 bytes (CAN FD) are not supported");
  if (length_ < 1 || length_ > 64) throw std::runtime_error("signal " + s.name + ": length must be 1..64 bits");
  mask_ = length_ == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << length_) - 1);
  if (order_ == ByteOrder::kIntel) {
    if (s.start_bit + length_ > 64) throw std::runtime_error("signal " + s.name + " does not fit 8 bytes");
    shift_ = s.start_bit;
  } else {
    const std::uint32_t msb_linear = (s.start_bit / 8) * 8 + (7 - s.start_bit % 8);
    const std::uint32_t lsb_linear = msb_linear + length_ - 1;
    if (s.start_bit >= 64 || lsb_linear > 63) throw std::runtime_error("signal " + s.name + " does not fit 8 bytes");
    shift_ = 63 - lsb_linear;
  }
  if (type_ == ValueType::kInteger) {
    if (signed_) {
      raw_min_ = -std::ldexp(1.0, static_cast<int>(length_) - 1);
      raw_max_ = std::ldexp(1.0, static_cast<int>(length_) - 1) - 1.0;
      if (length_ == 64) raw_max_ = std::nextafter(std::ldexp(1.0, 63), 0.0);
    } else {
      raw_min_ = 0.0;
      raw_max_ = std::ldexp(1.0, static_cast<int>(length_)) - 1.0;
      if (length_ >= 63) raw_max_ = std::nextafter(std::ldexp(1.0, 63), 0.0);  // kept in int64
    }
    const double p1 = raw_min_ * factor_ + offset_;
    const double p2 = raw_max_ * factor_ + offset_;
    eff_min_ = std::min(p1, p2);
    eff_max_ = std::max(p1, p2);
  } else {
    const double big = type_ == ValueType::kFloat32 ? 3.4e38 : 1.7e308;
    eff_min_ = -big;
    eff_max_ = big;
  }
  if (range_set_) {
    const double lo = std::max(eff_min_, min_);
    const double hi = std::min(eff_max_, max_);
    if (lo <= hi) {
      eff_min_ = lo;
      eff_max_ = hi;
    }
  }
  tol_ = 1e-9 * (std::fabs(min_) + std::fabs(max_) + std::fabs(factor_));
}

std::uint64_t SignalCodec::ExtractBits(const std::uint8_t* d) const noexcept {
  const std::uint64_t word = order_ == ByteOrder::kIntel ? LoadLittle(d) : LoadBig(d);
  return (word >> shift_) & mask_;
}

void SignalCodec::InsertBits(std::uint64_t bits, std::uint8_t* d) const noexcept {
  std::uint64_t word = order_ == ByteOrder::kIntel ? LoadLittle(d) : LoadBig(d);
  word &= ~(mask_ << shift_);
  word |= (bits & mask_) << shift_;
  if (order_ == ByteOrder::kIntel) {
    StoreLittle(word, d);
  } else {
    StoreBig(word, d);
  }
}

double SignalCodec::RawToPhysical(std::int64_t raw) const noexcept {
  return static_cast<double>(raw) * factor_ + offset_;
}

SignalValue SignalCodec::Decode(const std::uint8_t* d) const noexcept {
  SignalValue v;
  const std::uint64_t bits = ExtractBits(d);
  if (type_ == ValueType::kFloat32) {
    const auto f = std::bit_cast<float>(static_cast<std::uint32_t>(bits));
    v.raw = static_cast<std::int64_t>(bits);
    v.physical = static_cast<double>(f) * factor_ + offset_;
  } else if (type_ == ValueType::kFloat64) {
    v.raw = static_cast<std::int64_t>(bits);
    v.physical = std::bit_cast<double>(bits) * factor_ + offset_;
  } else {
    std::int64_t raw = static_cast<std::int64_t>(bits);
    if (signed_ && length_ < 64 && ((bits >> (length_ - 1)) & 1u) != 0) {
      raw = static_cast<std::int64_t>(bits | ~mask_);
    }
    v.raw = raw;
    v.physical = RawToPhysical(raw);
  }
  v.status = DecodeStatus::kOk;
  if (range_set_ && (!(v.physical >= min_ - tol_) || !(v.physical <= max_ + tol_))) v.status = DecodeStatus::kOutOfRange;
  return v;
}

EncodeResult SignalCodec::Encode(double physical, std::uint8_t* d) const noexcept {
  EncodeResult r;
  double p = physical;
  if (!std::isfinite(p)) {
    r.status = EncodeStatus::kNotFinite;
    p = std::clamp(0.0, eff_min_, eff_max_);
  } else if (range_set_ && (p < min_ || p > max_)) {
    r.status = EncodeStatus::kClampedToRange;
  } else if (p < eff_min_ || p > eff_max_) {
    r.status = EncodeStatus::kClampedToBits;
  }
  p = std::clamp(p, eff_min_, eff_max_);
  if (type_ == ValueType::kFloat32) {
    const auto f = static_cast<float>((p - offset_) / factor_);
    InsertBits(std::bit_cast<std::uint32_t>(f), d);
    r.physical_sent = static_cast<double>(f) * factor_ + offset_;
    return r;
  }
  if (type_ == ValueType::kFloat64) {
    const double f = (p - offset_) / factor_;
    InsertBits(std::bit_cast<std::uint64_t>(f), d);
    r.physical_sent = f * factor_ + offset_;
    return r;
  }
  double raw_d = std::round((p - offset_) / factor_);
  raw_d = std::clamp(raw_d, raw_min_, raw_max_);
  auto raw = static_cast<std::int64_t>(raw_d);
  // Rounding may step just outside the encode limits (e.g. a range edge that is not a multiple of
  // the factor): step back inside so the receiver never decodes an out-of-range value.
  double sent = RawToPhysical(raw);
  const int inward_if_above = factor_ > 0 ? -1 : 1;
  if (sent > eff_max_ + tol_) {
    raw += inward_if_above;
  } else if (sent < eff_min_ - tol_) {
    raw -= inward_if_above;
  }
  sent = RawToPhysical(raw);
  InsertBits(static_cast<std::uint64_t>(raw), d);
  r.physical_sent = sent;
  return r;
}

void SignalCodec::EncodeCounter(std::uint64_t count, std::uint64_t modulus, std::uint8_t* d) const noexcept {
  InsertBits(modulus == 0 ? count : count % modulus, d);
}

bool SignalCodec::CheckCounterModulus(std::uint64_t modulus) const noexcept {
  if (modulus == 0 || type_ != ValueType::kInteger || signed_) return false;
  return length_ >= 64 || modulus <= (std::uint64_t{1} << length_);
}

MessageCodec::MessageCodec(const DbcMessage& message) : message_(message) {
  if (message_.dlc > kCanMaxDataBytes)
    throw std::runtime_error("message " + message_.name + ": longer than 8 bytes (CAN FD) is not supported");
  codecs_.reserve(message_.signals.size());
  for (std::size_t i = 0; i < message_.signals.size(); ++i) {
    codecs_.emplace_back(message_.signals[i], message_.dlc);
    if (message_.signals[i].mux_role == MuxRole::kMultiplexor) multiplexor_ = static_cast<int>(i);
  }
}

int MessageCodec::IndexOf(const std::string& signal_name) const {
  for (std::size_t i = 0; i < message_.signals.size(); ++i)
    if (message_.signals[i].name == signal_name) return static_cast<int>(i);
  return -1;
}

DecodeStatus MessageCodec::Decode(const CanFrame& frame, std::span<SignalValue> out) const noexcept {
  if (frame.rtr || frame.error) return DecodeStatus::kNotData;
  if (frame.len != message_.dlc) return DecodeStatus::kWrongLength;
  std::uint8_t d[8] = {};
  std::memcpy(d, frame.data.data(), frame.len);
  std::int64_t mux = -1;
  if (multiplexor_ >= 0) mux = codecs_[static_cast<std::size_t>(multiplexor_)].Decode(d).raw;
  DecodeStatus worst = DecodeStatus::kOk;
  const std::size_t n = std::min(out.size(), codecs_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const DbcSignal& s = message_.signals[i];
    if (s.mux_role == MuxRole::kMultiplexed && static_cast<std::int64_t>(s.mux_value) != mux) {
      out[i] = SignalValue{};
      continue;
    }
    out[i] = codecs_[i].Decode(d);
    if (out[i].status == DecodeStatus::kOutOfRange) worst = DecodeStatus::kOutOfRange;
  }
  return worst;
}

EncodeStatus MessageCodec::Encode(std::span<const double> values, CanFrame* frame,
                                  std::span<EncodeResult> results) const noexcept {
  frame->id = message_.id;
  frame->extended = message_.extended;
  frame->rtr = false;
  frame->error = false;
  frame->len = static_cast<std::uint8_t>(message_.dlc);
  frame->data.fill(0);
  std::uint8_t d[8] = {};
  EncodeStatus worst = EncodeStatus::kOk;
  std::int64_t mux = -1;
  if (multiplexor_ >= 0 && static_cast<std::size_t>(multiplexor_) < values.size()) {
    const auto m = static_cast<std::size_t>(multiplexor_);
    codecs_[m].Encode(values[m], d);
    mux = codecs_[m].Decode(d).raw;
  }
  const std::size_t n = std::min(values.size(), codecs_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const DbcSignal& s = message_.signals[i];
    EncodeResult r;
    if (s.mux_role == MuxRole::kMultiplexed && static_cast<std::int64_t>(s.mux_value) != mux) {
      r.physical_sent = 0.0;
    } else {
      r = codecs_[i].Encode(values[i], d);
    }
    if (Severity(r.status) > Severity(worst)) worst = r.status;
    if (i < results.size()) results[i] = r;
  }
  std::memcpy(frame->data.data(), d, frame->len);
  return worst;
}

}  // namespace chicane::actuation
