#include "vgt/widgets/program.hpp"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSaveFile>

#include <cmath>

namespace vgt::gui {

namespace {

QJsonArray toArray(const JointVector& v, const std::vector<bool>& isAngle) {
  QJsonArray a;
  for (int i = 0; i < v.size(); ++i) a.append(isAngle[static_cast<std::size_t>(i)] ? radToDeg(v[i]) : v[i]);
  return a;
}

bool fromArray(const QJsonValue& val, int n, const std::vector<bool>& isAngle, JointVector& out, const QString& where,
               QString* error) {
  if (!val.isArray() || val.toArray().size() != n) {
    if (error) *error = QString("%1: expected %2 numbers").arg(where).arg(n);
    return false;
  }
  const QJsonArray a = val.toArray();
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    if (!a[i].isDouble() || !std::isfinite(a[i].toDouble())) {
      if (error) *error = QString("%1/%2: not a number").arg(where).arg(i);
      return false;
    }
    const double x = a[i].toDouble();
    out[i] = isAngle[static_cast<std::size_t>(i)] ? degToRad(x) : x;
  }
  return true;
}

std::vector<bool> virtualAngles(const Manipulator& m) {
  std::vector<bool> v;
  for (int i = 0; i < m.virtualDof(); ++i) v.push_back(m.virtualIsAngle(i));
  return v;
}
std::vector<bool> realAngles(const Manipulator& m) {
  std::vector<bool> v;
  for (int i = 0; i < m.realDof(); ++i) v.push_back(m.realIsAngle(i));
  return v;
}

}  // namespace

QByteArray programToJson(const Program& program, const Manipulator& m) {
  QJsonObject root;
  root["format"] = "vgt-program";
  root["version"] = kProgramFormatVersion;
  root["manipulator"] = QString::fromStdString(m.name());
  root["units"] = QJsonObject{{"length", "in"}, {"angle", "deg"}};
  QJsonArray wps;
  for (const auto& w : program.waypoints) {
    QJsonObject o;
    o["name"] = w.name;
    o["phi"] = toArray(w.phi, virtualAngles(m));
    o["real"] = toArray(w.real, realAngles(m));
    const Eigen::Vector3d xyz = w.pose.translation();
    const Eigen::Vector3d rpy = w.pose.linear().eulerAngles(2, 1, 0);  // yaw, pitch, roll
    o["pose"] = QJsonObject{{"xyz", QJsonArray{xyz.x(), xyz.y(), xyz.z()}},
                            {"rpy", QJsonArray{radToDeg(rpy[2]), radToDeg(rpy[1]), radToDeg(rpy[0])}}};
    o["speed"] = w.speed;
    o["dwell"] = w.dwell;
    wps.append(o);
  }
  root["waypoints"] = wps;
  return QJsonDocument(root).toJson(QJsonDocument::Indented);
}

bool programFromJson(const QByteArray& text, const Manipulator& m, Program& out, QString* error) {
  QJsonParseError pe;
  const QJsonDocument doc = QJsonDocument::fromJson(text, &pe);
  if (pe.error != QJsonParseError::NoError) {
    if (error) *error = QString("not JSON: %1 at offset %2").arg(pe.errorString()).arg(pe.offset);
    return false;
  }
  if (!doc.isObject()) {
    if (error) *error = "not a program: the top level is not an object";
    return false;
  }
  const QJsonObject root = doc.object();
  if (root["format"].toString() != "vgt-program") {
    if (error) *error = "format: expected \"vgt-program\"";
    return false;
  }
  if (root["version"].toInt(-1) != kProgramFormatVersion) {
    if (error) *error = QString("version: %1 is not supported (this console reads version %2)")
                            .arg(root["version"].toVariant().toString()).arg(kProgramFormatVersion);
    return false;
  }
  if (root["manipulator"].toString() != QString::fromStdString(m.name())) {
    if (error) *error = QString("manipulator: the program is for \"%1\", the console runs \"%2\"")
                            .arg(root["manipulator"].toString(), QString::fromStdString(m.name()));
    return false;
  }
  if (!root["waypoints"].isArray()) {
    if (error) *error = "waypoints: expected an array";
    return false;
  }
  Program p;
  p.manipulator = root["manipulator"].toString();
  const QJsonArray wps = root["waypoints"].toArray();
  for (int i = 0; i < wps.size(); ++i) {
    const QString where = QString("waypoints/%1").arg(i);
    if (!wps[i].isObject()) {
      if (error) *error = where + ": expected an object";
      return false;
    }
    const QJsonObject o = wps[i].toObject();
    Waypoint w;
    w.name = o["name"].toString();
    if (w.name.isEmpty()) {
      if (error) *error = where + "/name: missing";
      return false;
    }
    if (!fromArray(o["phi"], m.virtualDof(), virtualAngles(m), w.phi, where + "/phi", error)) return false;
    if (!fromArray(o["real"], m.realDof(), realAngles(m), w.real, where + "/real", error)) return false;
    w.speed = o["speed"].toDouble(0.5);
    w.dwell = o["dwell"].toDouble(0.0);
    if (!(w.speed > 0 && w.speed <= 1.0)) {
      if (error) *error = where + "/speed: must be in (0, 1]";
      return false;
    }
    if (!(w.dwell >= 0 && w.dwell < 3600)) {
      if (error) *error = where + "/dwell: must be in [0, 3600) s";
      return false;
    }
    // The stored Phi must still be reachable within the real limits of this manipulator.
    JointVector real;
    if (m.virtualToReal(w.phi, real) != KinematicsStatus::Ok) {
      if (error) *error = where + "/phi: the truss cannot be assembled there";
      return false;
    }
    for (int k = 0; k < m.realDof(); ++k)
      if (real[k] < m.realMin()[k] - 1e-6 || real[k] > m.realMax()[k] + 1e-6) {
        if (error) *error = QString("%1/phi: %2 would be outside its limits").arg(where, QString::fromStdString(m.realNames()[static_cast<std::size_t>(k)]));
        return false;
      }
    w.pose = m.chain(VirtualModel::Exact).forward(w.phi);
    p.waypoints.push_back(std::move(w));
  }
  out = std::move(p);
  return true;
}

bool saveProgram(const QString& path, const Program& program, const Manipulator& m, QString* error) {
  QSaveFile f(path);
  if (!f.open(QIODevice::WriteOnly)) {
    if (error) *error = f.errorString();
    return false;
  }
  const QByteArray text = programToJson(program, m);
  if (f.write(text) != text.size()) {
    if (error) *error = f.errorString();
    f.cancelWriting();
    return false;
  }
  if (!f.commit()) {  // the rename: the old file stays intact until this succeeds
    if (error) *error = f.errorString();
    return false;
  }
  return true;
}

bool loadProgram(const QString& path, const Manipulator& m, Program& out, QString* error) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) {
    if (error) *error = path + ": " + f.errorString();
    return false;
  }
  QString why;
  if (!programFromJson(f.readAll(), m, out, &why)) {
    if (error) *error = path + ": " + why;
    return false;
  }
  return true;
}

}  // namespace vgt::gui
