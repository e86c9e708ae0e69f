// The console does not link SDL2 or libspnav: it opens them when a device is made
// (widgets/src/teleop/sdl_api.hpp, spnav_api.hpp), so that it still runs, with buttons and
// keys, where they are missing. Here each library is pointed at a file that does not exist,
// as on such a machine; the device must say why it has no input and never report a live
// reading, and the jog it feeds must send nothing. (tests/gui/CMakeLists.txt also checks that
// vgt-console's ELF needs neither library.)
#include "teleop_fixture.hpp"

#include "vgt/widgets/teleop/gamepad_device.hpp"
#include "vgt/widgets/teleop/spacemouse_device.hpp"

using namespace vgt;
using namespace vgt::gui;
using Kind = test::SentCommand::Kind;

namespace {

class MissingLibrary : public test::TeleopFixture {
 protected:
  void TearDown() override {
    jog.reset();
    qunsetenv("VGT_SDL2_LIBRARY");
    qunsetenv("VGT_SPNAV_LIBRARY");
  }
  // A jog on the device, ticked as its timer would: it must send nothing.
  void tickJog(InputDevice& device) {
    makeJog(&device, &fake, 0);
    for (int i = 0; i < 5; ++i) jog->tick();
  }
  test::FakeConsole fake;
};

TEST_F(MissingLibrary, GamepadWithoutSdl2SaysWhyAndIsNeverLive) {
  qputenv("VGT_SDL2_LIBRARY", "/nonexistent/libSDL2-2.0.so.0");
  showWindow();
  GamepadDevice device;
  EXPECT_FALSE(device.started());
  const DeviceReading r = device.read();
  EXPECT_FALSE(r.live);
  EXPECT_TRUE(r.deflection.isZero());
  EXPECT_TRUE(r.status.contains(QStringLiteral("SDL2 not loaded"))) << r.status.toStdString();
  EXPECT_TRUE(r.status.contains(QStringLiteral("/nonexistent/libSDL2-2.0.so.0")))
      << r.status.toStdString();
  tickJog(device);
  EXPECT_EQ(fake.last(Kind::JogCartesian), nullptr);
}

TEST_F(MissingLibrary, SpaceMouseWithoutLibspnavSaysWhyAndIsNeverLive) {
  qputenv("VGT_SPNAV_LIBRARY", "/nonexistent/libspnav.so.0");
  showWindow();
  SpaceMouseDevice device;
  EXPECT_FALSE(device.connected());
  const DeviceReading r = device.read();
  EXPECT_FALSE(r.live);
  EXPECT_TRUE(r.status.contains(QStringLiteral("libspnav not loaded"))) << r.status.toStdString();
  // Reconnection attempts (every kReconnectMs) must not try the missing library.
  QTest::qWait(10);
  EXPECT_FALSE(device.read().live);
  tickJog(device);
  EXPECT_EQ(fake.last(Kind::JogCartesian), nullptr);
}

// The same code path with the real library found: the override is only a path.
TEST_F(MissingLibrary, AnExplicitPathToTheRealLibraryLoadsIt) {
  qputenv("VGT_SDL2_LIBRARY", "libSDL2-2.0.so.0");
  showWindow();
  GamepadDevice device;
  EXPECT_TRUE(device.started()) << device.read().status.toStdString();
}

}  // namespace
