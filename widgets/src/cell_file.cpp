#include "vgt/widgets/cell_file.hpp"

#include <QObject>

#include <exception>
#include <functional>

namespace vgt::gui {

namespace {

CellLoad guarded(const std::function<CellLoad()>& load) {
  CellLoad out;
  try {
    return load();
  } catch (const ConfigError& e) {
    out.error =
        QObject::tr("The cell cannot be used.\n\nFile: %1\nField: %2\nProblem: %3")
            .arg(QString::fromStdString(e.file()),
                 e.path().empty() ? QObject::tr("(whole file)") : QString::fromStdString(e.path()),
                 QString::fromStdString(e.reason()));
  } catch (const std::exception& e) {
    out.error = QObject::tr("The cell cannot be used:\n%1").arg(e.what());
  }
  return out;
}

}  // namespace

CellLoad loadCellFile(const QString& path) {
  return guarded([&] {
    CellLoad c;
    c.cell = loadObstacleSet(path.toStdString());
    c.source = path;
    return c;
  });
}

CellLoad loadDescriptionCell(const Manipulator& m) {
  return guarded([&] {
    CellLoad c;
    if (auto cell = loadManipulatorCell(m)) {
      c.cell = std::move(*cell);
      c.source = QString::fromStdString(m.cellBuiltin ? "built-in " + m.cell : m.cell);
    }
    return c;
  });
}

}  // namespace vgt::gui
