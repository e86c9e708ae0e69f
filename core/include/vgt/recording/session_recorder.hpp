#pragma once
// The session recorder: every cycle's state, every event and every operator command of a
// Runtime, written into an MCAP file (mcap.hpp) that SessionRecording (session_recording.hpp)
// reads back. docs/recording.md lists the channels, their schemas and the attachments.
//
// The hand-off. The loop copies a fixed-size record per cycle, per event and per command it
// picks up into preallocated single-producer single-consumer rings: no allocation, no lock,
// no I/O on its side. A writer thread drains the rings, encodes JSON and writes the file; it
// flushes the open chunk at least once a second, so that a power loss loses at most that much.
// A full ring drops the record and counts it (the runtime then warns, and stops the recording
// if the writer stays behind); a write error (a full disk) stops the recording with a warning
// naming the reason and the file. The loop never waits for the writer, except in virtual time
// (waitWhenFull), where nothing depends on the loop's wall speed.
//
// Files. Named by the start time (UTC) and the manipulator in a directory
// (defaultRecordingDirectory()), e.g. 2026-12-23T14-30-05Z_sers-8dof.mcap, and rotated at a
// size cap: the next file of the session gets _2, _3, ... before the extension. Each file holds
// the schemas, the channels, the attachments and the metadata, so that each replays on its own.

#include "vgt/result.hpp"
#include "vgt/runtime/lockfree.hpp"
#include "vgt/runtime/runtime.hpp"

#include <atomic>
#include <cstdint>
#include <ctime>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vgt {

// How a session is recorded (the console's and vgt-sim's start options fill it in).
struct RecordingOptions {
  bool enabled = true;
  std::string directory;  // empty: defaultRecordingDirectory()
  std::string path;       // one file named by the caller (parts after it: _2, ...); empty: by date
  std::uint64_t sizeCap = std::uint64_t{512} << 20;  // bytes per file before the next part
  std::size_t chunkSize = std::size_t{1} << 20;      // bytes per MCAP chunk
  bool syncChunks = true;                            // fdatasync each chunk as it is written
  double flushInterval =
      1.0;               // s of wall time: the open chunk goes to the file at least this often
  std::string cell;      // the work cell as vgt-obstacles JSON (writeObstacleSet), or empty
  std::string settings;  // the caller's settings as a JSON object (controller, console)
};

// $XDG_STATE_HOME/vgt/recordings, else $HOME/.local/state/vgt/recordings.
std::string defaultRecordingDirectory();
// "2026-12-23T14-30-05Z_sers-8dof.mcap"; part 2 and later: "..._sers-8dof_2.mcap". Characters
// of the name outside [A-Za-z0-9._-] become '-'.
std::string recordingFileName(const std::string& manipulator, std::time_t startUtc, int part = 1);
// `path` for part 1, "dir/name_2.mcap" (before the extension) for later parts.
std::string recordingPartPath(const std::string& path, int part);

// What the loop hands over per cycle: the published state and this cycle's timing.
struct CycleRecord {
  RuntimeSnapshot state;
  std::int64_t timeNs = 0;  // the cycle's start on the runtime's clock
  double period = 0.0;      // s since the previous cycle's start (0 for the first)
  double work = 0.0;        // s of the loop's own work in this cycle
  std::uint32_t session = 0;
};

// An operator command the loop picked up from its mailbox.
struct CommandRecord {
  enum class Kind : std::uint8_t {
    JogCartesian,
    JogVirtual,
    JogReal,
    MoveTo,
    PlayProgram,
    Enable,
    Disable,
    Reset,
    Stop,
    EStop,
    SpeedOverride,
    Recover,
    Cell,
  };
  Kind kind = Kind::Stop;
  std::int64_t timeNs = 0;
  std::uint64_t cycle = 0;
  ControlCommand jog;     // the jogs: kind, twist (in/s, rad/s), frame, joint, jointRate
  MoveTarget target;      // MoveTo
  char program[64] = {};  // PlayProgram: its name
  std::size_t first = 0, size = 0;
  bool singleStep = false;
  int joint = -1;             // Recover
  double value = 0.0;         // SpeedOverride: the fraction; Cell: the clearance (in)
  std::size_t obstacles = 0;  // Cell: 0 switches the check off
  std::uint32_t session = 0;
};

std::string_view toString(CommandRecord::Kind k);

class SessionRecorder {
 public:
  struct Context {
    const Manipulator* manipulator = nullptr;
    RuntimeConfig config;
    std::string backend, law;
    std::function<LoopStatistics()> statistics;  // read by the writer thread once a second
    bool waitWhenFull = false;                   // virtual time: the loop waits for the writer
  };
  explicit SessionRecorder(Context context);
  ~SessionRecorder();
  SessionRecorder(const SessionRecorder&) = delete;
  SessionRecorder& operator=(const SessionRecorder&) = delete;

  // Opens the first file (failing with the file and the reason) and starts the writer thread.
  // Returns the file's path. A recording already running is stopped first.
  Result<std::string> start(const RecordingOptions& options);
  // Drains what the loop handed over, ends the file and joins the writer. Fails with the
  // reason if the recording had stopped on an error or could not be closed.
  Result<> stop();
  bool recording() const;  // started and not stopped (not even by a failure)
  // Counts the recordings started, so that the loop sees a new one.
  std::uint32_t session() const { return session_.load(std::memory_order_acquire); }
  std::string path() const;                // the file being written (the latest part)
  std::vector<std::string> files() const;  // every part of this recording so far

  // ---- the loop's side: no allocation, no lock ----
  // The slot for this cycle, or nullptr (not recording; the ring full: counted as dropped).
  CycleRecord* beginCycle();
  void commitCycle();
  void pushEvent(const Event& e);
  void pushCommand(CommandRecord& c);  // stamps the session
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  // The writer stopped on an error: the reason, naming the file; else nullptr.
  const char* failure() const;
  // The loop gives up on this recording (the writer fell behind): nothing more is taken and
  // the writer ends the file with what it has.
  void abandon();
  // The file being written, for the loop's warnings (a fixed buffer, no allocation).
  const char* currentFile() const;

  // ---- any thread but the loop ----
  // A console-side command the runtime does not see (acknowledge, limit mode, ...): `json`
  // is a JSON object of its fields, or empty.
  void noteOperator(std::int64_t timeNs, std::string kind, std::string json);

 private:
  struct Writer;
  struct EventRecord {
    Event event;
    std::uint32_t session = 0;
  };
  struct Note {
    std::int64_t timeNs = 0;
    std::uint64_t cycle = 0;
    std::string kind, json;
  };
  static constexpr std::size_t kCycles = 1024, kEvents = 512, kCommands = 128;

  void run(std::uint32_t session);
  bool stopped() const;  // failed or abandoned
  void setFailure(const std::string& text);
  void publishPath(const std::string& path);

  Context context_;
  std::unique_ptr<SpscRing<CycleRecord, kCycles>> cycles_;
  std::unique_ptr<SpscRing<EventRecord, kEvents>> events_;
  std::unique_ptr<SpscRing<CommandRecord, kCommands>> commands_;
  std::atomic<std::uint32_t> session_{0}, active_{0};
  CycleRecord* slot_ = nullptr;  // the loop's: the cycle slot claimed last
  std::atomic<std::uint64_t> dropped_{0}, lastCycle_{0};
  std::atomic<bool> quit_{false}, failed_{false}, abandoned_{false}, writerDone_{true};
  char failureText_[320] = {};
  char paths_[2][256] = {};
  std::atomic<int> pathIndex_{0};
  mutable std::mutex notesMutex_;  // notes_; the paths' strings (never the loop)
  std::deque<Note> notes_;
  std::vector<std::string> files_;
  std::string stopError_;
  std::unique_ptr<Writer> writer_;
  std::thread thread_;
};

namespace detail {

// For tests: called by the writer thread before each pass over the rings, so that a test can
// stall the writer there and make the loop's side overflow. nullptr: none.
using RecorderWriterHook = void (*)();
void setRecorderWriterHook(RecorderWriterHook hook);

}  // namespace detail

}  // namespace vgt
