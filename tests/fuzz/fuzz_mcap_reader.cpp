// libFuzzer harness of the MCAP reader (vgt::mcap::McapReader): any bytes either open, through
// the summary or by a scan, or are refused with an error that names the file; reading the
// messages of what opened either succeeds or is refused the same way. A scanned file's
// message count is what readMessages delivers.
#include "fuzz_support.hpp"

#include "vgt/recording/mcap.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include <fcntl.h>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vgt::mcap;
  // The reader works on a path: the input goes to a scratch file of this process.
  static const std::string path = "/tmp/vgt-fuzz-mcap-" + std::to_string(::getpid()) + ".mcap";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  vgt::fuzz::check(fd >= 0, "cannot write the scratch file", path);
  vgt::fuzz::check(::write(fd, data, size) == static_cast<ssize_t>(size), "short write", path);
  ::close(fd);
  const std::string prefix = path + ": ";
  McapReader r;
  const auto opened = r.open(path);
  if (!opened.ok()) {
    vgt::fuzz::check(opened.error().rfind(prefix, 0) == 0, "error does not name the file",
                     opened.error());
    return 0;
  }
  std::uint64_t delivered = 0;
  std::uint64_t previous = 0;
  const auto read = r.readMessages([&](const Message& m) {
    vgt::fuzz::check(m.logTime >= previous, "messages out of log-time order");
    previous = m.logTime;
    ++delivered;
    return true;
  });
  if (!read.ok()) {
    vgt::fuzz::check(read.error().rfind(prefix, 0) == 0, "error does not name the file",
                     read.error());
    return 0;
  }
  if (r.truncated())
    vgt::fuzz::check(delivered == r.statistics().messageCount, "scan count differs from messages");
  for (const ChunkInfo& c : r.chunks())
    vgt::fuzz::check(c.offset + c.length <= size, "a chunk outside the file");
  return 0;
}
