#pragma once
// The jog increment chosen on the toolbar and used by the jog dock.

namespace vgt::gui {

// Jog increments chosen on the toolbar: 0 means continuous.
struct JogIncrement {
  double value = 0.0;  // inches for lengths, degrees for angles
};

}  // namespace vgt::gui
