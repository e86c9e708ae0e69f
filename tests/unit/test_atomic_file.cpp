// The one save procedure (vgt::saveFileAtomically, vgt::AtomicFile): a failure at any step,
// and a process killed at any moment, leave the previous file whole; no descriptor and no
// temporary file is left behind by a failure.
#include "vgt/atomic_file.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace vgt;
using detail::SaveStep;

namespace {

class AtomicSave : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("vgt-atomic-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    file = (dir / "cell.json").string();
  }
  void TearDown() override {
    detail::setSaveFaultHook(nullptr);
    fs::remove_all(dir);
  }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  int entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
  }
  static int openDescriptors() {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd")) ++n;
    return n;
  }
  fs::path dir;
  std::string file;
};

SaveStep g_failAt;
int failAt(SaveStep s) {
  return s == g_failAt ? EIO : 0;
}

}  // namespace

TEST_F(AtomicSave, WritesAndReplacesTheWholeContent) {
  ASSERT_TRUE(saveFileAtomically(file, "old\n").ok());
  EXPECT_EQ(read(file), "old\n");
  const Result<> r = saveFileAtomically(file, std::string(100000, 'n'));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(read(file), std::string(100000, 'n'));
  EXPECT_EQ(entries(), 1);  // no temporary file left
  EXPECT_EQ(fs::status(file).permissions() & fs::perms::owner_write, fs::perms::owner_write);
}

TEST_F(AtomicSave, AFailureAtAnyStepKeepsTheOldFileAndLeaksNothing) {
  ASSERT_TRUE(saveFileAtomically(file, "old content\n").ok());
  const int fds = openDescriptors();
  detail::setSaveFaultHook(failAt);
  for (SaveStep step :
       {SaveStep::Create, SaveStep::Write, SaveStep::Sync, SaveStep::Close, SaveStep::Rename}) {
    g_failAt = step;
    const Result<> r = saveFileAtomically(file, "new content\n");
    EXPECT_FALSE(r.ok()) << static_cast<int>(step);
    // The error names the file and gives the system's reason.
    EXPECT_EQ(r.error().rfind(file + ": ", 0), 0u) << r.error();
    EXPECT_NE(r.error().find("Input/output error"), std::string::npos) << r.error();
    EXPECT_EQ(read(file), "old content\n") << r.error();
    EXPECT_EQ(entries(), 1) << "a temporary file was left after: " << r.error();
    EXPECT_EQ(openDescriptors(), fds) << "a descriptor leaked after: " << r.error();
  }
  // Past the rename the new content is in place; a directory that cannot be synced is still
  // reported, because the save is not durable.
  g_failAt = SaveStep::SyncDirectory;
  const Result<> r = saveFileAtomically(file, "new content\n");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("directory"), std::string::npos) << r.error();
  EXPECT_EQ(read(file), "new content\n");
  EXPECT_EQ(entries(), 1);
  EXPECT_EQ(openDescriptors(), fds);
}

TEST_F(AtomicSave, AnUnwritablePlaceIsNamed) {
  const std::string missing = (dir / "no-such-dir" / "cell.json").string();
  const Result<> r = saveFileAtomically(missing, "x");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error().rfind(missing + ": cannot create a temporary file", 0), 0u) << r.error();
  EXPECT_NE(r.error().find("No such file or directory"), std::string::npos) << r.error();
  EXPECT_FALSE(saveFileAtomically(dir.string() + "/", "x").ok());
}

TEST_F(AtomicSave, TemporaryNamesAreFreshAndNotFollowed) {
  // Observe the temporary file while it is being written: it lives in the target's directory,
  // is hidden, and has a different random name each time.
  static std::vector<std::string> seen;
  static fs::path watched;
  seen.clear();
  watched = dir;
  detail::setSaveFaultHook([](SaveStep s) {
    if (s == SaveStep::Sync)
      for (const auto& e : fs::directory_iterator(watched))
        if (e.path().filename().string().rfind(".cell.json.tmp-", 0) == 0)
          seen.push_back(e.path().filename().string());
    return 0;
  });
  ASSERT_TRUE(saveFileAtomically(file, "a").ok());
  ASSERT_TRUE(saveFileAtomically(file, "b").ok());
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_NE(seen[0], seen[1]);
  EXPECT_EQ(seen[0].size(), std::string(".cell.json.tmp-").size() + 16);
  // A symbolic link where the target is replaced, not written through.
  detail::setSaveFaultHook(nullptr);
  const std::string victim = (dir / "victim").string();
  std::ofstream(victim) << "victim";
  fs::remove(file);
  fs::create_symlink(victim, file);
  ASSERT_TRUE(saveFileAtomically(file, "new").ok());
  EXPECT_EQ(read(victim), "victim");
  EXPECT_FALSE(fs::is_symlink(file));
  EXPECT_EQ(read(file), "new");
}

TEST_F(AtomicSave, StreamedFileAppearsOnlyAtCommit) {
  ASSERT_TRUE(saveFileAtomically(file, "old").ok());
  {
    AtomicFile f(file);
    ASSERT_TRUE(f.ok()) << f.error();
    ASSERT_TRUE(f.write("par"));
    EXPECT_EQ(read(file), "old");
    // Destroyed without commit: the old file stays and the temporary file goes.
  }
  EXPECT_EQ(read(file), "old");
  EXPECT_EQ(entries(), 1);
  AtomicFile f(file);
  ASSERT_TRUE(f.write("new ") && f.write("content"));
  ASSERT_TRUE(f.commit()) << f.error();
  EXPECT_EQ(read(file), "new content");
  EXPECT_FALSE(f.write("more"));  // committed: nothing more goes into the file
}

TEST_F(AtomicSave, AKillAtAnyMomentLeavesTheOldOrTheNewFileWhole) {
  // A child saves two large contents in turn, without end; it is SIGKILLed at a random moment.
  // Whatever it was doing, the file is one of the two contents, complete.
  const std::string a(1 << 20, 'a'), b(1 << 20, 'b');
  ASSERT_TRUE(saveFileAtomically(file, a).ok());
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> delayUs(0, 20000);
  for (int round = 0; round < 40; ++round) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      for (int k = 0;; ++k) (void)saveFileAtomically(file, k % 2 ? a : b);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delayUs(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const std::string now = read(file);
    ASSERT_TRUE(now == a || now == b)
        << "round " << round << ": " << now.size() << " bytes of a mix";
  }
  // A killed save may leave its temporary file (hidden, never the target); no other entry.
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "cell.json" || n.rfind(".cell.json.tmp-", 0) == 0) << n;
  }
}
