#include "vgt/widgets/cell_edit_commands.hpp"

#include <utility>

namespace vgt::gui {

CellEditCommand::CellEditCommand(const QString& text, ObstacleSet before, ObstacleSet after,
                                 int selected, Apply apply, int mergeKey)
    : QUndoCommand(text),
      before_(std::move(before)),
      after_(std::move(after)),
      selected_(selected),
      apply_(std::move(apply)),
      mergeKey_(mergeKey) {}

void CellEditCommand::undo() {
  const int n = static_cast<int>(before_.obstacles.size());
  apply_(before_, selected_ < n ? selected_ : n - 1);
}

void CellEditCommand::redo() {
  const int n = static_cast<int>(after_.obstacles.size());
  apply_(after_, selected_ < n ? selected_ : n - 1);
}

bool CellEditCommand::mergeWith(const QUndoCommand* other) {
  const auto* o = dynamic_cast<const CellEditCommand*>(other);
  if (o == nullptr || o->mergeKey_ != mergeKey_ || mergeKey_ < 0) return false;
  after_ = o->after_;
  return true;
}

}  // namespace vgt::gui
