// The cell editor dock, the clearance on the toolbar and the obstacles objective: what the
// views send (against FakeConsole), what reaches the controller (against the real runtime in
// virtual time), and files written and read back.
#include "console_fixture.hpp"
#include "view_fixture.hpp"

#include "start_options.hpp"
#include "vgt/atomic_file.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/clearance.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/widgets/cell_editor_panel.hpp"
#include "vgt/widgets/console_toolbar.hpp"

#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QTableWidget>
#include <QUndoStack>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace vgt::gui::test {

namespace {

namespace fs = std::filesystem;

const char* const kExampleCell = VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json";

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() /
          ("vgt-cell-gui-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(dir, fs::perms::owner_all, ec);
    fs::remove_all(dir, ec);
  }
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Distance of a point to the surface of each kind, by hand: the shapes the test expects.
double sphereGap(const Obstacle& o, const Eigen::Vector3d& p) {
  const auto& s = std::get<SphereObstacle>(o);
  return (p - s.centre).norm() - s.radius;
}

class CellEditorView : public ViewTest {
 protected:
  void SetUp() override {
    ViewTest::SetUp();
    panel = std::make_unique<CellEditorPanel>(&fake);
    connect();
    serve();
  }
  void connect() {
    QObject::connect(hub.get(), &ConsoleHub::stateChanged, panel.get(), &CellEditorPanel::setState);
  }
  const ObstacleSet& sent() const {
    const SentCommand* c = fake.last(SentCommand::Kind::Cell);
    EXPECT_NE(c, nullptr);
    static const ObstacleSet none;
    return c ? c->cell : none;
  }
  QDoubleSpinBox* value(int k) const {
    return panel->findChild<QDoubleSpinBox*>(QString("cellValue%1").arg(k));
  }
  std::unique_ptr<CellEditorPanel> panel;
};

}  // namespace

TEST_F(CellEditorView, AddMoveResizeDeleteAndUndoRedoChangeWhatIsSent) {
  showActive(*panel);
  const Eigen::Vector3d tool = fake.state.toolInBase.translation();
  QTest::mouseClick(panel->findChild<QPushButton*>("cellAddSphere"), Qt::LeftButton);
  ASSERT_EQ(sent().obstacles.size(), 1U);
  const SphereObstacle s0 = std::get<SphereObstacle>(sent().obstacles[0]);  // a copy: more follow
  // Above the tool, clear of the truss.
  EXPECT_NEAR((s0.centre - tool - Eigen::Vector3d(0, 0, 48)).norm(), 0.0, 1e-12);
  EXPECT_EQ(panel->findChild<QTableWidget*>("cellList")->rowCount(), 1);

  // Move: the centre x typed into its field; resize: the radius.
  value(0)->setValue(100.5);
  value(3)->setValue(7.25);
  ASSERT_EQ(sent().obstacles.size(), 1U);
  {
    const Eigen::Vector3d probe(100.5 + 7.25 + 1.0, s0.centre.y(), s0.centre.z());
    EXPECT_NEAR(sphereGap(sent().obstacles[0], probe), 1.0, 1e-12);
  }
  // A box and a capsule; the box turned by its yaw.
  QTest::mouseClick(panel->findChild<QPushButton*>("cellAddBox"), Qt::LeftButton);
  value(5)->setValue(30.0);
  QTest::mouseClick(panel->findChild<QPushButton*>("cellAddCapsule"), Qt::LeftButton);
  ASSERT_EQ(sent().obstacles.size(), 3U);
  const BoxObstacle box = std::get<BoxObstacle>(sent().obstacles[1]);
  EXPECT_NEAR(box.pose.linear()(1, 0), std::sin(30.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR(box.pose.linear()(0, 0), std::cos(30.0 * M_PI / 180.0), 1e-12);
  EXPECT_TRUE(std::holds_alternative<CapsuleObstacle>(sent().obstacles[2]));

  // Delete the box: the capsule moves up, names and shapes together.
  panel->select(1);
  QTest::mouseClick(panel->findChild<QPushButton*>("cellDelete"), Qt::LeftButton);
  ASSERT_EQ(sent().obstacles.size(), 2U);
  EXPECT_EQ(sent().names[1], "capsule 3");
  EXPECT_TRUE(std::holds_alternative<CapsuleObstacle>(sent().obstacles[1]));

  // Undo every step back to the empty cell, each one sent; then redo them all.
  QUndoStack* u = panel->undoStack();
  EXPECT_EQ(u->count(), 7);  // add, x, radius, add box, yaw, add capsule, delete
  panel->undoAction()->trigger();
  ASSERT_EQ(sent().obstacles.size(), 3U);
  EXPECT_TRUE(std::holds_alternative<BoxObstacle>(sent().obstacles[1]));
  while (u->canUndo()) panel->undoAction()->trigger();
  EXPECT_TRUE(sent().obstacles.empty());
  panel->redoAction()->trigger();
  panel->redoAction()->trigger();
  ASSERT_EQ(sent().obstacles.size(), 1U);
  EXPECT_DOUBLE_EQ(std::get<SphereObstacle>(sent().obstacles[0]).centre.x(), 100.5);
  EXPECT_DOUBLE_EQ(std::get<SphereObstacle>(sent().obstacles[0]).radius, 4.0);
  while (u->canRedo()) panel->redoAction()->trigger();
  EXPECT_EQ(sent().obstacles.size(), 2U);
  EXPECT_DOUBLE_EQ(std::get<SphereObstacle>(sent().obstacles[0]).radius, 7.25);
}

TEST_F(CellEditorView, KeyboardUndoAndRedoInTheDock) {
  showActive(*panel);
  panel->addActions({panel->undoAction(), panel->redoAction()});
  panel->add(ShapeKind::Capsule);
  panel->setValue(0, 6, 5.0);
  ASSERT_DOUBLE_EQ(std::get<CapsuleObstacle>(sent().obstacles[0]).radius, 5.0);
  panel->findChild<QTableWidget*>("cellList")->setFocus();
  QTest::keyClick(panel.get(), Qt::Key_Z, Qt::ControlModifier);
  EXPECT_DOUBLE_EQ(std::get<CapsuleObstacle>(sent().obstacles[0]).radius, 3.0);
  QTest::keyClick(panel.get(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  EXPECT_DOUBLE_EQ(std::get<CapsuleObstacle>(sent().obstacles[0]).radius, 5.0);
}

TEST_F(CellEditorView, AdoptsTheCellGivenAtStartAndOpensAndSavesFiles) {
  ConsoleState s = fake.state;
  s.cell = loadObstacleSet(kExampleCell);
  s.cellSource = kExampleCell;
  serve(s);
  ASSERT_EQ(panel->cell().obstacles.size(), 3U);
  EXPECT_EQ(panel->path(), kExampleCell);
  EXPECT_EQ(fake.count(SentCommand::Kind::Cell), 0);  // shown, not sent back

  const TempDir t;
  const QString path = QString::fromStdString((t.dir / "edited.json").string());
  panel->rename(1, "steam pipe");
  panel->setValue(1, 2, 50.0);  // the pipe's a.z
  QString err;
  ASSERT_TRUE(panel->saveTo(path, &err)) << err.toStdString();
  EXPECT_FALSE(panel->isModified());
  EXPECT_EQ(fake.last(SentCommand::Kind::Cell)->text, path.toStdString());
  const ObstacleSet back = loadObstacleSet(path.toStdString());
  ASSERT_EQ(back.names, panel->cell().names);
  EXPECT_EQ(back.names[1], "steam pipe");
  EXPECT_EQ(back.description, s.cell.description);
  const auto& pipe = std::get<CapsuleObstacle>(back.obstacles[1]);
  EXPECT_DOUBLE_EQ(pipe.a.z(), 50.0);
  EXPECT_DOUBLE_EQ(pipe.b.z(), 45.0);

  // A bad file: the reason, an event, and the cell kept.
  std::ofstream(t.dir / "bad.json")
      << R"({"format": "vgt-obstacles", "version": 1, "obstacles": [{"type": "sphere", "centre": [0, 0, 0], "radius": -1}]})";
  const int before = fake.count(SentCommand::Kind::Cell);
  EXPECT_FALSE(panel->open(QString::fromStdString((t.dir / "bad.json").string()), &err));
  EXPECT_TRUE(err.contains("bad.json")) << err.toStdString();
  EXPECT_TRUE(err.contains("/obstacles/0/radius")) << err.toStdString();
  ASSERT_NE(fake.last(SentCommand::Kind::NoteWarning), nullptr);
  EXPECT_NE(fake.last(SentCommand::Kind::NoteWarning)->text.find("/obstacles/0/radius"),
            std::string::npos);
  EXPECT_EQ(fake.count(SentCommand::Kind::Cell), before);
  EXPECT_EQ(panel->cell().obstacles.size(), 3U);

  // Open a good one: sent, undo history starts afresh.
  ASSERT_TRUE(panel->open(kExampleCell, &err));
  EXPECT_EQ(fake.last(SentCommand::Kind::Cell)->text, kExampleCell);
  EXPECT_EQ(std::get<CapsuleObstacle>(sent().obstacles[1]).a.z(), 45.0);
  EXPECT_FALSE(panel->undoStack()->canUndo());
}

TEST_F(CellEditorView, AFailedSaveKeepsTheOldFileAndSaysWhy) {
  const TempDir t;
  const QString path = QString::fromStdString((t.dir / "cell.json").string());
  panel->add(ShapeKind::Sphere);
  QString err;
  ASSERT_TRUE(panel->saveTo(path, &err));
  const std::string before = readAll(t.dir / "cell.json");
  panel->add(ShapeKind::Box);
  // An unwritable directory, by the save's fault hook (chmod does not stop root).
  detail::setSaveFaultHook(
      [](detail::SaveStep step) { return step == detail::SaveStep::Create ? EACCES : 0; });
  const bool saved = panel->saveTo(path, &err);
  detail::setSaveFaultHook(nullptr);
  EXPECT_FALSE(saved);
  EXPECT_TRUE(err.contains(path)) << err.toStdString();
  EXPECT_TRUE(err.contains("Permission denied")) << err.toStdString();
  EXPECT_TRUE(panel->isModified());
  EXPECT_EQ(readAll(t.dir / "cell.json"), before);
  ASSERT_NE(fake.last(SentCommand::Kind::NoteWarning), nullptr);
}

TEST_F(CellEditorView, TheToolbarClearanceIsSentAndShowsTheConsoles) {
  ConsoleToolBar bar(&fake);
  QObject::connect(hub.get(), &ConsoleHub::stateChanged, &bar, &ConsoleToolBar::setState);
  auto* c = bar.findChild<QDoubleSpinBox*>("clearance");
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->value(), kDefaultClearance);
  c->setValue(3.5);
  ASSERT_NE(fake.last(SentCommand::Kind::Clearance), nullptr);
  EXPECT_DOUBLE_EQ(fake.last(SentCommand::Kind::Clearance)->value, 3.5);
  ConsoleState s = fake.state;
  s.clearance = 1.25;  // set elsewhere (--clearance)
  const int sent = fake.count(SentCommand::Kind::Clearance);
  serve(s);
  EXPECT_DOUBLE_EQ(c->value(), 1.25);
  EXPECT_EQ(fake.count(SentCommand::Kind::Clearance), sent);  // shown, not sent back
}

// The console on the real runtime: edits reach the controller's settings.
TEST_F(Console, CellEditsAndTheClearanceReachTheController) {
  CellEditorPanel* panel = window->cellEditor();
  ASSERT_NE(panel, nullptr);
  enableAt100();
  // The settings the controller runs with now (a change replaces them between two cycles).
  const auto settings = [this]() -> const ControllerSettings& {
    return rc->law().controller().settings();
  };
  QString err;
  ASSERT_TRUE(panel->open(kExampleCell, &err)) << err.toStdString();
  run(0.05);
  ASSERT_EQ(settings().obstacles.size(), 3U);
  EXPECT_EQ(state().cellSource, kExampleCell);
  // Move the valve (sphere) to x = 200 and make it 6 in: a point 1 in beyond its surface.
  panel->setValue(0, 0, 200.0);
  panel->setValue(0, 3, 6.0);
  run(0.05);
  const ObstacleSet example = loadObstacleSet(kExampleCell);
  const auto& valve = std::get<SphereObstacle>(example.obstacles[0]);
  EXPECT_NEAR(distanceToObstacle(settings().obstacles[0],
                                 Eigen::Vector3d(207.0, valve.centre.y(), valve.centre.z())),
              1.0, 1e-12);
  panel->remove(2);
  run(0.05);
  EXPECT_EQ(settings().obstacles.size(), 2U);
  panel->undoAction()->trigger();
  run(0.05);
  ASSERT_EQ(settings().obstacles.size(), 3U);
  EXPECT_NEAR(distanceToObstacle(settings().obstacles[2], Eigen::Vector3d(120, 0, -38.0 + 5.0)),
              5.0,
              1e-12);  // the vessel floor is back: its top at z = -38
  while (panel->undoStack()->canUndo()) panel->undoAction()->trigger();
  run(0.05);
  EXPECT_NEAR(distanceToObstacle(settings().obstacles[0], valve.centre + Eigen::Vector3d(5, 0, 0)),
              1.0,
              1e-12);  // the valve as the file has it: radius 4

  auto* clearance = window->findChild<QDoubleSpinBox*>("clearance");
  ASSERT_NE(clearance, nullptr);
  clearance->setValue(3.0);
  run(0.05);
  EXPECT_DOUBLE_EQ(settings().clearance, 3.0);
  EXPECT_DOUBLE_EQ(state().clearance, 3.0);
}

TEST_F(Console, TheEditMenuAndFileMenuCarryTheCellActions) {
  bool undo = false, open = false;
  for (QAction* a : window->menuBar()->actions()) {
    if (!a->menu()) continue;
    for (QAction* b : a->menu()->actions()) {
      undo |= b == window->cellEditor()->undoAction() && a->text().contains("Edit");
      open |= b == window->cellEditor()->openAction() && a->text().contains("File");
    }
  }
  EXPECT_TRUE(undo);
  EXPECT_TRUE(open);
}

// The console with the example cell opened in its editor and its pipe moved down to z = 25 in
// (both ends), into the path of the truss, jogged up along z of {B} at 25 % (3 in/s) through
// the real runtime in virtual time.
class CellJog {
 public:
  explicit CellJog(const char* objective) {
    session.manipulator = sers();
    session.backend = virtualConsole(session.manipulator);
    rc = session.backend.get();
    window = std::make_unique<MainWindow>(session, static_cast<int>(TrussView::Renderer::Painter));
    window->resize(1280, 720);
    window->show();
    CellEditorPanel* editor = window->cellEditor();
    QString err;
    EXPECT_TRUE(editor->open(kExampleCell, &err)) << err.toStdString();
    EXPECT_EQ(editor->cell().names[1], "pipe");
    editor->select(1);
    editor->findChild<QDoubleSpinBox*>("cellValue2")->setValue(25.0);  // a z
    editor->findChild<QDoubleSpinBox*>("cellValue5")->setValue(25.0);  // b z
    cell = editor->cell();
    if (auto* dock = window->findChild<QDockWidget*>("dockCell")) {
      dock->show();  // closed by default
      dock->raise();
    }
    auto* ns = window->findChild<QComboBox*>("nullSpace");
    ns->setCurrentIndex(ns->findText(objective));
    window->findChild<QDoubleSpinBox*>("nullSpaceGain")->setValue(1.0);
    // sns: the objective pushes theta2 onto its lower limit, where the jog carries on with
    // the redundancy left (with stop, it would end there).
    auto* limits = window->findChild<QComboBox*>("limitMode");
    limits->setCurrentIndex(limits->findText("sns"));
    window->findChild<QSpinBox*>("override")->setValue(25);
    window->consoleToolBar()->enableAction()->trigger();
    step(5, false);
    window->trussView()->setPreset(ViewPreset::Side);
  }
  const ConsoleState& state() const { return window->hub()->state(); }
  // `cycles` of 20 ms, jogging or not; the clearance after each, by the core's trussClearance
  // of the measured Phi.
  void step(int cycles, bool jog = true) {
    for (int i = 0; i < cycles; ++i) {
      if (jog) rc->jogCartesian((Twist() << 0, 0, 1, 0, 0, 0).finished());
      rc->advance(0.02);
      window->hub()->pump();
      QCoreApplication::processEvents();
      clearances.push_back(
          trussClearance(*session.manipulator, state().phi, cell.obstacles).distance);
    }
  }
  void shot(const char* name) const {
    window->grab().save(QString(VGT_GUI_ARTIFACTS) + "/" + name);
  }

  ObstacleSet cell;
  Session session;
  RuntimeConsole* rc = nullptr;
  std::unique_ptr<MainWindow> window;
  std::vector<double> clearances;
};

// With the pipe in the way and the obstacles objective on, the same jog keeps the truss
// further from the cell than without it. The two pictures (the user guide's) show both at the
// moment the jog without the objective comes closest.
TEST(CellObjective, TheObstaclesObjectiveKeepsTheTrussFurtherFromTheCell) {
  QSettings().clear();
  constexpr int kCycles = 400;
  CellJog without("none");
  ASSERT_EQ(without.state().mode, Mode::Enabled);
  const ControllerSettings& plain = without.rc->law().controller().settings();
  EXPECT_DOUBLE_EQ(plain.nullspace.obstacles, 0.0);
  ASSERT_EQ(plain.obstacles.size(), 3U);
  EXPECT_DOUBLE_EQ(std::get<CapsuleObstacle>(plain.obstacles[1]).a.z(), 25.0);
  without.step(kCycles);
  const auto closest = std::min_element(without.clearances.begin() + 5, without.clearances.end());
  const int at = static_cast<int>(closest - without.clearances.begin());
  // Replayed to that moment for its picture: virtual time, the same run to the cycle.
  {
    CellJog replay("none");
    replay.step(at - 5 + 1);
    EXPECT_DOUBLE_EQ(replay.clearances.back(), *closest);
    replay.shot("console-cell-jog-without.png");
  }
  CellJog with("obstacles");
  ASSERT_EQ(with.state().mode, Mode::Enabled);
  EXPECT_DOUBLE_EQ(with.rc->law().controller().settings().nullspace.obstacles, 1.0);
  with.step(at - 5 + 1);
  with.shot("console-cell-jog-with.png");
  with.step(kCycles - (at - 5 + 1));
  const double least = *std::min_element(with.clearances.begin() + 5, with.clearances.end());
  std::printf("clearance over the jog: without the objective %.2f in, with it %.2f in\n", *closest,
              least);
  // Without the objective the jog runs a member into the pipe (or, with the hard clearance,
  // stops at it); with it the self-motion keeps the truss clear by more than an inch more.
  EXPECT_LT(*closest, 2.5);
  EXPECT_GT(least, *closest + 1.0) << "without " << *closest << " in, with " << least << " in";
  EXPECT_GT(least, kDefaultClearance);
  // The same jog: {P} went up as far in both (the objective moves only the null space).
  EXPECT_GT(with.state().toolInBase.translation().z(), 14.0);  // from 3.8 in
  EXPECT_NEAR(with.state().toolInBase.translation().z(),
              without.state().toolInBase.translation().z(), 0.05);
  EXPECT_EQ(with.state().mode, Mode::Jogging) << with.state().faultReason;
}

TEST(StartOptions, ObstaclesAndClearance) {
  StartOptions o;
  QString err;
  ASSERT_TRUE(
      parseStartOptions({"vgt-console", "--obstacles", "cell.json", "--clearance", "3.5"}, o, &err))
      << err.toStdString();
  EXPECT_EQ(o.obstacles, "cell.json");
  EXPECT_DOUBLE_EQ(o.clearance, 3.5);
  for (const char* bad : {"-1", "x", "nan", "1000"}) {
    StartOptions b;
    EXPECT_FALSE(parseStartOptions({"vgt-console", "--clearance", bad}, b, &err)) << bad;
    EXPECT_TRUE(err.contains("--clearance")) << err.toStdString();
  }
}

}  // namespace vgt::gui::test

namespace vgt::gui::test {

// A cell at start: from --obstacles, or from the description; a bad one is a message naming
// the file, the field and the reason, and no session.
TEST(CellStartup, TheCellAndTheClearanceReachTheControllerBeforeTheFirstCycle) {
  StartOptions o;
  o.obstacles = kExampleCell;
  o.clearance = 3.25;
  QString err;
  auto s = startSession(o, &err, false);
  ASSERT_TRUE(s) << err.toStdString();
  const ControllerSettings& cs = s->backend->law().controller().settings();
  ASSERT_EQ(cs.obstacles.size(), 3U);
  EXPECT_DOUBLE_EQ(cs.clearance, 3.25);
  ConsoleState st;
  ASSERT_TRUE(s->backend->snapshot(st));
  EXPECT_EQ(st.cellSource, kExampleCell);
  EXPECT_EQ(st.cell.names, loadObstacleSet(kExampleCell).names);
}

TEST(CellStartup, ABadCellIsNamedWithItsFieldAndNoSessionStarts) {
  const TempDir t;
  std::ofstream(t.dir / "bad.json")
      << R"({"format": "vgt-obstacles", "version": 1, "obstacles": [{"type": "cylinder"}]})";
  StartOptions o;
  o.obstacles = QString::fromStdString((t.dir / "bad.json").string());
  QString err;
  EXPECT_FALSE(openSession(o, &err, false));
  EXPECT_TRUE(err.contains(o.obstacles)) << err.toStdString();
  EXPECT_TRUE(err.contains("/obstacles/0/type")) << err.toStdString();
  EXPECT_TRUE(err.contains("cylinder")) << err.toStdString();

  // A description that names a cell that is not there: the cell's file.
  std::string text = builtinConfigText("sers-8dof");
  text.insert(text.rfind('}'), ", \"cell\": \"missing.json\"\n");
  std::ofstream(t.dir / "arm.json") << text;
  StartOptions d;
  d.config = QString::fromStdString((t.dir / "arm.json").string());
  EXPECT_FALSE(openSession(d, &err, false));
  EXPECT_TRUE(err.contains(QString::fromStdString((t.dir / "missing.json").string())))
      << err.toStdString();

  // ...and that names one that is: it is the console's cell.
  fs::copy_file(kExampleCell, t.dir / "missing.json");
  auto s = startSession(d, &err, false);
  ASSERT_TRUE(s) << err.toStdString();
  ConsoleState st;
  ASSERT_TRUE(s->backend->snapshot(st));
  EXPECT_EQ(st.cell.obstacles.size(), 3U);
  EXPECT_EQ(st.cellSource, (t.dir / "missing.json").string());
}

}  // namespace vgt::gui::test
