#pragma once
// Encoding and decoding of DBC signals in classic (<= 8 byte) CAN frames. SignalCodec and
// MessageCodec are built once from the parsed DBC (setup, may throw); their Encode/Decode calls are
// noexcept and allocate nothing, so the Raptor interface uses them on its real-time path.
//
// Bit layout: the 8 payload bytes are read as one 64-bit word, little-endian for Intel signals
// (start bit = least significant bit, position start_bit) and big-endian for Motorola signals
// (start bit = most significant bit in the DBC "sawtooth" numbering, i.e. bit start%8 of byte
// start/8, continuing into the next byte's bit 7).
//
// Decoding gives physical = raw * factor + offset and flags a value outside the DBC range
// (kOutOfRange; the value is still returned). Encoding clamps to the DBC range, or, where the range
// is [0|0] ("unset"), to what the bits can hold, and reports the clamp. Rolling counters are never
// clamped: EncodeCounter wraps the count at a configured modulus.

#include <cstdint>
#include <span>
#include <string>

#include "actuation/can_frame.h"
#include "actuation/dbc.h"

namespace chicane::actuation {

enum class DecodeStatus : std::uint8_t {
  kOk,
  kOutOfRange,    ///< decoded, but outside the DBC's [min|max]
  kNotPresent,    ///< multiplexed signal whose multiplexor value is not selected in this frame
  kWrongLength,   ///< frame length differs from the DBC's DLC: nothing decoded
  kUnknownId,     ///< no message with this id in the DBC
  kNotData,       ///< remote or error frame
};
const char* ToString(DecodeStatus s);

enum class EncodeStatus : std::uint8_t {
  kOk,
  kClampedToRange,  ///< the requested value lay outside the DBC range
  kClampedToBits,   ///< outside what the bits hold (range unset, or wider than the bits)
  kNotFinite,       ///< NaN or infinity requested: the in-range value nearest 0 was sent
};
const char* ToString(EncodeStatus s);

struct SignalValue {
  double physical = 0.0;
  std::int64_t raw = 0;  ///< raw integer, sign-extended for signed signals
  DecodeStatus status = DecodeStatus::kNotPresent;
};

struct EncodeResult {
  double physical_sent = 0.0;  ///< what the receiver decodes (after clamping and quantisation)
  EncodeStatus status = EncodeStatus::kOk;
};

class SignalCodec {
 public:
  SignalCodec() = default;
  /// Throws std::runtime_error if the message is longer than 8 bytes or the signal does not fit.
  SignalCodec(const DbcSignal& signal, std::uint32_t message_dlc);

  std::uint64_t ExtractBits(const std::uint8_t* data8) const noexcept;
  void InsertBits(std::uint64_t bits, std::uint8_t* data8) const noexcept;

  SignalValue Decode(const std::uint8_t* data8) const noexcept;
  EncodeResult Encode(double physical, std::uint8_t* data8) const noexcept;
  /// Writes count % modulus (modulus in [1, 2^length]; checked at configuration, see
  /// CheckCounterModulus). Never clamps.
  void EncodeCounter(std::uint64_t count, std::uint64_t modulus, std::uint8_t* data8) const noexcept;
  /// True if modulus values 0..modulus-1 fit the signal's bits (and its DBC range, if set,
  /// is not what limits it: counters ignore the range by design).
  bool CheckCounterModulus(std::uint64_t modulus) const noexcept;

  /// Encode limits: the DBC range intersected with what the bits hold.
  double physical_min() const { return eff_min_; }
  double physical_max() const { return eff_max_; }
  double factor() const { return factor_; }
  double offset() const { return offset_; }
  std::uint32_t length_bits() const { return length_; }
  bool range_set() const { return range_set_; }

 private:
  double RawToPhysical(std::int64_t raw) const noexcept;

  ByteOrder order_ = ByteOrder::kIntel;
  ValueType type_ = ValueType::kInteger;
  bool signed_ = false;
  bool range_set_ = false;
  std::uint32_t length_ = 0;
  std::uint32_t shift_ = 0;  ///< position of the signal's LSB in the 64-bit word
  std::uint64_t mask_ = 0;
  double factor_ = 1.0, offset_ = 0.0;
  double min_ = 0.0, max_ = 0.0;          ///< DBC range
  double raw_min_ = 0.0, raw_max_ = 0.0;  ///< integer limits of the bits
  double eff_min_ = 0.0, eff_max_ = 0.0;  ///< physical encode limits
  double tol_ = 0.0;                      ///< range tolerance for decode (rounding of decimals)
};

class MessageCodec {
 public:
  /// Throws std::runtime_error if the message does not fit a classic CAN frame.
  explicit MessageCodec(const DbcMessage& message);

  const DbcMessage& message() const { return message_; }
  std::size_t signal_count() const { return message_.signals.size(); }
  const SignalCodec& codec(std::size_t i) const { return codecs_[i]; }
  /// Index of a signal by name, or -1.
  int IndexOf(const std::string& signal_name) const;

  /// Decodes every signal into out[0..signal_count). Returns kWrongLength (nothing decoded) if the
  /// frame length differs from the DLC, kOutOfRange if any present signal is out of range.
  DecodeStatus Decode(const CanFrame& frame, std::span<SignalValue> out) const noexcept;

  /// Encodes values[i] for signal i into *frame (id, flags and length set; bytes not covered stay
  /// 0). A multiplexed signal is written only when its value matches the multiplexor's value.
  /// results may be empty; otherwise it gets one entry per signal. Returns the worst status.
  EncodeStatus Encode(std::span<const double> values, CanFrame* frame, std::span<EncodeResult> results) const noexcept;

 private:
  DbcMessage message_;
  std::vector<SignalCodec> codecs_;
  int multiplexor_ = -1;
};

}  // namespace chicane::actuation
