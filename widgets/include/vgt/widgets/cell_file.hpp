#pragma once
// Reading a work cell for the console: from a vgt-obstacles file, or the one a manipulator
// description names, with a message for a person when it cannot be used (which file, which
// field, why).

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/manipulator.hpp"

#include <QString>

namespace vgt::gui {

struct CellLoad {
  ObstacleSet cell;
  // The file it came from; "built-in NAME" for a built-in cell; empty: there is none.
  QString source;
  QString error;  // empty when it loaded
  bool ok() const { return error.isEmpty(); }
};

CellLoad loadCellFile(const QString& path);
// The description's own cell (Manipulator::cell); no source and no error if it names none.
CellLoad loadDescriptionCell(const Manipulator& manipulator);

}  // namespace vgt::gui
