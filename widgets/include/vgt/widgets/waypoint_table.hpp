#pragma once
// The waypoints dock's table: one row per waypoint of a vgt::Program with its name, target
// kind, the pose of {P} in {B}, speed and dwell, as a pendant lists them. Name, speed and
// dwell are edited in place; an edit is checked against the program format's ranges and
// either handed on as a signal or refused with the reason (the row then shows the program's
// value again). The table only shows and parses: the panel owns the program.

#include "vgt/manipulator.hpp"
#include "vgt/runtime/program.hpp"

#include <QString>
#include <QTableWidget>

#include <vector>

namespace vgt::gui {

// Where {P} is at a waypoint: the taught pose, else the forward kinematics of what the file
// gives (a hand-written program may give only Phi or L); identity if neither assembles.
Pose waypointPose(const Manipulator& m, const Waypoint& w);

class WaypointTable : public QTableWidget {
  Q_OBJECT
 public:
  enum Column { Name, Kind, Position, Rotation, Speed, Dwell, ColumnCount };
  explicit WaypointTable(QWidget* parent = nullptr);

  // Show `program`, `poses` index for index (waypointPose of each). Emits nothing.
  void setProgram(const Program& program, const std::vector<Pose>& poses);

 signals:
  void renamed(int row, const QString& name);
  void speedEdited(int row, double fraction);  // within [kMinWaypointSpeed, 1]
  void dwellEdited(int row, double seconds);   // within [0, kMaxDwell]
  // An edit that was not taken, and why ("speed 0 % refused: ...").
  void refused(const QString& why);

 private:
  void edited(QTableWidgetItem* item);
  void put(int row, int column, const QString& text);
  Program shown_;  // what the rows show, to put back a refused edit
  bool filling_ = false;
};

}  // namespace vgt::gui
