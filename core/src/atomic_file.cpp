#include "vgt/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <random>

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

namespace vgt {

namespace detail {
namespace {
std::atomic<SaveFaultHook> g_hook{nullptr};
}  // namespace
void setSaveFaultHook(SaveFaultHook hook) {
  g_hook.store(hook);
}
}  // namespace detail

namespace {

using detail::SaveStep;

// errno of an injected failure of `step`, or 0.
int injected(SaveStep step) {
  const detail::SaveFaultHook h = detail::g_hook.load();
  return h ? h(step) : 0;
}

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string baseName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// 64 bits from the kernel's random source: another process cannot guess the name and
// prepare a file or a symbolic link there (O_EXCL and O_NOFOLLOW refuse both anyway).
std::string randomSuffix() {
  std::uint64_t r = 0;
  if (::getrandom(&r, sizeof r, 0) != static_cast<ssize_t>(sizeof r)) {
    std::random_device rd;
    r = (std::uint64_t{rd()} << 32) ^ rd();
  }
  static const char digits[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 0; i < 16; ++i) s[static_cast<std::size_t>(i)] = digits[(r >> (4 * i)) & 0xF];
  return s;
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty() || path_.back() == '/') {
    error_ = path_ + ": not a file name";
    return;
  }
  dir_ = directoryOf(path_);
  int err = 0;
  for (int attempt = 0; attempt < 16 && fd_ < 0; ++attempt) {
    tmp_ = dir_ + "/." + baseName(path_) + ".tmp-" + randomSuffix();
    if ((err = injected(SaveStep::Create)) != 0) break;
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
    err = fd_ < 0 ? errno : 0;
    if (fd_ < 0 && err != EEXIST) break;
  }
  if (fd_ < 0) {
    tmp_.clear();  // nothing of ours to remove
    error_ = path_ + ": cannot create a temporary file in " + dir_ + ": " + std::strerror(err);
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) abandon();
}

void AtomicFile::abandon() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

bool AtomicFile::fail(const std::string& reason, int err) {
  abandon();
  error_ = path_ + ": " + reason + ": " + std::strerror(err);
  return false;
}

bool AtomicFile::write(std::string_view data) {
  if (!ok() || committed_) return false;
  std::size_t done = 0;
  while (done < data.size()) {
    if (const int e = injected(SaveStep::Write)) return fail("write failed", e);
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write failed", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool AtomicFile::commit() {
  if (!ok() || committed_) return false;
  // The data must be on disk before the rename makes it the file; otherwise a power cut
  // could leave an empty file under the old name.
  if (const int e = injected(SaveStep::Sync)) return fail("fsync failed", e);
  if (::fsync(fd_) != 0) return fail("fsync failed", errno);
  {
    const int e = injected(SaveStep::Close);
    const int rc = ::close(fd_);
    const int err = e ? e : errno;
    fd_ = -1;  // closed either way: close(2) must not be retried on Linux
    if (e || rc != 0) return fail("close failed", err);
  }
  {
    const int e = injected(SaveStep::Rename);
    if (e || ::rename(tmp_.c_str(), path_.c_str()) != 0)
      return fail("cannot replace the file", e ? e : errno);
  }
  tmp_.clear();
  committed_ = true;
  // The rename is a change of the directory: it survives a power cut once the directory is
  // synced. The new content is in place by now, but not yet durably, so this is an error.
  int e = injected(SaveStep::SyncDirectory);
  const int dfd = e ? -1 : ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) {
    error_ = path_ + ": saved, but the directory " + dir_ +
             " cannot be opened to sync it: " + std::strerror(e ? e : errno);
    return false;
  }
  if (::fsync(dfd) != 0) e = errno;
  ::close(dfd);
  if (e) {
    error_ =
        path_ + ": saved, but the directory " + dir_ + " could not be synced: " + std::strerror(e);
    return false;
  }
  return true;
}

Result<> saveFileAtomically(const std::string& path, std::string_view contents) {
  AtomicFile f(path);
  if (f.write(contents)) f.commit();
  if (!f.ok()) return vgt::fail(f.error());
  return {};
}

}  // namespace vgt
