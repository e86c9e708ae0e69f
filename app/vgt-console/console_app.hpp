#pragma once
// vgt-console's start-up: the options (start_options.hpp), the session they open
// (session.hpp), the start dialog, the main window that wires the views to the session, and
// the self-test. This header gathers them for main.cpp and the GUI tests.

#include "main_window.hpp"
#include "self_test.hpp"
#include "session.hpp"
#include "start_dialog.hpp"
#include "start_options.hpp"

namespace vgt::gui {

// The interactive program: the start dialog (unless the command line chose), the session, the
// main window; a session that does not start returns to the dialog with the reason.
int runConsole(StartOptions options);

}  // namespace vgt::gui
