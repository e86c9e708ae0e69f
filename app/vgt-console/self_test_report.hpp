#pragma once
// The self-test's measurements and the one line of JSON it prints of them.

#include "vgt/runtime/loop_statistics.hpp"

#include <QSize>
#include <QString>

#include <string>
#include <vector>

namespace vgt::gui {

struct SelfTestFigures {
  QString screenshot;
  QSize image;               // the 3D view's capture
  QSize view;                // the 3D view's drawing area on screen
  QSize window;              // the main window
  QString renderer;          // "qt3d" or "painter"
  std::vector<double> fps;   // one sample a second after the warm-up; never empty
  double cpuMsPerFrame = 0;  // the process's CPU time (all threads) per frame while measuring
  double joggedInches = 0;
  int deadmanStops = 0;
  long long uiGapMaxMs = 0;
  int uiGapsOver100ms = 0;
  std::string loadAverage, realtime;
  LoopStatistics loop;
};

// One line of JSON, keys in a fixed order ("fps", "view_width", "loop": {"p99_ms", ...}).
std::string selfTestReport(const SelfTestFigures& f);

}  // namespace vgt::gui
