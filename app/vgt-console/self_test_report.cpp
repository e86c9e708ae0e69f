#include "self_test_report.hpp"

#include <QJsonArray>
#include <QJsonDocument>

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace vgt::gui {

namespace {

// A JSON string literal, quotes and escapes included.
std::string quoted(const QString& s) {
  const QByteArray a = QJsonDocument(QJsonArray{s}).toJson(QJsonDocument::Compact);
  return a.mid(1, a.size() - 2).toStdString();
}

}  // namespace

std::string selfTestReport(const SelfTestFigures& f) {
  const double mean = f.fps.empty() ? 0.0
                                    : std::accumulate(f.fps.begin(), f.fps.end(), 0.0) /
                                          static_cast<double>(f.fps.size());
  const double least = f.fps.empty() ? 0.0 : *std::min_element(f.fps.begin(), f.fps.end());
  const LoopStatistics& st = f.loop;
  char buf[1600];
  std::snprintf(
      buf, sizeof buf,
      "{\"screenshot\": %s, \"width\": %d, \"height\": %d, \"view_width\": %d, "
      "\"view_height\": %d, \"window_width\": %d, \"window_height\": %d, \"renderer\": %s, "
      "\"fps\": %.1f, \"fps_min\": %.1f, \"fps_samples\": %zu, \"cpu_ms_per_frame\": %.2f, "
      "\"jogged_in\": %.2f, \"deadman_stops\": %d, \"ui_gap_max_ms\": %lld, "
      "\"ui_gaps_over_100ms\": %d, \"loadavg\": %s, \"realtime\": %s, "
      "\"loop\": {\"nominal_ms\": %.3f, \"p50_ms\": %.3f, \"p99_ms\": %.3f, \"max_ms\": %.3f, "
      "\"overruns\": %llu, \"cycles\": %llu, \"exec_p50_ms\": %.3f, \"exec_p99_ms\": %.3f, "
      "\"exec_max_ms\": %.3f}}",
      quoted(f.screenshot).c_str(), f.image.width(), f.image.height(), f.view.width(),
      f.view.height(), f.window.width(), f.window.height(), quoted(f.renderer).c_str(), mean, least,
      f.fps.size(), f.cpuMsPerFrame, f.joggedInches, f.deadmanStops, f.uiGapMaxMs,
      f.uiGapsOver100ms, quoted(QString::fromStdString(f.loadAverage)).c_str(),
      quoted(QString::fromStdString(f.realtime)).c_str(), st.nominalPeriod * 1e3,
      st.periodP50 * 1e3, st.periodP99 * 1e3, st.periodMax * 1e3,
      static_cast<unsigned long long>(st.overruns), static_cast<unsigned long long>(st.cycles),
      st.execP50 * 1e3, st.execP99 * 1e3, st.execMax * 1e3);
  return buf;
}

}  // namespace vgt::gui
