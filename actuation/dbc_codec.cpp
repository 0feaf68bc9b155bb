#include "actuation/dbc_codec.h"

#include <stdexcept>
#include <utility>

namespace chicane::actuation {

DbcCodec::DbcCodec(Dbc dbc) : dbc_(std::move(dbc)) {
  for (const auto& m : dbc_.messages) {
    if (m.dlc == 0 && m.name == "VECTOR__INDEPENDENT_SIG_MSG") continue;
    codecs_.emplace_back(m);
  }
}

const MessageCodec* DbcCodec::FindCodec(std::uint32_t id, bool extended) const {
  for (const auto& c : codecs_)
    if (c.message().id == id && c.message().extended == extended) return &c;
  return nullptr;
}

const MessageCodec* DbcCodec::FindCodec(std::string_view name) const {
  for (const auto& c : codecs_)
    if (c.message().name == name) return &c;
  return nullptr;
}

DecodedMessage DbcCodec::Decode(const CanFrame& frame) {
  DecodedMessage out;
  if (frame.rtr || frame.error) {
    ++counters_.not_data;
    out.status = DecodeStatus::kNotData;
    return out;
  }
  const MessageCodec* codec = FindCodec(frame.id, frame.extended);
  if (codec == nullptr) {
    ++counters_.unknown_id;
    out.status = DecodeStatus::kUnknownId;
    return out;
  }
  out.message = &codec->message();
  std::vector<SignalValue> values(codec->signal_count());
  out.status = codec->Decode(frame, values);
  if (out.status == DecodeStatus::kWrongLength) {
    ++counters_.wrong_length;
    return out;
  }
  ++counters_.decoded;
  if (out.status == DecodeStatus::kOutOfRange) ++counters_.out_of_range;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i].status == DecodeStatus::kNotPresent) continue;
    const DbcSignal& s = codec->message().signals[i];
    DecodedSignal d{s.name, s.unit, values[i], {}};
    auto it = s.value_descriptions.find(values[i].raw);
    if (it != s.value_descriptions.end()) d.label = it->second;
    out.signals.push_back(std::move(d));
  }
  return out;
}

CanFrame DbcCodec::Encode(std::string_view message_name, const std::map<std::string, double>& values,
                          std::vector<EncodedSignalReport>* report) const {
  const MessageCodec* codec = FindCodec(message_name);
  if (codec == nullptr) throw std::runtime_error(dbc_.source + ": no message named '" + std::string(message_name) + "'");
  std::vector<double> v(codec->signal_count(), 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    // Unspecified signals: the physical value of raw 0 (clamped into range by the codec).
    v[i] = codec->codec(i).offset();
  }
  for (const auto& [name, value] : values) {
    const int i = codec->IndexOf(name);
    if (i < 0) throw std::runtime_error("message " + std::string(message_name) + " has no signal '" + name + "'");
    v[static_cast<std::size_t>(i)] = value;
  }
  std::vector<EncodeResult> results(v.size());
  CanFrame frame;
  codec->Encode(v, &frame, results);
  if (report != nullptr) {
    report->clear();
    for (const auto& [name, value] : values) {
      const auto i = static_cast<std::size_t>(codec->IndexOf(name));
      report->push_back({name, value, results[i]});
    }
  }
  return frame;
}

}  // namespace chicane::actuation
