#include "vgt/input_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace vgt {

namespace {

std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

// Closes on every path out of readInputFile.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

InputFile readInputFile(const std::string& path, std::size_t maxBytes) {
  InputFile out;
  // O_NONBLOCK: opening a FIFO for reading blocks until a writer appears; with it the open
  // returns at once and the type check below refuses the FIFO.
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY)};
  if (f.fd < 0) {
    out.error = std::string("cannot open: ") + std::strerror(errno);
    return out;
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    out.error = std::string("cannot stat: ") + std::strerror(errno);
    return out;
  }
  if (!S_ISREG(st.st_mode)) {
    out.error = "not a regular file (" + kindOf(st.st_mode) + ")";
    return out;
  }
  const auto tooLarge = [&] {
    out.text.clear();
    out.error = "larger than the " + std::to_string(maxBytes) + "-byte limit";
  };
  if (static_cast<unsigned long long>(st.st_size) > maxBytes) {
    tooLarge();
    return out;
  }
  out.text.reserve(static_cast<std::size_t>(st.st_size));
  // Read to the end rather than st_size bytes: the file may change while it is read, and a
  // file that grows past the cap is refused like one that was too large from the start.
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      out.text.clear();
      out.error = std::string("read error: ") + std::strerror(errno);
      return out;
    }
    if (n == 0) break;
    if (out.text.size() + static_cast<std::size_t>(n) > maxBytes) {
      tooLarge();
      return out;
    }
    out.text.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace vgt
