#pragma once
// `chicane can decode` and `chicane can encode`: DBC decoding of candump logs and encoding of one
// message. Plain functions taking an options struct (CLI11 stays in main.cpp).

#include <iosfwd>
#include <string>
#include <vector>

namespace chicane::apps {

struct CanDecodeOptions {
  std::string dbc_file;  ///< required
  std::string log_file;  ///< candump -l log, required
  bool skip_unknown = false;  ///< leave out frames whose id the DBC does not know
};

/// Prints one JSON object per frame on out:
///   {"t_s": 1.5, "id": 1400, "name": "brake_pressure_cmd", "signals": {"brake_pressure_cmd": 500, ...}}
/// plus "status" when not ok (out_of_range, wrong_length, unknown_id, not_data) with "out_of_range": [names], "extended": true
/// for 29-bit ids, "interface" when not can0, and "labels" for signals with a VAL_ description.
/// A summary line (frames, rejected, unknown) goes to err. Returns the process exit code.
int RunCanDecode(const CanDecodeOptions& options, std::ostream& out, std::ostream& err);

struct CanEncodeOptions {
  std::string dbc_file;                  ///< required
  std::string message;                   ///< message name or numeric id
  std::vector<std::string> assignments;  ///< "signal=value"; value a number or a VAL_ label
  bool json = false;                     ///< print a JSON report instead of the cansend string
};

/// Prints the frame as `cansend` / candump text (e.g. 578#F401000000000000) on out, each clamped
/// value as a warning on err (or everything as one JSON object with --json). Returns the exit code.
int RunCanEncode(const CanEncodeOptions& options, std::ostream& out, std::ostream& err);

}  // namespace chicane::apps
