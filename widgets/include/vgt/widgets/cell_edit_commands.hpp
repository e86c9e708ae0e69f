#pragma once
// The cell editor's undoable edits. Every edit (add, delete, rename, a changed number) is the
// whole cell before and after it: cells are small (at most kMaxObstacles shapes), and an undo
// then restores exactly what the controller had, names and order included.

#include "vgt/controller/obstacle_file.hpp"

#include <QUndoCommand>

#include <functional>

namespace vgt::gui {

class CellEditCommand : public QUndoCommand {
 public:
  // Shows and sends a cell, with the obstacle to select (-1: none).
  using Apply = std::function<void(const ObstacleSet& cell, int selected)>;
  // `mergeKey` >= 0: successive edits with the same key (one field of one obstacle, changed
  // by its spin box step by step) are one undo step.
  CellEditCommand(const QString& text, ObstacleSet before, ObstacleSet after, int selected,
                  Apply apply, int mergeKey = -1);

  void undo() override;
  void redo() override;
  int id() const override { return mergeKey_ < 0 ? -1 : kMergeId; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  static constexpr int kMergeId = 0x43454c4c;
  ObstacleSet before_, after_;
  int selected_;
  Apply apply_;
  int mergeKey_;
};

}  // namespace vgt::gui
