// The console's default layout on the `offscreen` platform: at 1280x720 the 3D view has the
// largest part of the window, and every joint of the readouts is on screen with its value,
// limits and margin, without a scrollbar; the window opens on most of its screen.
#include "console_fixture.hpp"

#include "vgt/widgets/readouts_panel.hpp"

#include <QDockWidget>
#include <QHeaderView>
#include <QProgressBar>
#include <QScreen>
#include <QScrollBar>
#include <QTableWidget>

#include <cstdlib>

using namespace vgt;
using namespace vgt::gui;

namespace {

class Layout : public test::Console {
 protected:
  void resizeTo(int w, int h) {
    window->resize(w, h);
    for (int i = 0; i < 5; ++i) QCoreApplication::processEvents();
    run(0.2);  // the readouts refresh at 10 Hz
    ASSERT_EQ(window->size(), QSize(w, h));
  }
  QTableWidget* table(const char* name) const {
    return window->readouts()->findChild<QTableWidget*>(name);
  }
  // Every row of `t` is shown whole, every shown column as wide as its text wants, and there
  // is nothing to scroll to.
  static void expectAllRowsVisible(QTableWidget* t) {
    ASSERT_TRUE(t);
    ASSERT_TRUE(t->isVisible());
    EXPECT_FALSE(t->horizontalScrollBar()->isVisible()) << t->objectName().toStdString();
    EXPECT_FALSE(t->verticalScrollBar()->isVisible()) << t->objectName().toStdString();
    EXPECT_EQ(t->horizontalScrollBar()->maximum(), 0) << t->objectName().toStdString();
    EXPECT_EQ(t->verticalScrollBar()->maximum(), 0) << t->objectName().toStdString();
    const QRect viewport = t->viewport()->rect();
    const QRegion seen = t->viewport()->visibleRegion();
    for (int c = 0; c + 1 < t->columnCount(); ++c) {
      if (t->isColumnHidden(c)) continue;
      EXPECT_GE(t->horizontalHeader()->sectionSize(c),
                static_cast<const QAbstractItemView*>(t)->sizeHintForColumn(c))
          << t->objectName().toStdString() << " column " << c << " cuts its text";
    }
    for (int r = 0; r < t->rowCount(); ++r) {
      for (int c = 0; c < t->columnCount(); ++c) {
        if (t->isColumnHidden(c)) continue;
        const QRect cell = t->visualRect(t->model()->index(r, c));
        ASSERT_FALSE(cell.isEmpty()) << r << "," << c;
        EXPECT_TRUE(viewport.contains(cell)) << t->objectName().toStdString() << " row " << r
                                             << " column " << c << " outside the viewport";
        EXPECT_EQ(seen.intersected(cell), QRegion(cell))
            << t->objectName().toStdString() << " row " << r << " column " << c << " hidden";
        if (QWidget* w = t->cellWidget(r, c)) {
          EXPECT_FALSE(w->visibleRegion().isEmpty()) << "the margin bar of row " << r;
          EXPECT_GE(w->width(), 20) << "the margin bar of row " << r;
        }
      }
    }
  }
};

TEST_F(Layout, At1280x720The3DViewHasTheLargestPartOfTheWindow) {
  resizeTo(1280, 720);
  const QSize view = window->trussView()->size();
  EXPECT_GE(view.width(), 800) << view.width() << "x" << view.height();
  EXPECT_GE(view.height(), 500) << view.width() << "x" << view.height();
  const int viewArea = view.width() * view.height();
  for (QDockWidget* d : window->findChildren<QDockWidget*>()) {
    if (d->isHidden() || d->visibleRegion().isEmpty()) continue;  // a tab behind another
    EXPECT_LT(d->width() * d->height(), viewArea) << d->objectName().toStdString();
  }
}

TEST_F(Layout, At1280x720EveryJointIsVisibleWithValueLimitsAndMargin) {
  resizeTo(1280, 720);
  auto* dock = window->findChild<QDockWidget*>("dockReadouts");
  ASSERT_TRUE(dock);
  EXPECT_FALSE(dock->visibleRegion().isEmpty());
  QTableWidget* virt = table("virtualTable");
  QTableWidget* real = table("realTable");
  ASSERT_TRUE(virt && real);
  EXPECT_EQ(virt->rowCount(), m().virtualDof());
  EXPECT_EQ(real->rowCount(), m().realDof());
  expectAllRowsVisible(virt);
  expectAllRowsVisible(real);
  // The columns that matter are shown: value, min, max and margin.
  for (int c : {1, 2, 3, 4}) EXPECT_FALSE(virt->isColumnHidden(c)) << c;
  for (int c : {2, 3, 4, 5}) EXPECT_FALSE(real->isColumnHidden(c)) << c;
  // And hold the state's numbers, not placeholders.
  EXPECT_NEAR(real->item(2, 2)->text().toDouble(), state().realMeasured[2], 6e-4);
  EXPECT_NEAR(virt->item(4, 1)->text().toDouble(), state().phi[4], 6e-4);
  // The readouts below the tables are on screen too.
  for (const char* name : {"poseReadout", "singularity", "clearanceReadout", "loopStats"}) {
    auto* l = window->readouts()->findChild<QWidget*>(name);
    ASSERT_TRUE(l) << name;
    EXPECT_EQ(l->visibleRegion(), QRegion(l->rect())) << name << " cut off";
  }
}

TEST_F(Layout, ANarrowReadoutsDockNeverScrollsSideways) {
  resizeTo(1280, 720);
  auto* dock = window->findChild<QDockWidget*>("dockReadouts");
  ASSERT_TRUE(dock);
  window->resizeDocks({dock}, {60}, Qt::Horizontal);  // as narrow as the operator can drag it
  for (int i = 0; i < 5; ++i) QCoreApplication::processEvents();
  run(0.2);
  EXPECT_LT(dock->width(), 300);
  expectAllRowsVisible(table("virtualTable"));
  expectAllRowsVisible(table("realTable"));
  // Widened, it shows the commanded lengths as well.
  window->resizeDocks({dock}, {520}, Qt::Horizontal);
  for (int i = 0; i < 5; ++i) QCoreApplication::processEvents();
  EXPECT_TRUE(window->readouts()->showsCommanded());
  expectAllRowsVisible(table("realTable"));
  EXPECT_NEAR(table("realTable")->item(2, 1)->text().toDouble(), state().realCommanded[2], 6e-4);
}

TEST(WindowGeometry, TheWindowOpensCentredOnMostOfItsScreen) {
  const QSize minimum(861, 680);
  const struct {
    QRect available;
    QSize expected;
  } cases[] = {
      {{0, 0, 1920, 1040}, {1632, 884}},    // a full-HD desktop with a panel
      {{0, 28, 1920, 1052}, {1632, 894}},   // the panel at the top
      {{1920, 0, 1280, 720}, {1280, 720}},  // a second, small screen: all of it
      {{0, 0, 1366, 768}, {1280, 720}},     // a laptop: 85 %, but no less than 1280x720
      {{0, 0, 3840, 2160}, {2560, 1440}},   // a 4K screen: capped
      {{0, 0, 800, 600}, {861, 680}},       // smaller than the window can be
  };
  for (const auto& c : cases) {
    const QRect g = defaultWindowGeometry(c.available, minimum);
    EXPECT_EQ(g.size(), c.expected) << c.available.width() << "x" << c.available.height();
    if (c.available.width() >= g.width() && c.available.height() >= g.height()) {
      EXPECT_TRUE(c.available.contains(g));
      EXPECT_LE(std::abs(g.center().x() - c.available.center().x()), 1);
      EXPECT_LE(std::abs(g.center().y() - c.available.center().y()), 1);
    } else {  // its title bar stays on the screen
      EXPECT_GE(g.left(), c.available.left());
      EXPECT_GE(g.top(), c.available.top());
    }
  }
}

TEST_F(Layout, TheWindowIsPlacedOnItsOwnScreen) {
  window->placeOnScreen();
  ASSERT_TRUE(window->screen());
  EXPECT_EQ(window->geometry(), defaultWindowGeometry(window->screen()->availableGeometry(),
                                                      window->minimumSizeHint()));
}

TEST_F(Layout, AFaultBringsTheEventsDockToTheFront) {
  resizeTo(1280, 720);
  auto* events = window->findChild<QDockWidget*>("dockEvents");
  auto* jogDock = window->findChild<QDockWidget*>("dockJog");
  ASSERT_TRUE(events && jogDock);
  ASSERT_TRUE(events->visibleRegion().isEmpty());  // a tab behind the jog dock
  rc->estop();
  run(0.1);
  QCoreApplication::processEvents();
  ASSERT_EQ(state().mode, Mode::Fault);
  EXPECT_FALSE(events->visibleRegion().isEmpty());
  // The operator may go back to another tab; the same fault does not pull it forward again.
  jogDock->raise();
  run(0.1);
  QCoreApplication::processEvents();
  EXPECT_TRUE(events->visibleRegion().isEmpty());
}

}  // namespace
