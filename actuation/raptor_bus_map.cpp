#include "actuation/raptor_bus_map.h"

#include <stdexcept>

namespace chicane::actuation {

namespace {

template <typename Codecs>
FieldHandle BindIn(const Codecs& codecs, const SignalRef& ref, const char* side) {
  if (!ref.set()) return {};
  for (std::size_t i = 0; i < codecs.size(); ++i) {
    if (codecs[i].message().name != ref.message) continue;
    const int s = codecs[i].IndexOf(ref.signal);
    if (s < 0) throw std::runtime_error("message " + ref.message + " has no signal " + ref.signal);
    return {static_cast<int>(i), s};
  }
  throw std::runtime_error(std::string("message ") + ref.message + " is not in the " + side + " set");
}

const DbcMessage& Need(const RaptorCanConfig& config, const std::string& name) {
  const DbcMessage* m = config.dbc.FindMessage(name);
  if (m == nullptr) throw std::runtime_error(config.dbc_path + ": no message " + name);
  return *m;
}

}  // namespace

TxMessageSet::TxMessageSet(const RaptorCanConfig& config, const std::vector<std::string>& messages)
    : modulus_(config.counter_modulus) {
  for (const auto& name : messages) {
    codecs_.emplace_back(Need(config, name));
    const MessageCodec& c = codecs_.back();
    values_.emplace_back(c.signal_count(), 0.0);
    // Initial values: the physical value of raw 0, clamped into range by the codec.
    for (std::size_t s = 0; s < c.signal_count(); ++s) values_.back()[s] = c.codec(s).offset();
    results_.emplace_back(c.signal_count());
    auto it = config.counters.find(name);
    counter_signal_.push_back(it == config.counters.end() ? -1 : c.IndexOf(it->second));
    counts_.push_back(0);
  }
}

FieldHandle TxMessageSet::Bind(const SignalRef& ref) const { return BindIn(codecs_, ref, "transmit"); }

void TxMessageSet::Set(FieldHandle h, double value) noexcept {
  if (h.valid()) values_[static_cast<std::size_t>(h.message)][static_cast<std::size_t>(h.signal)] = value;
}

double TxMessageSet::Get(FieldHandle h) const noexcept {
  return h.valid() ? values_[static_cast<std::size_t>(h.message)][static_cast<std::size_t>(h.signal)] : 0.0;
}

double TxMessageSet::Sent(FieldHandle h) const noexcept {
  return h.valid() ? results_[static_cast<std::size_t>(h.message)][static_cast<std::size_t>(h.signal)].physical_sent : 0.0;
}

EncodeStatus TxMessageSet::Encode(std::size_t i, bool advance_counter, CanFrame* frame) noexcept {
  const MessageCodec& c = codecs_[i];
  const EncodeStatus st = c.Encode(values_[i], frame, results_[i]);
  const int cs = counter_signal_[i];
  if (cs >= 0) {
    if (advance_counter) counts_[i] = (counts_[i] + 1) % modulus_;
    c.codec(static_cast<std::size_t>(cs)).EncodeCounter(counts_[i], modulus_, frame->data.data());
    results_[i][static_cast<std::size_t>(cs)].physical_sent = static_cast<double>(counts_[i]);
  }
  return st;
}

RxMessageSet::RxMessageSet(const RaptorCanConfig& config, const std::vector<std::string>& messages) {
  for (const auto& name : messages) {
    codecs_.emplace_back(Need(config, name));
    values_.emplace_back(codecs_.back().signal_count());
    last_rx_s_.push_back(-1.0);
    received_.push_back(0);
  }
}

FieldHandle RxMessageSet::Bind(const SignalRef& ref) const { return BindIn(codecs_, ref, "receive"); }

int RxMessageSet::Decode(const CanFrame& frame, DecodeStatus* status) noexcept {
  if (frame.rtr || frame.error) {
    ++counters_.ignored;
    *status = DecodeStatus::kNotData;
    return -1;
  }
  for (std::size_t i = 0; i < codecs_.size(); ++i) {
    const DbcMessage& m = codecs_[i].message();
    if (m.id != frame.id || m.extended != frame.extended) continue;
    // Decode into a scratch copy only if the length is right, so a rejected frame leaves the last
    // good values in place.
    if (frame.len != m.dlc) {
      ++counters_.wrong_length;
      *status = DecodeStatus::kWrongLength;
      return -1;
    }
    *status = codecs_[i].Decode(frame, values_[i]);
    ++counters_.frames;
    if (*status == DecodeStatus::kOutOfRange) ++counters_.out_of_range;
    last_rx_s_[i] = frame.t_s;
    ++received_[i];
    return static_cast<int>(i);
  }
  ++counters_.ignored;
  *status = DecodeStatus::kUnknownId;
  return -1;
}

double RxMessageSet::Get(FieldHandle h) const noexcept {
  return h.valid() ? values_[static_cast<std::size_t>(h.message)][static_cast<std::size_t>(h.signal)].physical : 0.0;
}

DecodeStatus RxMessageSet::StatusOf(FieldHandle h) const noexcept {
  return h.valid() ? values_[static_cast<std::size_t>(h.message)][static_cast<std::size_t>(h.signal)].status
                   : DecodeStatus::kNotPresent;
}

}  // namespace chicane::actuation
