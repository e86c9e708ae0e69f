// The console window over a vgt-runtime in another process (--connect): the same views, the
// control authority bar, and an observer's read-only window with the E-stop live. The runtime
// is the real program, a child process on a DDS domain of this test's own over loopback.
#include "../dds/child_process.hpp"
#include "console_app.hpp"
#include "gui_test_support.hpp"
#include "main_window.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/widgets/console_hub.hpp"
#include "vgt/widgets/console_status.hpp"
#include "vgt/widgets/console_toolbar.hpp"
#include "vgt/widgets/control_authority_bar.hpp"
#include "vgt/widgets/jog_panel.hpp"
#include "vgt/widgets/remote/remote_console.hpp"

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QElapsedTimer>
#include <QSpinBox>
#include <QTest>

#include <filesystem>
#include <functional>

using namespace vgt;
using namespace vgt::gui;

namespace {

class RemoteWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1), 0);
    domain = 1 + getpid() % 200;
    name = "gui_" + std::to_string(getpid());
    log = (std::filesystem::temp_directory_path() / (name + ".log")).string();
    runtime = std::make_unique<vgt::test::ChildProcess>(
        std::vector<std::string>{VGT_RUNTIME, "--name", name, "--domain", std::to_string(domain),
                                 "--no-record", "--realtime-priority", "0"},
        log);
    ASSERT_TRUE(runtime->started());
  }
  void TearDown() override {
    runtime.reset();
    std::filesystem::remove(log);
  }
  StartOptions options() const {
    StartOptions o;
    o.connect = QString::fromStdString(name);
    o.domain = domain;
    o.skipDialog = true;
    return o;
  }
  // Another console of this process, in a different operator's name.
  std::unique_ptr<remote::RemoteConsole> other(const std::string& who) {
    remote::RemoteOptions ro;
    ro.runtime = name;
    ro.domain = static_cast<dds_domainid_t>(domain);
    ro.operatorName = who;
    ro.connectTimeout = 20.0;
    auto c = remote::RemoteConsole::connect(ro);
    EXPECT_TRUE(c) << (c ? "" : c.error());
    return c ? std::move(*c) : nullptr;
  }
  // Runs the event loop (the window's hub polls its console) until `pred`, at most 10 s;
  // `also` runs each pass (another console's heartbeat).
  static bool waitUntil(const std::function<bool()>& pred, const std::function<void()>& also = {}) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < 10000) {
      QTest::qWait(10);
      if (also) also();
      if (pred()) return true;
    }
    return false;
  }

  int domain = 0;
  std::string name, log;
  std::unique_ptr<vgt::test::ChildProcess> runtime;
};

TEST_F(RemoteWindow, AnObserverSeesWhoHoldsControlAndCommandsOnlyTheEStop) {
  auto alice = other("alice");
  ASSERT_TRUE(alice);
  ConsoleState sa;
  alice->takeControl();
  ASSERT_TRUE(waitUntil([&] { return sa.inControl; }, [&] { alice->snapshot(sa); }));
  QString err;
  auto session = startSession(options(), &err);
  ASSERT_TRUE(session) << err.toStdString();
  {
    MainWindow w(*session);
    w.show();
    w.hub()->start();
    const auto heartbeat = [&] { alice->snapshot(sa); };
    ASSERT_TRUE(waitUntil([&] { return w.authorityBar()->text().contains("alice holds control"); },
                          heartbeat))
        << w.authorityBar()->text().toStdString();
    EXPECT_TRUE(w.authorityBar()->isVisible());
    // The bar as an observer sees it: amber, the holder named, Take control offered.
    const QImage bar = w.authorityBar()->grab().toImage();
    EXPECT_GT(gui::test::countColor(bar, QColor("#ffb000"), 30), 500);
    EXPECT_EQ(gui::test::countColor(bar, QColor("#1a7f37"), 30), 0);
    EXPECT_EQ(gui::test::checkGolden(bar, "remote-bar-observer"), "");
    EXPECT_FALSE(w.jogPanel()->isEnabled());
    EXPECT_FALSE(w.consoleToolBar()->findChild<QSpinBox*>("override")->isEnabled());
    EXPECT_TRUE(w.windowTitle().contains(QString::fromStdString(name)));
    // The E-stop is live for the observer, and holds the machine for everyone.
    QAction* estop = w.consoleToolBar()->findChild<QAction*>("estop");
    ASSERT_TRUE(estop);
    EXPECT_TRUE(estop->isEnabled());
    estop->trigger();
    ASSERT_TRUE(
        waitUntil([&] { return w.hub()->state().estopLatched && sa.estopLatched; }, heartbeat));
    EXPECT_EQ(sa.mode, Mode::Fault);
  }
}

TEST_F(RemoteWindow, TakingControlMakesTheViewsCommandTheRuntime) {
  QString err;
  auto session = startSession(options(), &err);
  ASSERT_TRUE(session) << err.toStdString();
  MainWindow w(*session);
  w.show();
  w.hub()->start();
  ASSERT_TRUE(waitUntil([&] { return w.authorityBar()->text().contains("nobody"); }));
  EXPECT_FALSE(w.jogPanel()->isEnabled());
  QAction* take = w.authorityBar()->findChild<QAction*>("takeControl");
  ASSERT_TRUE(take && take->isEnabled());
  take->trigger();
  ASSERT_TRUE(waitUntil([&] { return w.authorityBar()->text() == "Control: this console"; }));
  EXPECT_TRUE(w.jogPanel()->isEnabled());
  EXPECT_FALSE(take->isEnabled());
  const QImage bar = w.authorityBar()->grab().toImage();
  EXPECT_GT(gui::test::countColor(bar, QColor("#1a7f37"), 30), 500);
  EXPECT_EQ(gui::test::countColor(bar, QColor("#ffb000"), 30), 0);
  EXPECT_EQ(gui::test::checkGolden(bar, "remote-bar-holder"), "");
  // The toolbar's Enable reaches the runtime in the other process.
  QAction* enable = w.consoleToolBar()->findChild<QAction*>("enable");
  ASSERT_TRUE(enable && enable->isEnabled());
  enable->trigger();
  ASSERT_TRUE(waitUntil([&] { return w.hub()->state().mode == Mode::Enabled; }));
  // The whole window, for the user guide (update-doc-images.sh), at the guide's size.
  w.resize(1280, 760);
  QTest::qWait(200);
  w.grab().save(gui::test::artifactPath("console-remote"));
  // Releasing gives control up: the views go read-only again.
  w.authorityBar()->findChild<QAction*>("releaseControl")->trigger();
  ASSERT_TRUE(waitUntil([&] { return !w.jogPanel()->isEnabled(); }));
  EXPECT_TRUE(w.authorityBar()->text().contains("nobody"));
}

TEST_F(RemoteWindow, ARuntimeThatGoesSilentShowsLinkLost) {
  QString err;
  auto session = startSession(options(), &err);
  ASSERT_TRUE(session) << err.toStdString();
  MainWindow w(*session);
  w.show();
  w.hub()->start();
  ASSERT_TRUE(waitUntil([&] { return w.hub()->state().connected; }));
  runtime->signal(SIGSTOP);
  ASSERT_TRUE(waitUntil([&] { return w.hub()->state().backendState == "link lost"; }));
  EXPECT_TRUE(w.status()->text().contains("link lost")) << w.status()->text().toStdString();
  EXPECT_FALSE(w.jogPanel()->isEnabled());
  runtime->signal(SIGCONT);
  EXPECT_TRUE(waitUntil([&] { return w.hub()->state().connected; }));
}

}  // namespace
