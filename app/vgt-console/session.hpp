#pragma once
// A console session: the manipulator and the runtime with its backend, opened from the start
// options and connected with the event loop running.

#include "start_options.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/widgets/remote/remote_console.hpp"
#include "vgt/widgets/replay_console.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <QString>

#include <memory>
#include <optional>

namespace vgt::gui {

// What a session needs: the manipulator and the runtime with its backend; or, replaying a
// recording, the manipulator it recorded and the replay (then there is no runtime).
struct Session {
  std::shared_ptr<const Manipulator> manipulator;
  std::unique_ptr<RuntimeConsole> backend;
  std::unique_ptr<ReplayConsole> replay;
  // A runtime in another process (--connect): then there is no runtime here.
  std::unique_ptr<remote::RemoteConsole> remote;
  // What the views read and command: the replay, the remote runtime, or the runtime here.
  ConsoleBackend* console() const {
    if (replay) return replay.get();
    if (remote) return remote.get();
    return backend.get();
  }
};

// Registers the backends the console offers beyond the core's "sim" ("can"); once per process.
void registerConsoleBackends();

// Load the config, create the backend by name and start connecting (it returns before the
// backend is connected). On failure: nothing, and a message for a person (which file, which
// field, why; or why the backend cannot be created). `threaded` false: the runtime runs in
// virtual time (tests).
std::optional<Session> openSession(const StartOptions& options, QString* error,
                                   bool threaded = true);
// Wait, with the event loop running (a progress dialog after a moment, with Cancel), until
// the session's backend has connected: true; or false with why (no drive answers, a timeout,
// the operator cancelled). The UI stays live meanwhile; nothing blocks on the bus.
bool waitForConnection(Session& session, const StartOptions& options, QString* error);
// openSession and waitForConnection: a connected session, or nothing and the message.
std::optional<Session> startSession(const StartOptions& options, QString* error,
                                    bool threaded = true);
// A recorded session (an MCAP file) to replay: the manipulator and the cell from the
// recording itself, no runtime. On failure: nothing, and a message naming the file and why.
std::optional<Session> openReplaySession(const QString& path, QString* error);

}  // namespace vgt::gui
