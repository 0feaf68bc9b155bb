#pragma once
// Logs in the `candump -l` format of Linux can-utils, one frame per line:
//   (0000001436.509052) can0 044#2A366C2BBA
// timestamp in seconds with 6 decimals (seconds zero-padded to 10 digits, as candump writes),
// interface name, then the frame: 3 hex digits for a standard id, 8 for an extended id or an error
// frame (with the 0x20000000 error flag), '#', the data bytes in upper-case hex; remote frames
// write 'R' and their DLC if it is not zero (123#R4). can-utils' log2asc/asc2log/canplayer read
// these files. The reader accepts what candump and asc2log write (including a trailing direction
// token " R"/" T"); CAN FD lines ("##") are rejected as unsupported.

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "actuation/can_frame.h"

namespace chicane::actuation {

/// Formats one line (without newline) into buf; returns its length, 0 if buf is too small.
/// noexcept, no allocation. Needs about 60 bytes for an 8-byte frame and a short interface name.
std::size_t FormatCandumpLine(const CanFrame& frame, std::string_view interface, char* buf, std::size_t size) noexcept;

struct LoggedFrame {
  CanFrame frame;
  std::string interface;
};

/// Parses one line. Returns false with a reason in *error (no allocation on success).
bool ParseCandumpLine(std::string_view line, LoggedFrame* out, std::string* error);

/// Writes frames to a file as they come; Write is noexcept and allocation-free (a failed write is
/// counted, not thrown).
class CandumpWriter {
 public:
  /// Throws std::runtime_error if the file cannot be opened.
  CandumpWriter(const std::string& path, std::string interface);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  void Write(const CanFrame& frame) noexcept;
  void Flush() noexcept;
  std::uint64_t written() const { return written_; }
  std::uint64_t failed() const { return failed_; }

 private:
  std::FILE* file_ = nullptr;
  std::string interface_;
  std::uint64_t written_ = 0, failed_ = 0;
};

/// Reads a whole log. Blank lines are skipped; any malformed line throws std::runtime_error
/// "<path>:<line>: <reason>".
std::vector<LoggedFrame> ReadCandumpLog(const std::string& path);

}  // namespace chicane::actuation
