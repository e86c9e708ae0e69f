// Start-up: the command line, bad descriptions, and backends by name, including a CAN bus that
// nobody serves: the connection fails cleanly, with the reason, and the console goes back to
// the start dialog instead of crashing or hanging.
#include "console_app.hpp"
#include "gui_test_support.hpp"
#include "vgt/dds/participant.hpp"

#include <gtest/gtest.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QRadioButton>
#include <QTemporaryDir>
#include <QTimer>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

using namespace vgt;
using namespace vgt::gui;

namespace {

// The console's options for a virtualcan bus of our own that no drive (and no vgt-drive-sim)
// serves: the console hosts the bus itself and nothing answers it.
StartOptions unservedCanBus() {
  StartOptions o;
  o.config = "sers-8dof";
  o.backend = "can";
  o.canPlugin = "virtualcan";
  o.canInterface = QString("tcp://127.0.0.1:%1/can0").arg(test::freePort());
  o.skipDialog = true;
  return o;
}

}  // namespace

TEST(Startup, FlagsSkipTheDialogAndBadInputIsReported) {
  StartOptions o;
  QString err;
  ASSERT_TRUE(
      parseStartOptions({"vgt-console", "--config", "sers-6dof", "--backend", "sim"}, o, &err));
  EXPECT_TRUE(o.skipDialog);
  EXPECT_EQ(o.config, "sers-6dof");
  StartOptions d;
  ASSERT_TRUE(parseStartOptions({"vgt-console"}, d, &err));
  EXPECT_FALSE(d.skipDialog);
  EXPECT_TRUE(d.canPlugin.isEmpty());  // CAN settings come from the description unless given
  EXPECT_FALSE(parseStartOptions({"vgt-console", "--backend", "serial"}, o, &err));
  EXPECT_NE(err.indexOf("--backend"), -1);
  ASSERT_TRUE(parseStartOptions(
      {"vgt-console", "--backend", "can", "--can-plugin", "virtualcan", "--can-interface", "can1"},
      o, &err));
  EXPECT_EQ(o.canPlugin, "virtualcan");
  EXPECT_EQ(o.canInterface, "can1");
  ASSERT_TRUE(parseStartOptions({"vgt-console", "--realtime-priority", "30"}, o, &err));
  EXPECT_EQ(o.realtimePriority, 30);
  {
    StartOptions byDefault;
    ASSERT_TRUE(parseStartOptions({"vgt-console"}, byDefault, &err));
    EXPECT_EQ(byDefault.realtimePriority, 20);  // the loop asks for SCHED_FIFO unless told not to
    ASSERT_TRUE(parseStartOptions({"vgt-console", "--realtime-priority", "0"}, byDefault, &err));
    EXPECT_EQ(byDefault.realtimePriority, 0);
  }
  EXPECT_FALSE(parseStartOptions({"vgt-console", "--realtime-priority", "-1"}, o, &err));
  EXPECT_NE(err.indexOf("--realtime-priority"), -1);
  EXPECT_FALSE(parseStartOptions({"vgt-console", "--realtime-priority", "100"}, o, &err));

  // A bad description: a message naming the file, the field and the reason; no session.
  QTemporaryDir dir;
  const QString bad = dir.filePath("bad.json");
  std::ofstream(bad.toStdString())
      << R"({"format":"vgt-manipulator","version":1,"name":"x","chain":[{"type":"revolute","name":"t","dh":{"alpha":0,"a":0,"d":0},"limits":{"min":10,"max":-10}}]})";
  StartOptions b;
  b.config = bad;
  EXPECT_FALSE(openSession(b, &err, false));
  EXPECT_NE(err.indexOf("bad.json"), -1) << err.toStdString();
  EXPECT_NE(err.indexOf("Field: /chain/0"), -1) << err.toStdString();
  b.config = dir.filePath("does-not-exist.json");
  EXPECT_FALSE(openSession(b, &err, false));
  EXPECT_NE(err.indexOf("does-not-exist.json"), -1) << err.toStdString();

  // The simulated backend, by name through the registry: a connected session on the runtime.
  StartOptions ok;
  auto s = startSession(ok, &err, false);
  ASSERT_TRUE(s) << err.toStdString();
  EXPECT_EQ(s->manipulator->name(), "sers-8dof");
  ConsoleState st;
  ASSERT_TRUE(s->backend->snapshot(st));
  EXPECT_TRUE(st.connected);
  EXPECT_EQ(st.backend, "sim");
  EXPECT_EQ(st.mode, Mode::Disabled);

  // The dialog shows why it came back.
  StartDialog dialog(b);
  dialog.setMessage("The manipulator description cannot be used.");
  EXPECT_EQ(dialog.options().config, b.config);
  EXPECT_EQ(dialog.options().backend, "sim");
  EXPECT_TRUE(dialog.options().canPlugin.isEmpty());  // "from the description"
  EXPECT_EQ(dialog.options().canBitrate, 0);
  // Its CAN choice gives back what it was opened with (the retry after a failed connection).
  StartOptions can = unservedCanBus();
  can.canBitrate = 250000;
  StartDialog again(can);
  EXPECT_EQ(again.options().backend, "can");
  EXPECT_EQ(again.options().canPlugin, "virtualcan");
  EXPECT_EQ(again.options().canInterface, can.canInterface);
  EXPECT_EQ(again.options().canBitrate, 250000);
}

TEST(Startup, ARemoteRuntimeIsChosenByNameOnTheCommandLineOrInTheDialog) {
  StartOptions o;
  QString err;
  ASSERT_TRUE(
      parseStartOptions({"vgt-console", "--connect", "sers_8dof", "--domain", "7"}, o, &err))
      << err.toStdString();
  EXPECT_EQ(o.connect, "sers_8dof");
  EXPECT_EQ(o.domain, 7);
  EXPECT_TRUE(o.skipDialog);
  EXPECT_FALSE(parseStartOptions({"vgt-console", "--domain", "500"}, o, &err));
  EXPECT_NE(err.indexOf("--domain"), -1);
  StartOptions selfTest;
  EXPECT_FALSE(
      parseStartOptions({"vgt-console", "--connect", "x", "--self-test", "a.png"}, selfTest, &err));
  EXPECT_NE(err.indexOf("cannot be combined with --connect"), -1) << err.toStdString();
  // The dialog opened with it offers it back; with the local backends chosen, nothing remote.
  StartDialog remote(o);
  EXPECT_EQ(remote.options().connect, "sers_8dof");
  auto* sim = remote.findChild<QRadioButton*>("startSim");
  ASSERT_TRUE(sim);
  sim->setChecked(true);
  EXPECT_TRUE(remote.options().connect.isEmpty());
  auto* choice = remote.findChild<QRadioButton*>("startRemote");
  auto* name = remote.findChild<QLineEdit*>("startRemoteName");
  ASSERT_TRUE(choice && name);
  choice->setChecked(true);
  name->setText(" cell_b ");
  EXPECT_EQ(remote.options().connect, "cell_b");
  // Nobody of that name on the domain: a clear message, no session.
  ASSERT_EQ(setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1), 0);
  StartOptions nobody;
  nobody.connect = QString("nobody_%1").arg(getpid());
  nobody.domain = 1 + getpid() % 200;
  EXPECT_FALSE(startSession(nobody, &err));
  EXPECT_NE(err.indexOf("cannot be reached"), -1) << err.toStdString();
  EXPECT_NE(err.indexOf(nobody.connect), -1) << err.toStdString();
}

TEST(Startup, TheCanBackendIsCreatedByName) {
  // Registered at start-up; a description without hardware.can gets the default drives
  // (node ids 1..n), and a bad plugin name is an error that names it.
  registerConsoleBackends();
  const std::vector<std::string> names = backendNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "can"), names.end());
  StartOptions o = unservedCanBus();
  o.canPlugin = "no-such-plugin";
  QString err;
  EXPECT_FALSE(startSession(o, &err));
  EXPECT_NE(err.indexOf("no-such-plugin"), -1) << err.toStdString();
}

TEST(Startup, ACanBusNobodyServesFailsCleanlyWithTheReason) {
  const StartOptions o = unservedCanBus();
  QString err;
  QElapsedTimer t;
  t.start();
  auto s = startSession(o, &err);  // the real thing: threaded runtime, the CAN backend
  EXPECT_FALSE(s);
  std::printf("after %lld ms:\n%s\n", static_cast<long long>(t.elapsed()),
              err.toLocal8Bit().constData());
  // Within the backend's own timeouts (an SDO of 100 ms, a few retries), far from the hang
  // guard; the message says which bus and why.
  EXPECT_LT(t.elapsed(), 8000);
  EXPECT_NE(err.indexOf("did not connect"), -1) << err.toStdString();
  EXPECT_NE(err.indexOf("virtualcan"), -1) << err.toStdString();
  EXPECT_NE(err.indexOf(o.canInterface), -1) << err.toStdString();
  EXPECT_NE(err.indexOf("Problem: connect failed"), -1) << err.toStdString();
  EXPECT_NE(err.indexOf("node"), -1) << err.toStdString();  // the drive that did not answer
}

TEST(Startup, AFailedConnectionReturnsToTheStartDialog) {
  // runConsole as the operator meets it: the error box, then the start dialog with the same
  // message; cancelling the dialog ends the program normally.
  StartOptions o = unservedCanBus();
  QString boxText, dialogMessage;
  bool sawDialog = false;
  QTimer watch;
  QObject::connect(&watch, &QTimer::timeout, [&] {
    QWidget* modal = QApplication::activeModalWidget();
    if (auto* box = qobject_cast<QMessageBox*>(modal)) {
      boxText = box->text();
      box->accept();
    } else if (auto* dlg = qobject_cast<StartDialog*>(modal)) {
      sawDialog = true;
      if (auto* l = dlg->findChild<QLabel*>("startMessage")) dialogMessage = l->text();
      dlg->reject();
    }
  });
  watch.start(50);
  QTimer::singleShot(30000, [] {  // a hang fails the test instead of blocking ctest
    if (QWidget* w = QApplication::activeModalWidget()) w->close();
  });
  EXPECT_EQ(runConsole(o), 0);
  std::printf("%s\n", boxText.toLocal8Bit().constData());
  EXPECT_NE(boxText.indexOf("did not connect"), -1) << boxText.toStdString();
  EXPECT_TRUE(sawDialog);
  EXPECT_EQ(dialogMessage, boxText);
}
