#pragma once
// The cell editor dock: the work cell's obstacles in a list (name, type), added, deleted and
// edited through numeric fields in {B} (inches, degrees), with undo and redo, saved in the
// vgt-obstacles format. Every edit goes to the controller at once (ConsoleCommands::setCell),
// which uses it from its next cycle.

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/widgets/cell_shapes.hpp"
#include "vgt/widgets/console_model.hpp"

#include <QWidget>

#include <array>

class QAction;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QTableWidget;
class QUndoStack;

namespace vgt::gui {

class CellEditorPanel : public QWidget {
  Q_OBJECT
 public:
  explicit CellEditorPanel(ConsoleCommands* commands, QWidget* parent = nullptr);
  ~CellEditorPanel() override;

  const ObstacleSet& cell() const { return cell_; }
  const QString& path() const { return path_; }  // where Save writes; empty: ask
  int selected() const { return selected_; }
  QUndoStack* undoStack() const { return undo_; }
  // For the main window's menus: Undo (Ctrl+Z), Redo (Ctrl+Shift+Z), Open cell…, Save cell,
  // Save cell as….
  QAction* undoAction() const { return undoAction_; }
  QAction* redoAction() const { return redoAction_; }
  QAction* openAction() const { return openAction_; }
  QAction* saveAction() const { return saveAction_; }
  QAction* saveAsAction() const { return saveAsAction_; }

  // The edits, each one undo step, each sent to the controller.
  void add(ShapeKind kind);
  void remove(int index);
  void select(int index);
  void setValue(int index, int field, double value);  // field: see shapeField()
  void rename(int index, const QString& name);

  // Without dialogs: false and why (also logged as a warning event); the cell is kept.
  bool open(const QString& path, QString* error);
  bool saveTo(const QString& path, QString* error);
  bool isModified() const;

 public slots:
  // Adopts the cell the console runs with until the operator edits it here (a cell given
  // at start, by --obstacles or by the description).
  void setState(const vgt::gui::ConsoleState& state);

 private:
  void apply(const ObstacleSet& cell, int selected);
  void push(const QString& text, ObstacleSet after, int selected, int mergeKey = -1);
  void refresh();
  void openWithDialog();
  bool saveWithDialog(bool askForPath);

  ConsoleCommands* commands_;
  ObstacleSet cell_;
  QString path_;
  int selected_ = -1;
  bool adopted_ = false;  // an edit or a file of our own: the console's cell is ours
  Eigen::Vector3d tool_ = Eigen::Vector3d::Zero();
  QUndoStack* undo_;
  QAction *undoAction_, *redoAction_, *openAction_, *saveAction_, *saveAsAction_;
  QTableWidget* list_;
  QLineEdit* name_;
  QLabel* source_;
  std::array<QLabel*, kMaxShapeValues> labels_{};
  std::array<QDoubleSpinBox*, kMaxShapeValues> values_{};
  QPushButton* delete_;
  std::array<QPushButton*, 3> addButtons_{};
};

}  // namespace vgt::gui
