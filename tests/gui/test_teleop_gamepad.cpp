// The gamepad through SDL2's GameController API, with no hardware: SDL's virtual joystick
// (SDL_JoystickAttachVirtual) stands in for the pad, so the device code under test is the
// one the console runs (open, map, read, notice a detach). Expected rates are worked out from
// the documented mapping and shaping (deadband 0.1, linear): a stick at 0.55 of its travel
// is half-way through the band past the deadband, so half the jog speed.
#include "teleop_fixture.hpp"

#include "vgt/widgets/teleop/gamepad_device.hpp"

#include <SDL.h>

#include <QKeyEvent>

#include <cmath>

using namespace vgt;
using namespace vgt::gui;
using Kind = test::SentCommand::Kind;

namespace {

class Gamepad : public test::TeleopFixture {
 protected:
  void SetUp() override {
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    ASSERT_EQ(SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER), 0) << SDL_GetError();
    device = std::make_unique<GamepadDevice>();
    ASSERT_TRUE(device->started());
    showWindow();
  }
  void TearDown() override {
    jog.reset();
    if (pad) SDL_JoystickClose(pad);
    if (index >= 0) SDL_JoystickDetachVirtual(index);
    device.reset();
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  }
  void attach() {
    index = SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                      SDL_CONTROLLER_BUTTON_MAX, 0);
    ASSERT_GE(index, 0) << SDL_GetError();
    pad = SDL_JoystickOpen(index);
    ASSERT_NE(pad, nullptr) << SDL_GetError();
  }
  void detach() {
    SDL_JoystickClose(pad);
    pad = nullptr;
    ASSERT_EQ(SDL_JoystickDetachVirtual(index), 0) << SDL_GetError();
    index = -1;
  }
  // A fraction of the axis' travel; SDL's sticks run -32768..32767, y growing downwards.
  void setAxis(SDL_GameControllerAxis a, double fraction) {
    ASSERT_EQ(
        SDL_JoystickSetVirtualAxis(pad, a, static_cast<Sint16>(std::lround(fraction * 32767))), 0);
  }
  // A trigger's virtual axis spans the whole range, released at -32768; the GameController
  // API reports it as 0..32767, the way it reports a real pad's trigger.
  void setTrigger(SDL_GameControllerAxis a, double fraction) {
    ASSERT_EQ(SDL_JoystickSetVirtualAxis(
                  pad, a, static_cast<Sint16>(std::lround(fraction * 65535.0 - 32768.0))),
              0);
  }
  void setButton(SDL_GameControllerButton b, bool down) {
    ASSERT_EQ(SDL_JoystickSetVirtualButton(pad, b, down ? 1 : 0), 0);
  }
  void holdEnabling(bool down) { setButton(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, down); }
  void makeJog(ConsoleCommands* c) {
    TeleopFixture::makeJog(device.get(), c, GamepadDevice::kDefaultEnablingButton);
  }
  const test::SentCommand* lastJog() const { return fake.last(Kind::JogCartesian); }

  std::unique_ptr<GamepadDevice> device;
  int index = -1;
  SDL_Joystick* pad = nullptr;
};

TEST_F(Gamepad, DocumentedMappingReachesTheConsoleAsShapedUnitRates) {
  attach();
  makeJog(&fake);
  jog->tick();  // opens the pad, at rest
  holdEnabling(true);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.55);           // +x, half rate
  setAxis(SDL_CONTROLLER_AXIS_LEFTY, -0.55);          // stick up: +y, half rate
  setTrigger(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, 1.0);  // +z, full rate
  setAxis(SDL_CONTROLLER_AXIS_RIGHTY, 0.55);          // stick down: -rx
  setAxis(SDL_CONTROLLER_AXIS_RIGHTX, 0.05);          // inside the deadband: nothing
  setButton(SDL_CONTROLLER_BUTTON_DPAD_LEFT, true);   // -rz, full rate
  jog->tick();
  ASSERT_NE(lastJog(), nullptr) << fake.sequence();
  const Twist expected = (Twist() << 0.5, 0.5, 1.0, -0.5, 0.0, -1.0).finished();
  EXPECT_LT((lastJog()->twist - expected).cwiseAbs().maxCoeff(), 1e-4)
      << lastJog()->twist.transpose();
  EXPECT_TRUE(
      jog->sample().raw.isApprox((Twist() << 0.55, 0.55, 1.0, -0.55, 0.05, -1.0).finished(), 1e-4));
  // Each tick re-sends (the deadman refresh).
  const int before = fake.count(Kind::JogCartesian);
  jog->tick();
  jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), before + 2);
}

TEST_F(Gamepad, LocksAndCubicShapingApplyToThePad) {
  attach();
  makeJog(&fake);
  TeleopSettings s = jog->settings();
  s.shaping.lock = teleop::Lock::DominantAxis;
  s.shaping.sensitivity = teleop::Sensitivity::Cubic;
  jog->setSettings(s);
  jog->tick();
  holdEnabling(true);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.55);    // half, cubed: 1/8
  setAxis(SDL_CONTROLLER_AXIS_RIGHTX, 0.775);  // three quarters, cubed: 27/64, dominant
  jog->tick();
  ASSERT_NE(lastJog(), nullptr);
  const Twist expected = (Twist() << 0, 0, 0, 0, 27.0 / 64.0, 0).finished();
  EXPECT_LT((lastJog()->twist - expected).cwiseAbs().maxCoeff(), 1e-4)
      << lastJog()->twist.transpose();
  s.shaping.lock = teleop::Lock::TranslationOnly;
  jog->setSettings(s);  // new settings: back to neutral first
  jog->tick();
  EXPECT_EQ(jog->sample().gate, teleop::GateState::AwaitNeutral);
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.0);
  setAxis(SDL_CONTROLLER_AXIS_RIGHTX, 0.0);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.55);
  setAxis(SDL_CONTROLLER_AXIS_RIGHTX, 0.775);
  jog->tick();
  EXPECT_LT((lastJog()->twist - (Twist() << 0.125, 0, 0, 0, 0, 0).finished()).cwiseAbs().maxCoeff(),
            1e-4)
      << lastJog()->twist.transpose();
}

TEST_F(Gamepad, NoMotionWithoutTheEnablingButtonAndReleaseStops) {
  attach();
  makeJog(&fake);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  for (int k = 0; k < 5; ++k) jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 0);
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.0);
  holdEnabling(true);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 1);
  holdEnabling(false);
  jog->tick();
  EXPECT_EQ(fake.latest()->kind, Kind::StopMotion) << fake.sequence();
  jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 1);
}

TEST_F(Gamepad, DeflectedAtEnableDoesNotMoveUntilNeutral) {
  attach();
  makeJog(&fake);
  setAxis(SDL_CONTROLLER_AXIS_LEFTY, -0.9);
  jog->tick();
  holdEnabling(true);
  for (int k = 0; k < 10; ++k) jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 0) << fake.sequence();
  EXPECT_EQ(jog->sample().gate, teleop::GateState::AwaitNeutral);
  setAxis(SDL_CONTROLLER_AXIS_LEFTY, 0.0);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTY, -0.9);
  jog->tick();
  ASSERT_EQ(fake.count(Kind::JogCartesian), 1);
  EXPECT_GT(lastJog()->twist[1], 0.8);
}

// The jog's own rule, without the runtime's refusal of a jog held through a fault: after
// the console's mode stops and starts sending commands, the held stick sends nothing until
// it has been back at neutral.
TEST_F(Gamepad, ModeChangesWhileDeflectedWaitForNeutral) {
  attach();
  makeJog(&fake);
  fake.state.mode = Mode::Enabled;
  jog->setState(fake.state);
  jog->tick();
  holdEnabling(true);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  jog->tick();
  ASSERT_EQ(fake.count(Kind::JogCartesian), 1);
  fake.state.mode = Mode::Fault;  // an E-stop
  jog->setState(fake.state);
  EXPECT_EQ(fake.latest()->kind, Kind::StopMotion) << fake.sequence();
  jog->tick();
  fake.state.mode = Mode::Enabled;  // reset and enabled, stick and button still held
  jog->setState(fake.state);
  for (int k = 0; k < 5; ++k) jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 1) << fake.sequence();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.0);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 2);
}

TEST_F(Gamepad, SpaceAsTheEnablingControl) {
  attach();
  makeJog(&fake);
  TeleopSettings s = jog->settings();
  s.enabling = EnablingControl::SpaceKey;
  jog->setSettings(s);
  jog->tick();
  holdEnabling(true);  // the shoulder button no longer enables
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  for (int k = 0; k < 3; ++k) jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 0) << fake.sequence();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.0);
  QTest::keyPress(window.get(), Qt::Key_Space);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 1) << fake.sequence();
  QTest::keyRelease(window.get(), Qt::Key_Space);
  jog->tick();
  EXPECT_EQ(fake.latest()->kind, Kind::StopMotion) << fake.sequence();
  // An auto-repeat alone is not a press.
  QKeyEvent repeat(QEvent::KeyPress, Qt::Key_Space, Qt::NoModifier, " ", true);
  QApplication::sendEvent(window.get(), &repeat);
  jog->tick();
  EXPECT_EQ(fake.count(Kind::JogCartesian), 1) << fake.sequence();
}

TEST_F(Gamepad, FocusLossEndsTheJog) {
  attach();
  makeJog(&fake);
  jog->tick();
  holdEnabling(true);
  jog->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  jog->tick();
  ASSERT_EQ(fake.count(Kind::JogCartesian), 1);
  QWidget other;
  other.show();
  other.activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(&other));
  jog->tick();
  ASSERT_EQ(fake.latest()->kind, Kind::HoldLost) << fake.sequence();
  EXPECT_NE(fake.latest()->text.find("window lost focus"), std::string::npos);
}

TEST_F(Gamepad, RatesReachTheRuntimeProportionalToDeflection) {
  useRuntime();
  attach();
  makeJog(rc.get());
  advance(0.04);
  holdEnabling(true);
  advance(0.04);
  setTrigger(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, 0.55);  // +z at half the jog speed
  advance(0.5);                                        // past any ramp
  ASSERT_TRUE(moving());
  const Eigen::Vector3d p0 = p();
  advance(1.0);
  const Eigen::Vector3d v = p() - p0;  // in/s, over one second
  const double expected = 0.5 * rc->options().maxLinear * state().speedOverride;
  EXPECT_NEAR(v.z(), expected, 0.02 * expected) << v.transpose();
  EXPECT_LT(v.head<2>().norm(), 0.02 * expected) << v.transpose();
  holdEnabling(false);
  const double t = secondsUntilStopped(1.0);
  EXPECT_GE(t, 0.0);
  EXPECT_LE(t, deadman() + 0.02);
}

TEST_F(Gamepad, PadThatVanishesMidJogStopsTheRuntimeWithinTheDeadmanTimeout) {
  useRuntime();
  attach();
  makeJog(rc.get());
  advance(0.04);
  holdEnabling(true);
  advance(0.04);
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  advance(0.3);
  ASSERT_TRUE(moving());
  detach();
  const double t = secondsUntilStopped(2.0);
  EXPECT_GE(t, 0.0) << "still moving 2 s after the pad went away";
  EXPECT_LE(t, deadman() + 0.02);
  EXPECT_FALSE(jog->sample().live);
  EXPECT_EQ(jog->sample().status.toStdString(), "gamepad disconnected");
  bool logged = false;
  for (const ConsoleEvent& e : state().events)
    logged = logged || e.text.find("input device stopped reporting") != std::string::npos;
  EXPECT_TRUE(logged);
}

TEST_F(Gamepad, ConsoleResetWhileDeflectedWaitsForNeutral) {
  useRuntime();
  attach();
  makeJog(rc.get());
  advance(0.04);
  holdEnabling(true);
  advance(0.04);
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  advance(0.2);
  ASSERT_TRUE(moving());
  rc->estop();
  advance(0.1);
  ASSERT_EQ(state().mode, Mode::Fault);
  rc->acknowledge(0);
  rc->reset();
  advance(0.1);
  rc->enable(true);
  advance(0.2);
  ASSERT_EQ(state().mode, Mode::Enabled) << state().faultReason;
  advance(0.5);  // button and stick still held
  EXPECT_FALSE(moving());
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.0);
  advance(0.04);
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 1.0);
  advance(0.2);
  EXPECT_TRUE(moving());
}

}  // namespace
