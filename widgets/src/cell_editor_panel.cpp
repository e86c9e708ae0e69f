#include "vgt/widgets/cell_editor_panel.hpp"

#include "vgt/widgets/cell_edit_commands.hpp"
#include "vgt/widgets/cell_file.hpp"

#include <QAction>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QStyle>
#include <QTableWidget>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>

namespace vgt::gui {

namespace {

// A new shape appears this far above the tool {P}: in sight, but not on the truss, where the
// hard clearance would stop the next motion at once.
const Eigen::Vector3d kNewShapeOffset(0.0, 0.0, 48.0);

QString builtinPrefix() {
  return QStringLiteral("built-in ");
}

QToolButton* toolButton(QAction* a, QWidget* parent) {
  auto* b = new QToolButton(parent);
  b->setDefaultAction(a);
  return b;
}

}  // namespace

CellEditorPanel::CellEditorPanel(ConsoleCommands* commands, QWidget* parent)
    : QWidget(parent), commands_(commands), undo_(new QUndoStack(this)) {
  setObjectName("cellEditor");
  undoAction_ = undo_->createUndoAction(this, tr("Undo cell edit"));
  undoAction_->setObjectName("cellUndo");
  undoAction_->setShortcut(QKeySequence::Undo);
  redoAction_ = undo_->createRedoAction(this, tr("Redo cell edit"));
  redoAction_->setObjectName("cellRedo");
  redoAction_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
  openAction_ = new QAction(tr("Open cell…"), this);
  openAction_->setObjectName("cellOpen");
  saveAction_ = new QAction(tr("Save cell"), this);
  saveAction_->setObjectName("cellSave");
  saveAsAction_ = new QAction(tr("Save cell as…"), this);
  saveAsAction_->setObjectName("cellSaveAs");
  connect(openAction_, &QAction::triggered, this, [this] { openWithDialog(); });
  connect(saveAction_, &QAction::triggered, this, [this] { saveWithDialog(false); });
  connect(saveAsAction_, &QAction::triggered, this, [this] { saveWithDialog(true); });
  connect(undo_, &QUndoStack::cleanChanged, this, [this] { refresh(); });

  auto* top = new QVBoxLayout(this);
  auto* files = new QHBoxLayout;
  for (QAction* a : {openAction_, saveAction_, saveAsAction_})
    files->addWidget(toolButton(a, this));
  // Undo and redo name the edit ("Undo cell edit Change radius (in) of valve"): as icons with
  // that text as their tooltip, so that the dock keeps its width.
  undoAction_->setIcon(style()->standardIcon(QStyle::SP_ArrowBack));
  redoAction_->setIcon(style()->standardIcon(QStyle::SP_ArrowForward));
  for (QAction* a : {undoAction_, redoAction_}) {
    QToolButton* b = toolButton(a, this);
    b->setToolButtonStyle(Qt::ToolButtonIconOnly);
    files->addWidget(b);
  }
  files->addStretch();
  top->addLayout(files);
  source_ = new QLabel(this);
  source_->setObjectName("cellSource");
  source_->setWordWrap(true);
  top->addWidget(source_);

  list_ = new QTableWidget(0, 2, this);
  list_->setObjectName("cellList");
  list_->setHorizontalHeaderLabels({tr("Name"), tr("Type")});
  list_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  list_->verticalHeader()->setVisible(false);
  list_->setSelectionBehavior(QAbstractItemView::SelectRows);
  list_->setSelectionMode(QAbstractItemView::SingleSelection);
  list_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  connect(list_, &QTableWidget::currentCellChanged, this, [this](int row) { select(row); });
  top->addWidget(list_, 1);

  auto* edits = new QHBoxLayout;
  const char* names[3] = {"cellAddSphere", "cellAddBox", "cellAddCapsule"};
  for (int k = 0; k < 3; ++k) {
    const auto kind = static_cast<ShapeKind>(k);
    addButtons_[static_cast<std::size_t>(k)] =
        new QPushButton(tr("+ %1").arg(shapeName(kind)), this);
    addButtons_[static_cast<std::size_t>(k)]->setObjectName(names[k]);
    connect(addButtons_[static_cast<std::size_t>(k)], &QPushButton::clicked, this,
            [this, kind] { add(kind); });
    edits->addWidget(addButtons_[static_cast<std::size_t>(k)]);
  }
  delete_ = new QPushButton(tr("Delete"), this);
  delete_->setObjectName("cellDelete");
  connect(delete_, &QPushButton::clicked, this, [this] { remove(selected_); });
  edits->addWidget(delete_);
  top->addLayout(edits);

  auto* form = new QFormLayout;
  name_ = new QLineEdit(this);
  name_->setObjectName("cellName");
  connect(name_, &QLineEdit::editingFinished, this, [this] { rename(selected_, name_->text()); });
  form->addRow(tr("Name"), name_);
  for (std::size_t k = 0; k < values_.size(); ++k) {
    labels_[k] = new QLabel(this);
    values_[k] = new QDoubleSpinBox(this);
    values_[k]->setObjectName(QString("cellValue%1").arg(k));
    values_[k]->setDecimals(3);
    values_[k]->setSingleStep(1.0);
    // One edit per value the operator settles on, not one per keystroke.
    values_[k]->setKeyboardTracking(false);
    connect(values_[k], &QDoubleSpinBox::valueChanged, this,
            [this, k](double v) { setValue(selected_, static_cast<int>(k), v); });
    form->addRow(labels_[k], values_[k]);
  }
  top->addLayout(form);
  refresh();
}

// The undo stack is a child: QWidget deletes it after this class is gone, and its clear() would
// still signal cleanChanged into refresh().
CellEditorPanel::~CellEditorPanel() {
  undo_->disconnect(this);
}

bool CellEditorPanel::isModified() const {
  return !undo_->isClean();
}

void CellEditorPanel::apply(const ObstacleSet& cell, int selected) {
  cell_ = cell;
  selected_ = selected;
  commands_->setCell(cell_, path_.toStdString());
  refresh();
}

void CellEditorPanel::push(const QString& text, ObstacleSet after, int selected, int mergeKey) {
  adopted_ = true;
  undo_->push(new CellEditCommand(
      text, cell_, std::move(after), selected, [this](const ObstacleSet& c, int s) { apply(c, s); },
      mergeKey));
}

void CellEditorPanel::add(ShapeKind kind) {
  if (cell_.obstacles.size() >= kMaxObstacles) return;
  ObstacleSet after = cell_;
  after.names.resize(after.obstacles.size());
  after.obstacles.push_back(defaultShape(kind, tool_ + kNewShapeOffset));
  after.names.push_back(std::string(shapeName(kind)) + " " +
                        std::to_string(after.obstacles.size()));
  const int index = static_cast<int>(after.obstacles.size()) - 1;
  push(tr("Add %1").arg(shapeName(kind)), std::move(after), index);
}

void CellEditorPanel::remove(int index) {
  if (index < 0 || index >= static_cast<int>(cell_.obstacles.size())) return;
  ObstacleSet after = cell_;
  const auto i = static_cast<std::size_t>(index);
  const QString name = QString::fromStdString(after.names[i]);
  after.obstacles.erase(after.obstacles.begin() + index);
  after.names.erase(after.names.begin() + index);
  push(tr("Delete %1").arg(name), std::move(after), index);
}

void CellEditorPanel::select(int index) {
  if (index == selected_ || index >= static_cast<int>(cell_.obstacles.size())) return;
  selected_ = index;
  refresh();
}

void CellEditorPanel::setValue(int index, int field, double value) {
  if (index < 0 || index >= static_cast<int>(cell_.obstacles.size())) return;
  const auto i = static_cast<std::size_t>(index);
  const ShapeKind kind = shapeKind(cell_.obstacles[i]);
  if (field < 0 || field >= shapeValueCount(kind)) return;
  const ShapeField& f = shapeField(kind, field);
  ShapeValues v = shapeValues(cell_.obstacles[i]);
  if (!(value >= f.min && value <= f.max) || v[static_cast<std::size_t>(field)] == value) return;
  v[static_cast<std::size_t>(field)] = value;
  ObstacleSet after = cell_;
  after.obstacles[i] = shapeFromValues(kind, v);
  push(tr("Change %1 of %2").arg(f.label, QString::fromStdString(cell_.names[i])), std::move(after),
       index, index * kMaxShapeValues + field);
}

void CellEditorPanel::rename(int index, const QString& name) {
  if (index < 0 || index >= static_cast<int>(cell_.obstacles.size())) return;
  const auto i = static_cast<std::size_t>(index);
  const std::string n = name.trimmed().toStdString();
  if (n.empty() || n == cell_.names[i]) return;
  ObstacleSet after = cell_;
  after.names[i] = n;
  push(tr("Rename %1").arg(QString::fromStdString(cell_.names[i])), std::move(after), index);
}

bool CellEditorPanel::open(const QString& path, QString* error) {
  const CellLoad c = loadCellFile(path);
  if (!c.ok()) {
    commands_->noteWarning("cell not opened: " + c.error.simplified().toStdString());
    if (error) *error = c.error;
    return false;
  }
  adopted_ = true;
  undo_->clear();
  path_ = path;
  apply(c.cell, c.cell.obstacles.empty() ? -1 : 0);
  return true;
}

bool CellEditorPanel::saveTo(const QString& path, QString* error) {
  const Result<> r = saveObstacleSet(path.toStdString(), cell_);
  if (!r) {
    commands_->noteWarning("cell not saved: " + r.error());
    if (error)
      *error = tr("The cell was not saved; the file keeps what it had.\n\n%1")
                   .arg(QString::fromStdString(r.error()));
    return false;
  }
  adopted_ = true;
  path_ = path;
  commands_->setCell(cell_, path_.toStdString());
  undo_->setClean();
  refresh();
  return true;
}

void CellEditorPanel::openWithDialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open cell"), QFileInfo(path_).path(),
                                                    tr("Cells (*.json)"));
  QString err;
  if (!path.isEmpty() && !open(path, &err))
    QMessageBox::critical(this, tr("Open cell failed"), err);
}

bool CellEditorPanel::saveWithDialog(bool askForPath) {
  QString path = path_;
  if (askForPath || path.isEmpty() || path.startsWith(builtinPrefix()))
    path = QFileDialog::getSaveFileName(this, tr("Save cell"), {}, tr("Cells (*.json)"));
  if (path.isEmpty()) return false;
  QString err;
  if (saveTo(path, &err)) return true;
  QMessageBox::critical(this, tr("Save cell failed"), err);
  return false;
}

void CellEditorPanel::setState(const ConsoleState& s) {
  if (isEnabled() != s.inControl) setEnabled(s.inControl);  // observers set no cell
  tool_ = s.toolInBase.translation();
  if (adopted_) return;
  const QString source = QString::fromStdString(s.cellSource);
  if (source == path_ && s.cell.obstacles.size() == cell_.obstacles.size()) return;
  cell_ = s.cell;
  path_ = source;
  selected_ = cell_.obstacles.empty() ? -1 : 0;
  refresh();
}

void CellEditorPanel::refresh() {
  const int n = static_cast<int>(cell_.obstacles.size());
  cell_.names.resize(cell_.obstacles.size());
  // The file's name fits the narrow dock; where it is, in the tooltip.
  source_->setText(path_.isEmpty() ? tr("Cell: not saved")
                                   : tr("Cell: %1").arg(QFileInfo(path_).fileName()) +
                                         (isModified() ? " *" : ""));
  source_->setToolTip(path_);
  {
    const QSignalBlocker block(list_);
    list_->setRowCount(n);
    for (int r = 0; r < n; ++r) {
      const auto i = static_cast<std::size_t>(r);
      list_->setItem(r, 0, new QTableWidgetItem(QString::fromStdString(cell_.names[i])));
      list_->setItem(r, 1, new QTableWidgetItem(shapeName(shapeKind(cell_.obstacles[i]))));
    }
    if (selected_ >= 0 && selected_ < n)
      list_->setCurrentCell(selected_, 0);
    else
      list_->clearSelection();
  }
  const bool has = selected_ >= 0 && selected_ < n;
  delete_->setEnabled(has);
  name_->setEnabled(has);
  for (QPushButton* b : addButtons_) b->setEnabled(cell_.obstacles.size() < kMaxObstacles);
  const auto i = static_cast<std::size_t>(std::max(selected_, 0));
  name_->setText(has ? QString::fromStdString(cell_.names[i]) : QString());
  const ShapeKind kind = has ? shapeKind(cell_.obstacles[i]) : ShapeKind::Sphere;
  const int count = has ? shapeValueCount(kind) : 0;
  const ShapeValues v = has ? shapeValues(cell_.obstacles[i]) : ShapeValues{};
  for (int k = 0; k < kMaxShapeValues; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const bool shown = k < count;
    labels_[kk]->setVisible(shown);
    values_[kk]->setVisible(shown);
    if (!shown) continue;
    const ShapeField& f = shapeField(kind, k);
    const QSignalBlocker block(values_[kk]);
    labels_[kk]->setText(tr(f.label));
    values_[kk]->setRange(f.min, f.max);
    values_[kk]->setValue(v[kk]);
  }
}

}  // namespace vgt::gui
