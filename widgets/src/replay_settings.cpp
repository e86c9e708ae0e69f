#include "vgt/widgets/replay_settings.hpp"

#include "vgt/controller/obstacle_file.hpp"

#include <QByteArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>

namespace vgt::gui {

namespace {

bool poseFrom(const QJsonObject& o, Pose& out) {
  const QJsonObject p = o.value("position").toObject(), q = o.value("orientation").toObject();
  if (p.isEmpty() || q.isEmpty()) return false;
  Eigen::Quaterniond r(q.value("w").toDouble(), q.value("x").toDouble(), q.value("y").toDouble(),
                       q.value("z").toDouble());
  if (!(r.norm() > 1e-9)) return false;
  out = Pose::Identity();
  out.linear() = r.normalized().toRotationMatrix();
  out.translation() =
      Eigen::Vector3d(p.value("x").toDouble(), p.value("y").toDouble(), p.value("z").toDouble());
  return true;
}

// The console's own notes (RuntimeConsole's noteOperator calls), as against the runtime's
// commands. A note is stamped with the clock when the operator changed the setting, after the
// cycle of that time was shown: it holds from the next cycle on. The runtime's commands take
// effect in the cycle of their time.
bool consoleNote(const std::string& kind) {
  return kind == "jog_frame" || kind == "limit_mode" || kind == "null_space" ||
         kind == "clearance" || kind == "set_cell";
}

// One command applied to `s`; false if it changes no setting.
bool apply(const RecordedCommand& c, ReplaySettings& s) {
  const QJsonObject j = QJsonDocument::fromJson(QByteArray::fromStdString(c.json)).object();
  if (c.kind == "jog_frame") {
    const std::string name = j.value("frame").toString().toStdString();
    if (name.empty()) return false;
    s.frameName = name;
    if (name == "base")
      s.frame = ControlFrame::base();
    else if (name == "tool")
      s.frame = ControlFrame::tool();
    else
      s.frame = ControlFrame::user(Pose::Identity());  // its pose comes with its first jog
    return true;
  }
  if (c.kind == "jog_cartesian" && j.value("frame").toString() == "user") {
    Pose p;
    if (!poseFrom(j.value("frame_pose").toObject(), p)) return false;
    s.frame = ControlFrame::user(p);
    return true;
  }
  if (c.kind == "limit_mode") {
    const QString m = j.value("mode").toString();
    if (m == "stop")
      s.limitMode = LimitMode::Stop;
    else if (m == "scale")
      s.limitMode = LimitMode::Scale;
    else if (m == "sns")
      s.limitMode = LimitMode::Sns;
    else
      return false;
    return true;
  }
  if (c.kind == "null_space") {
    const std::string o = j.value("objective").toString().toStdString();
    for (NullSpaceObjective k :
         {NullSpaceObjective::None, NullSpaceObjective::Ones, NullSpaceObjective::Limits,
          NullSpaceObjective::Manipulability, NullSpaceObjective::Obstacles})
      if (o == toString(k)) {
        s.nullSpace = k;
        s.nullSpaceGain = j.value("gain").toDouble();
        return true;
      }
    return false;
  }
  if (c.kind == "set_cell") {
    const QJsonValue cell = j.value("cell");
    if (!cell.isObject()) return false;  // a recording of a console that kept only the count
    try {
      // The reader names every obstacle (an unnamed one "obstacle N"), as the views expect.
      s.cell = std::make_shared<const ObstacleSet>(parseObstacleSet(
          QJsonDocument(cell.toObject()).toJson(QJsonDocument::Compact).toStdString(),
          "the set_cell command at " + std::to_string(c.time) + " s"));
    } catch (const std::exception&) {
      return false;  // a cell that does not parse changes nothing: the one before stays
    }
    s.cellSource = j.value("source").toString().toStdString();
    return true;
  }
  // The runtime's cell command carries the clearance of its final check, which an empty cell
  // switches off (then the value says nothing); the console's own note always has it.
  if (c.kind == "clearance" || (c.kind == "cell" && j.value("obstacles").toInt() > 0)) {
    const QJsonValue v = j.value("clearance");
    if (!v.isDouble() || !(v.toDouble() >= 0.0) || !std::isfinite(v.toDouble())) return false;
    s.clearance = v.toDouble();
    return true;
  }
  return false;
}

}  // namespace

ReplaySettingsTrack::ReplaySettingsTrack(const std::vector<RecordedCommand>& commands,
                                         ReplaySettings initial)
    : initial_(std::move(initial)) {
  ReplaySettings s = initial_;
  for (const RecordedCommand& c : commands)
    if (apply(c, s))
      changes_.emplace_back(consoleNote(c.kind)
                                ? std::nextafter(c.time, std::numeric_limits<double>::infinity())
                                : c.time,
                            s);
  std::stable_sort(changes_.begin(), changes_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
}

const ReplaySettings& ReplaySettingsTrack::at(double time) const {
  const auto it = std::upper_bound(changes_.begin(), changes_.end(), time,
                                   [](double t, const auto& c) { return t < c.first; });
  return it == changes_.begin() ? initial_ : (it - 1)->second;
}

}  // namespace vgt::gui
