#pragma once
// The messages one side of the Raptor link sends (TxMessageSet) and receives (RxMessageSet), built
// from the DBC once, with typed fields bound to (message, signal) slots. Used by the autonomy side
// (RaptorInterface) and the Raptor's side (sim/raptor_emulator) alike. Construction may throw;
// Set/Get/Encode/Decode are noexcept and allocate nothing.

#include <cstdint>
#include <string>
#include <vector>

#include "actuation/can_frame.h"
#include "actuation/dbc.h"
#include "actuation/raptor_config.h"
#include "actuation/signal_codec.h"

namespace chicane::actuation {

struct FieldHandle {
  int message = -1;
  int signal = -1;
  bool valid() const { return message >= 0; }
};

class TxMessageSet {
 public:
  /// messages: DBC message names, each sent once per cycle. counters: message -> counter signal
  /// (from the config; entries for messages outside this set are ignored).
  TxMessageSet(const RaptorCanConfig& config, const std::vector<std::string>& messages);

  /// Throws std::runtime_error if the reference names a message outside this set.
  FieldHandle Bind(const SignalRef& ref) const;
  void Set(FieldHandle h, double value) noexcept;
  double Get(FieldHandle h) const noexcept;

  std::size_t size() const { return codecs_.size(); }
  const MessageCodec& codec(std::size_t i) const { return codecs_[i]; }
  /// Writes message i with its current values; if advance_counter, its rolling counter steps
  /// first (modulus from the config). results[i] gets the per-signal encode outcome. noexcept.
  EncodeStatus Encode(std::size_t i, bool advance_counter, CanFrame* frame) noexcept;
  /// The physical value the receiver decodes for this field in the last Encode of its message.
  double Sent(FieldHandle h) const noexcept;
  std::uint64_t counter(std::size_t i) const { return counts_[i]; }
  bool has_counter(std::size_t i) const { return counter_signal_[i] >= 0; }

 private:
  std::vector<MessageCodec> codecs_;
  std::vector<std::vector<double>> values_;
  std::vector<std::vector<EncodeResult>> results_;
  std::vector<int> counter_signal_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t modulus_ = 8;
};

struct RxCounters {
  std::uint64_t frames = 0;          ///< frames of this set decoded
  std::uint64_t wrong_length = 0;    ///< rejected: length differs from the DBC
  std::uint64_t out_of_range = 0;    ///< decoded frames with a signal outside its DBC range
  std::uint64_t ignored = 0;         ///< ids outside this set, remote and error frames
};

class RxMessageSet {
 public:
  RxMessageSet(const RaptorCanConfig& config, const std::vector<std::string>& messages);

  FieldHandle Bind(const SignalRef& ref) const;
  /// Decodes the frame if its id belongs to the set: returns the message index, or -1 (ignored or
  /// rejected; *status says which).
  int Decode(const CanFrame& frame, DecodeStatus* status) noexcept;
  double Get(FieldHandle h) const noexcept;
  DecodeStatus StatusOf(FieldHandle h) const noexcept;
  /// Receive time of the last accepted frame of message i (-1 before the first).
  double last_rx_s(std::size_t i) const { return last_rx_s_[i]; }
  std::uint64_t received(std::size_t i) const { return received_[i]; }
  std::size_t size() const { return codecs_.size(); }
  const MessageCodec& codec(std::size_t i) const { return codecs_[i]; }
  const RxCounters& counters() const { return counters_; }

 private:
  std::vector<MessageCodec> codecs_;
  std::vector<std::vector<SignalValue>> values_;
  std::vector<double> last_rx_s_;
  std::vector<std::uint64_t> received_;
  RxCounters counters_;
};

/// Unique message names (in first-seen order) of the set references.
template <typename Array>
std::vector<std::string> MessagesOf(const Array& refs) {
  std::vector<std::string> out;
  for (const auto& r : refs) {
    if (!r.set()) continue;
    bool seen = false;
    for (const auto& m : out) seen = seen || m == r.message;
    if (!seen) out.push_back(r.message);
  }
  return out;
}

}  // namespace chicane::actuation
