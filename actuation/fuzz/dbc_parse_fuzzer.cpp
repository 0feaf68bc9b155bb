// libFuzzer target for the DBC parser and codec: any input must either parse or throw
// DbcParseError / std::runtime_error; a parsed database must encode and decode every message
// without crashing (ASan/UBSan watch the rest). Build and run: see docs/notes/issue-7.md.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "actuation/dbc.h"
#include "actuation/dbc_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace chicane::actuation;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    DbcCodec codec(ParseDbc(text, "fuzz"));
    for (const auto& m : codec.dbc().messages) {
      const MessageCodec* mc = codec.FindCodec(m.id, m.extended);
      if (mc == nullptr) continue;
      CanFrame f;
      f.id = m.id;
      f.extended = m.extended;
      f.len = static_cast<std::uint8_t>(m.dlc);
      for (std::size_t i = 0; i < f.len && i < size; ++i) f.data[i] = data[i];
      const DecodedMessage d = codec.Decode(f);
      std::map<std::string, double> values;
      for (const auto& s : d.signals) values[s.name] = s.value.physical;
      codec.Encode(m.name, values, nullptr);
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
