#pragma once
// Whole-database encode/decode by message and signal name, for tools and tests (`chicane can
// decode|encode`). Allocates; not for the real-time path (the Raptor interface holds its own
// MessageCodecs). Counts frames it rejects: wrong length, unknown id, remote/error frames.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "actuation/can_frame.h"
#include "actuation/dbc.h"
#include "actuation/signal_codec.h"

namespace chicane::actuation {

struct DecodedSignal {
  std::string name;
  std::string unit;
  SignalValue value;
  std::string label;  ///< VAL_ description of the raw value, if any
};

struct DecodedMessage {
  const DbcMessage* message = nullptr;  ///< nullptr for unknown ids
  DecodeStatus status = DecodeStatus::kUnknownId;
  std::vector<DecodedSignal> signals;  ///< present signals only (multiplexed ones when selected)
};

struct EncodedSignalReport {
  std::string name;
  double requested = 0.0;
  EncodeResult result;
};

struct DbcCodecCounters {
  std::uint64_t decoded = 0;
  std::uint64_t wrong_length = 0;
  std::uint64_t unknown_id = 0;
  std::uint64_t not_data = 0;
  std::uint64_t out_of_range = 0;  ///< frames with at least one out-of-range signal
};

class DbcCodec {
 public:
  /// Throws std::runtime_error if a message does not fit a classic CAN frame (the DLC-0
  /// VECTOR__INDEPENDENT_SIG_MSG container is skipped).
  explicit DbcCodec(Dbc dbc);

  const Dbc& dbc() const { return dbc_; }
  const MessageCodec* FindCodec(std::uint32_t id, bool extended) const;
  const MessageCodec* FindCodec(std::string_view name) const;

  DecodedMessage Decode(const CanFrame& frame);

  /// Encodes one message by name. Signals not given are sent as raw 0. Throws std::runtime_error
  /// for an unknown message or signal name. The report lists every given signal's clamp status.
  CanFrame Encode(std::string_view message_name, const std::map<std::string, double>& values,
                  std::vector<EncodedSignalReport>* report) const;

  const DbcCodecCounters& counters() const { return counters_; }

 private:
  Dbc dbc_;
  std::vector<MessageCodec> codecs_;
  DbcCodecCounters counters_;
};

}  // namespace chicane::actuation
