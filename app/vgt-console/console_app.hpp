#pragma once
// vgt-console's start-up: the options (start_options.hpp), the session they open
// (session.hpp), the start dialog, the main window that wires the views to the session, and
// the self-test. This header gathers them for main.cpp and the GUI tests.

#include "main_window.hpp"
#include "self_test.hpp"
#include "session.hpp"
#include "start_dialog.hpp"
#include "start_options.hpp"

#include <QString>

#include <memory>

namespace vgt::gui {

// The interactive program: the start dialog (unless the command line chose), the session, the
// main window; a session that does not start returns to the dialog with the reason.
int runConsole(StartOptions options);

// A replay: the recording's session and the window over it (the window goes first).
struct ReplayWindow {
  std::unique_ptr<Session> session;
  std::unique_ptr<MainWindow> window;
};
// Opens `path` for replay in a new window (not shown yet); nothing and the message (the file
// and the reason) if it cannot be replayed.
std::unique_ptr<ReplayWindow> openReplayWindow(const QString& path, QString* error,
                                               int rendererChoice = 0);

}  // namespace vgt::gui
