// The SpaceMouse through the real libspnav (Debian's libspnav 1.0, opened at run time as the
// console opens it) against an emulated spacenavd on a socket of the test's own
// (spacenavd_emulator.hpp; libspnav is pointed at it through $SPNAV_SOCKET). The console's
// side is exactly what it runs: spnav_open, the protocol handshake, a QSocketNotifier on
// spnav_fd(), spnav_poll_event. Expected rates follow from the documented full scale (350
// counts) and shaping (deadband 0.1, linear): rate = (counts / 350 - 0.1) / 0.9.
#include "spacenavd_emulator.hpp"
#include "teleop_fixture.hpp"

#include "vgt/widgets/teleop/spacemouse_device.hpp"

#include <QFileInfo>

using namespace vgt;
using namespace vgt::gui;
using Kind = test::SentCommand::Kind;

namespace {

double expectedRate(int counts) {
  const double d = counts / 350.0;
  return d > 0.1 ? (d - 0.1) / 0.9 : (d < -0.1 ? (d + 0.1) / 0.9 : 0.0);
}

class SpaceMouse : public test::TeleopFixture {
 protected:
  void SetUp() override { showWindow(); }
  void TearDown() override {
    jog.reset();
    device.reset();
    daemon.reset();
    qunsetenv("SPNAV_SOCKET");
  }
  void connectTo(int protocol = 1) {
    daemon = std::make_unique<test::SpacenavdEmulator>(protocol);
    ASSERT_TRUE(daemon->ok());
    qputenv("SPNAV_SOCKET", QByteArray::fromStdString(daemon->path()));
    device = std::make_unique<SpaceMouseDevice>();
    ASSERT_TRUE(device->connected()) << device->read().status.toStdString();
    EXPECT_EQ(daemon->waitHandshake(),
              test::SpacenavdEmulator::kReqTag | test::SpacenavdEmulator::kReqChangeProto | 1);
    EXPECT_EQ(device->protocol(), protocol);
  }
  // Let the socket notifier deliver what the daemon wrote.
  static void deliver() {
    for (int i = 0; i < 5; ++i) QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
  }
  void makeJog(ConsoleCommands* c) {
    TeleopFixture::makeJog(device.get(), c, SpaceMouseDevice::kDefaultEnablingButton);
  }
  void enablingReady() {
    jog->tick();
    ASSERT_TRUE(daemon->button(0, true));
    deliver();
    jog->tick();
    ASSERT_EQ(jog->sample().gate, teleop::GateState::Ready);
  }
  const test::SentCommand* lastJog() const { return fake.last(Kind::JogCartesian); }

  std::unique_ptr<test::SpacenavdEmulator> daemon;
  std::unique_ptr<SpaceMouseDevice> device;
};

TEST_F(SpaceMouse, MotionEventsReachTheConsoleAsShapedUnitRates) {
  connectTo();
  makeJog(&fake);
  enablingReady();
  ASSERT_TRUE(daemon->motion(200, -100, 350, 20, -300, 0));
  deliver();
  jog->tick();
  ASSERT_NE(lastJog(), nullptr) << fake.sequence();
  const Twist expected =
      (Twist() << expectedRate(200), expectedRate(-100), 1.0, 0.0, expectedRate(-300), 0.0)
          .finished();
  EXPECT_LT((lastJog()->twist - expected).cwiseAbs().maxCoeff(), 1e-9)
      << lastJog()->twist.transpose();
  EXPECT_NEAR(jog->sample().raw[0], 200 / 350.0, 1e-12);
}

TEST_F(SpaceMouse, OldProtocolDaemonWorksToo) {
  connectTo(0);
  makeJog(&fake);
  enablingReady();
  ASSERT_TRUE(daemon->motion(0, 0, 0, 0, 0, -350));
  deliver();
  jog->tick();
  ASSERT_NE(lastJog(), nullptr) << fake.sequence();
  EXPECT_NEAR(lastJog()->twist[5], -1.0, 1e-12);
}

TEST_F(SpaceMouse, RotationLockAndReleaseOfTheEnablingButton) {
  connectTo();
  makeJog(&fake);
  TeleopSettings s = jog->settings();
  s.shaping.lock = teleop::Lock::RotationOnly;
  jog->setSettings(s);
  enablingReady();
  ASSERT_TRUE(daemon->motion(300, 0, 0, 0, 250, 0));
  deliver();
  jog->tick();
  ASSERT_NE(lastJog(), nullptr) << fake.sequence();
  EXPECT_LT((lastJog()->twist - (Twist() << 0, 0, 0, 0, expectedRate(250), 0).finished())
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
  ASSERT_TRUE(daemon->button(0, false));
  deliver();
  jog->tick();
  EXPECT_EQ(fake.latest()->kind, Kind::StopMotion) << fake.sequence();
}

TEST_F(SpaceMouse, DeflectedAtEnableDoesNotMoveUntilNeutral) {
  connectTo();
  makeJog(&fake);
  jog->tick();
  ASSERT_TRUE(daemon->motion(0, 300, 0, 0, 0, 0));
  ASSERT_TRUE(daemon->button(0, true));
  deliver();
  for (int k = 0; k < 5; ++k) jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 0) << fake.sequence();
  ASSERT_TRUE(daemon->motion(0, 0, 0, 0, 0, 0));
  deliver();
  jog->tick();
  ASSERT_TRUE(daemon->motion(0, 300, 0, 0, 0, 0));
  deliver();
  jog->tick();
  ASSERT_EQ(fake.count(Kind::JogCartesian), 1);
  EXPECT_NEAR(lastJog()->twist[1], expectedRate(300), 1e-9);
}

TEST_F(SpaceMouse, RatesReachTheRuntimeAndDaemonLossStopsWithinTheDeadmanTimeout) {
  useRuntime();
  connectTo();
  makeJog(rc.get());
  enablingReady();
  ASSERT_TRUE(daemon->motion(0, 0, 350, 0, 0, 0));  // +z, full jog speed
  deliver();
  advance(0.5);
  ASSERT_TRUE(moving());
  const Eigen::Vector3d p0 = p();
  advance(1.0);
  const double expected = rc->options().maxLinear * state().speedOverride;
  EXPECT_NEAR((p() - p0).z(), expected, 0.02 * expected);
  daemon->closeClient();  // spacenavd exits mid-jog
  deliver();
  const double t = secondsUntilStopped(2.0);
  EXPECT_GE(t, 0.0) << "still moving 2 s after spacenavd went away";
  EXPECT_LE(t, deadman() + 0.02);
  EXPECT_FALSE(device->connected());
  EXPECT_NE(jog->sample().status.indexOf("spacenavd went away"), -1)
      << jog->sample().status.toStdString();
}

TEST_F(SpaceMouse, DeviceRemovedMidJogStopsTheRuntime) {
  useRuntime();
  connectTo();
  makeJog(rc.get());
  enablingReady();
  ASSERT_TRUE(daemon->motion(300, 0, 0, 0, 0, 0));
  deliver();
  advance(0.3);
  ASSERT_TRUE(moving());
  ASSERT_TRUE(daemon->deviceRemoved());
  deliver();
  const double t = secondsUntilStopped(2.0);
  EXPECT_GE(t, 0.0);
  EXPECT_LE(t, deadman() + 0.02);
  EXPECT_FALSE(jog->sample().live);
  EXPECT_NE(jog->sample().status.indexOf("removed"), -1);
}

TEST_F(SpaceMouse, NoDaemonSaysSoAndNeverMoves) {
  if (QFileInfo::exists("/var/run/spnav.sock") || QFileInfo::exists("/etc/spnavrc"))
    GTEST_SKIP() << "a spacenavd socket or configuration exists on this machine: libspnav "
                    "would fall back to it";
  QTemporaryDir dir;
  qputenv("SPNAV_SOCKET", dir.filePath("nobody.sock").toUtf8());
  device = std::make_unique<SpaceMouseDevice>();
  EXPECT_FALSE(device->connected());
  const DeviceReading r = device->read();
  EXPECT_FALSE(r.live);
  EXPECT_NE(r.status.indexOf("spacenavd is not running"), -1) << r.status.toStdString();
  makeJog(&fake);
  for (int k = 0; k < 5; ++k) jog->tick();
  EXPECT_TRUE(fake.sent.empty()) << fake.sequence();
}

}  // namespace
