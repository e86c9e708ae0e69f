#pragma once
// The one way this program saves a file (programs, obstacle sets, recordings written whole):
// the new content goes to a fresh temporary file next to the target, created with O_EXCL
// under an unpredictable name, written in full, fsynced and closed; only then is it renamed
// over the target, and the directory is fsynced so that the rename itself is on disk. A crash
// or a power cut at any moment leaves either the old file or the new one, never a mix, and a
// failure leaves the old file untouched and no temporary file behind.

#include "vgt/result.hpp"

#include <string>
#include <string_view>

namespace vgt {

// The whole content at once. A failure names the file and the reason with the errno text, e.g.
// "/data/cell.json: cannot create a temporary file in /data: Permission denied".
Result<> saveFileAtomically(const std::string& path, std::string_view contents);

// The same procedure for content produced piece by piece (a recording written as it runs):
// the temporary file is created by the constructor, filled by write() and becomes the file
// only at commit(). Destroyed without a successful commit(), it removes the temporary file and
// the target keeps its old content. Not thread-safe; one writer.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // False once any step failed; error() then names the file and the reason.
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  const std::string& path() const { return path_; }

  bool write(std::string_view data);
  // fsync, close, rename over the target, fsync the directory. True when the file is saved.
  bool commit();

 private:
  bool fail(const std::string& reason, int err);
  void abandon();

  std::string path_, dir_, tmp_, error_;
  int fd_ = -1;
  bool committed_ = false;
};

namespace detail {

// For tests: the steps of a save, so that a test can make one of them fail.
enum class SaveStep { Create, Write, Sync, Close, Rename, SyncDirectory };
// Called before each step; a non-zero return is taken as that step's errno and the step fails.
using SaveFaultHook = int (*)(SaveStep);
void setSaveFaultHook(SaveFaultHook hook);

}  // namespace detail

}  // namespace vgt
