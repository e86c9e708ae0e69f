#pragma once
// Reading an input document (a description, an obstacle file, a program) from disk, bounded:
// only a regular file is read, never a FIFO, a device or a directory (a FIFO would block the
// reader forever, /dev/zero would fill the memory), and only up to a size cap. The result
// carries the text or the reason it could not be read, with the system's errno text.

#include <cstddef>
#include <string>

namespace vgt {

// Every document this program reads is far smaller: the largest built-in description is
// about 10 KiB, a program of 10 000 waypoints about 3 MiB.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{4} << 20;

struct InputFile {
  std::string text;
  std::string error;  // empty when the whole file was read
  bool ok() const { return error.empty(); }
};

// The whole file, or why not: "cannot open: No such file or directory", "not a regular file
// (a FIFO)", "larger than the 4194304-byte limit", "read error: Input/output error".
InputFile readInputFile(const std::string& path, std::size_t maxBytes = kMaxInputFileBytes);

}  // namespace vgt
