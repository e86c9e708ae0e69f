#include "vgt/widgets/recorded_session.hpp"

#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"

#include <QByteArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>

#include <cmath>
#include <exception>
#include <utility>

namespace vgt::gui {

namespace {

std::string configProblem(const std::string& recording, const char* attachment,
                          const ConfigError& e) {
  return recording + ": the " + attachment + " attachment, field " +
         (e.path().empty() ? std::string("(whole text)") : e.path()) + ": " + e.reason();
}

// The clearance the session kept, from its settings (see the header); absent: the default;
// present but not a distance: an error naming the field.
Result<double> settingsClearance(const std::string& recording, const std::string& settings) {
  if (settings.empty()) return kDefaultClearance;
  QJsonParseError pe{};
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(settings), &pe);
  if (pe.error != QJsonParseError::NoError || !doc.isObject())
    return fail(recording + ": the settings attachment is not a JSON object (offset " +
                std::to_string(pe.offset) + ": " + pe.errorString().toStdString() + ")");
  const QJsonObject top = doc.object();
  const QJsonObject session = top.value("session").toObject();
  const struct {
    const char* field;
    QJsonObject object;
  } places[] = {{"/clearance", top},
                {"/session/clearance", session},
                {"/session/console/clearance", session.value("console").toObject()},
                {"/session/controller/clearance", session.value("controller").toObject()}};
  for (const auto& p : places) {
    if (!p.object.contains("clearance")) continue;
    const QJsonValue v = p.object.value("clearance");
    if (!v.isDouble() || !(v.toDouble() >= 0.0) || !std::isfinite(v.toDouble()))
      return fail(recording + ": the settings attachment, field " + p.field +
                  ": expected a distance of 0 in or more");
    return v.toDouble();
  }
  return kDefaultClearance;
}

}  // namespace

Result<RecordedSession> replayRecordedSession(std::unique_ptr<ReplaySource> source,
                                              const std::string& manipulatorDescription,
                                              const std::string& cellDescription,
                                              const std::string& settings) {
  const std::string recording = source->name();
  if (manipulatorDescription.empty())
    return fail(recording + ": the recording holds no manipulator description");
  RecordedSession s;
  try {
    s.manipulator = parseManipulator(manipulatorDescription,
                                     recording + " (manipulator description attachment)");
  } catch (const ConfigError& e) {
    return fail(configProblem(recording, "manipulator description", e));
  } catch (const std::exception& e) {
    return fail(recording + ": the manipulator description attachment: " + e.what());
  }
  ObstacleSet cell;
  if (!cellDescription.empty()) {
    try {
      cell = parseObstacleSet(cellDescription, recording + " (cell attachment)");
    } catch (const ConfigError& e) {
      return fail(configProblem(recording, "cell", e));
    } catch (const std::exception& e) {
      return fail(recording + ": the cell attachment: " + e.what());
    }
  }
  Result<double> clearance = settingsClearance(recording, settings);
  if (!clearance) return fail(clearance.error());
  if (!(source->period() > 0.0)) return fail(recording + ": the recording gives no control period");
  s.console = std::make_unique<ReplayConsole>(std::move(source), s.manipulator, std::move(cell),
                                              clearance.value());
  return s;
}

}  // namespace vgt::gui
