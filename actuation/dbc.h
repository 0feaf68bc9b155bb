#pragma once
// The Vector DBC database as the IAC CAN1 files use it and as other DBCs commonly do: messages,
// signals (Intel / Motorola byte order, signed, factor and offset, range, unit, receivers), value
// tables, comments, attribute definitions and values (cycle times from GenMsgCycleTime) and simple
// multiplexing (one multiplexor `M`, multiplexed signals `m<k>`). Setup code: parsing throws
// DbcParseError naming the source and line; nothing here is used on a real-time path (see
// actuation/signal_codec.h for that).

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace chicane::actuation {

enum class ByteOrder : std::uint8_t {
  kIntel,     ///< `@1`: little endian, start bit = least significant bit
  kMotorola,  ///< `@0`: big endian, start bit = most significant bit (DBC "sawtooth" numbering)
};

enum class MuxRole : std::uint8_t {
  kNone,
  kMultiplexor,  ///< `M`: its raw value selects which multiplexed signals are present
  kMultiplexed,  ///< `m<k>`: present only when the multiplexor's raw value is k
};

/// SIG_VALTYPE_: how the raw bits are interpreted.
enum class ValueType : std::uint8_t { kInteger, kFloat32, kFloat64 };

struct DbcSignal {
  std::string name;
  std::uint32_t start_bit = 0;    ///< DBC numbering: bit i is bit (i % 8) of byte (i / 8)
  std::uint32_t length_bits = 0;  ///< [1, 64]
  ByteOrder byte_order = ByteOrder::kIntel;
  bool is_signed = false;
  ValueType value_type = ValueType::kInteger;
  double factor = 1.0;  ///< physical = raw * factor + offset
  double offset = 0.0;
  double minimum = 0.0;    ///< physical range; only meaningful when range_set
  double maximum = 0.0;
  bool range_set = false;  ///< false when the DBC says [0|0], which means "unset"
  std::string unit;
  std::vector<std::string> receivers;
  MuxRole mux_role = MuxRole::kNone;
  std::uint32_t mux_value = 0;  ///< for kMultiplexed
  std::string comment;
  std::map<std::int64_t, std::string> value_descriptions;  ///< VAL_
  std::map<std::string, std::string> attributes;          ///< BA_ ... SG_ (value as written)
  int line = 0;                                           ///< where the SG_ line is
};

struct DbcMessage {
  std::uint32_t id = 0;  ///< 11- or 29-bit identifier, without the DBC's extended flag (bit 31)
  bool extended = false;
  std::string name;
  std::uint32_t dlc = 0;  ///< payload length in bytes
  std::string transmitter;
  std::vector<DbcSignal> signals;
  std::string comment;
  std::map<std::string, std::string> attributes;  ///< BA_ ... BO_ (value as written)
  std::optional<double> cycle_time_ms;            ///< GenMsgCycleTime (own value or the default)
  int line = 0;

  const DbcSignal* FindSignal(std::string_view signal_name) const;
  /// The multiplexor signal, or nullptr.
  const DbcSignal* Multiplexor() const;
};

struct DbcAttributeDefinition {
  std::string object_type;  ///< "" (network), "BU_", "BO_", "SG_" or "EV_"
  std::string name;
  std::string value_type;  ///< INT, HEX, FLOAT, STRING or ENUM
  std::vector<std::string> enum_values;
  double minimum = 0.0, maximum = 0.0;
  std::optional<std::string> default_value;  ///< BA_DEF_DEF_
};

struct Dbc {
  std::string source;  ///< file name or label the text came from (used in messages)
  std::string version;
  std::vector<std::string> nodes;
  std::vector<DbcMessage> messages;
  std::map<std::string, std::map<std::int64_t, std::string>> value_tables;  ///< VAL_TABLE_
  std::vector<DbcAttributeDefinition> attribute_definitions;
  std::map<std::string, std::string> network_attributes;
  std::string comment;  ///< CM_ "network comment";

  const DbcMessage* FindMessage(std::uint32_t id, bool extended = false) const;
  const DbcMessage* FindMessage(std::string_view message_name) const;
};

/// A parse or consistency error: what() reads "<source>:<line>: <reason>".
class DbcParseError : public std::runtime_error {
 public:
  DbcParseError(const std::string& source, int line, const std::string& reason);
  int line() const { return line_; }

 private:
  int line_;
};

/// Parses DBC text. Throws DbcParseError on malformed text and on inconsistencies: a signal that
/// does not fit the message length, a zero factor, a duplicate message id or signal name, a
/// comment/value table/attribute naming an unknown message or signal, multiplexed signals without
/// a multiplexor. Unknown top-level keywords are errors; the known sections this project does not
/// use (EV_, SIG_GROUP_, BO_TX_BU_, SG_MUL_VAL_, ...) are read and skipped.
Dbc ParseDbc(std::string_view text, const std::string& source = "<dbc>");

/// Reads a file and parses it; throws std::runtime_error when the file cannot be read.
Dbc LoadDbcFile(const std::string& path);

}  // namespace chicane::actuation
