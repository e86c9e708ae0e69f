// The teleoperation input in the console: the settings persist (and a bad saved set is not
// used), --input chooses the device, the settings dialog calibrates neutral, and the live
// display shows deflection, commanded rate and the unfollowed part (its picture is the user
// guide's, tests/gui/update-doc-images.sh).
#include "teleop_fixture.hpp"

#include "start_options.hpp"
#include "vgt/widgets/teleop/gamepad_device.hpp"
#include "vgt/widgets/teleop/teleop_panel.hpp"
#include "vgt/widgets/teleop/teleop_settings.hpp"
#include "vgt/widgets/teleop/teleop_settings_dialog.hpp"

#include <SDL.h>

#include <QDockWidget>
#include <QMainWindow>
#include <QPushButton>
#include <QTemporaryDir>

#include <cmath>

using namespace vgt;
using namespace vgt::gui;

namespace {

TEST(TeleopSettingsStore, SavedSettingsComeBackAsSaved) {
  QTemporaryDir dir;
  QSettings store(dir.filePath("s.ini"), QSettings::IniFormat);
  TeleopSettings s = defaultTeleopSettings("spacemouse");
  s.shaping.deadband = 0.17;
  s.shaping.sensitivity = teleop::Sensitivity::Cubic;
  s.shaping.lock = teleop::Lock::SingleComponent;
  s.shaping.component = 4;
  s.shaping.axes[2] = {0.4, true};
  s.shaping.neutral = (Twist() << 0.01, -0.02, 0.03, 0, 0, 0.05).finished();
  s.enabling = EnablingControl::SpaceKey;
  s.enablingButton = 3;
  saveTeleopSettings(store, "spacemouse", s);
  QString error;
  const TeleopSettings r = loadTeleopSettings(store, "spacemouse", &error);
  EXPECT_TRUE(error.isEmpty()) << error.toStdString();
  EXPECT_EQ(r.shaping.deadband, 0.17);
  EXPECT_EQ(r.shaping.sensitivity, teleop::Sensitivity::Cubic);
  EXPECT_EQ(r.shaping.lock, teleop::Lock::SingleComponent);
  EXPECT_EQ(r.shaping.component, 4);
  EXPECT_EQ(r.shaping.axes[2].gain, 0.4);
  EXPECT_TRUE(r.shaping.axes[2].invert);
  EXPECT_FALSE(r.shaping.axes[1].invert);
  EXPECT_TRUE(r.shaping.neutral.isApprox(s.shaping.neutral));
  EXPECT_EQ(r.enabling, EnablingControl::SpaceKey);
  EXPECT_EQ(r.enablingButton, 3);
  // Each kind keeps its own: the gamepad's are still the defaults.
  const TeleopSettings g = loadTeleopSettings(store, "gamepad");
  EXPECT_EQ(g.shaping.deadband, 0.1);
  EXPECT_EQ(g.enablingButton, GamepadDevice::kDefaultEnablingButton);
}

TEST(TeleopSettingsStore, BadSavedSettingsAreNotUsedAndTheErrorNamesFileKeyAndReason) {
  QTemporaryDir dir;
  QSettings store(dir.filePath("s.ini"), QSettings::IniFormat);
  store.setValue("teleop/gamepad/deadband", 1.5);
  store.setValue("teleop/gamepad/x/gain", 0.3);
  QString error;
  const TeleopSettings r = loadTeleopSettings(store, "gamepad", &error);
  EXPECT_EQ(r.shaping.deadband, 0.1);
  EXPECT_EQ(r.shaping.axes[0].gain, 1.0);  // none of the bad set, not just the bad key
  EXPECT_NE(error.indexOf(store.fileName()), -1) << error.toStdString();
  EXPECT_NE(error.indexOf("teleop/gamepad"), -1) << error.toStdString();
  EXPECT_NE(error.indexOf("deadband"), -1) << error.toStdString();
}

TEST(TeleopStartOptions, InputChoosesTheDeviceAndRefusesOthers) {
  StartOptions o;
  QString error;
  EXPECT_EQ(o.input, "none");
  ASSERT_TRUE(parseStartOptions({"vgt-console", "--input", "gamepad"}, o, &error))
      << error.toStdString();
  EXPECT_EQ(o.input, "gamepad");
  ASSERT_TRUE(parseStartOptions({"vgt-console", "--input", "spacemouse"}, o, &error));
  EXPECT_EQ(o.input, "spacemouse");
  StartOptions bad;
  EXPECT_FALSE(parseStartOptions({"vgt-console", "--input", "joystick"}, bad, &error));
  EXPECT_NE(error.indexOf("--input"), -1) << error.toStdString();
  EXPECT_NE(error.indexOf("joystick"), -1) << error.toStdString();
}

class TeleopPanelView : public test::TeleopFixture {
 protected:
  void SetUp() override {
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    ASSERT_EQ(SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER), 0) << SDL_GetError();
    index = SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                      SDL_CONTROLLER_BUTTON_MAX, 0);
    ASSERT_GE(index, 0) << SDL_GetError();
    pad = SDL_JoystickOpen(index);
    ASSERT_NE(pad, nullptr);
    showWindow();
    panel = new TeleopPanel(new GamepadDevice(), &fake, window.get(), window.get());
    panel->resize(440, 280);
    panel->show();
  }
  void TearDown() override {
    delete panel;
    SDL_JoystickClose(pad);
    SDL_JoystickDetachVirtual(index);
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  }
  void setAxis(SDL_GameControllerAxis a, double f) {
    SDL_JoystickSetVirtualAxis(pad, a, static_cast<Sint16>(std::lround(f * 32767)));
  }
  int index = -1;
  SDL_Joystick* pad = nullptr;
  TeleopPanel* panel = nullptr;
};

TEST_F(TeleopPanelView, InstalledInTheMainWindowAsItsOwnDockUnlessNone) {
  QMainWindow main;
  ConsoleHub hub(&fake);
  EXPECT_EQ(installTeleop(&main, &hub, "none"), nullptr);
  EXPECT_EQ(main.findChild<QDockWidget*>("dockTeleop"), nullptr);
  TeleopPanel* p = installTeleop(&main, &hub, "gamepad");
  ASSERT_NE(p, nullptr);
  auto* dock = main.findChild<QDockWidget*>("dockTeleop");
  ASSERT_NE(dock, nullptr);
  EXPECT_EQ(dock->widget(), p);
  EXPECT_EQ(p->jog()->device()->kind(), "gamepad");
  // The hub's states reach the jog (and through it the display).
  fake.state.mode = Mode::Enabled;
  fake.state.unfollowed[3] = 0.25;
  hub.pump();
  p->jog()->tick();
  EXPECT_EQ(p->jog()->sample().unfollowed[3], 0.25);
}

TEST_F(TeleopPanelView, CalibratedNeutralIsWhereTheDeviceRests) {
  // A pad whose left stick rests off-centre: without calibration it reads as deflected.
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.2);
  TeleopJog* pj = panel->jog();
  pj->setSettings(settings(GamepadDevice::kDefaultEnablingButton));
  pj->tick();
  TeleopSettingsDialog d(pj);
  ASSERT_TRUE(d.calibrateNeutral());
  pj->setSettings(d.settings());
  EXPECT_NEAR(pj->settings().shaping.neutral[0], 0.2, 1e-4);
  SDL_JoystickSetVirtualButton(pad, SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, 1);
  pj->tick();
  EXPECT_EQ(pj->sample().gate, teleop::GateState::Ready);  // the resting stick is neutral
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.75);                // 0.55 past neutral: half rate
  pj->tick();
  const test::SentCommand* j = fake.last(test::SentCommand::Kind::JogCartesian);
  ASSERT_NE(j, nullptr) << fake.sequence();
  EXPECT_NEAR(j->twist[0], 0.5, 1e-4);
}

TEST_F(TeleopPanelView, DisplayShowsDeflectionCommandedAndUnfollowed) {
  TeleopJog* pj = panel->jog();
  pj->setSettings(settings(GamepadDevice::kDefaultEnablingButton));
  pj->tick();
  SDL_JoystickSetVirtualButton(pad, SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, 1);
  pj->tick();
  setAxis(SDL_CONTROLLER_AXIS_LEFTX, 0.55);
  setAxis(SDL_CONTROLLER_AXIS_RIGHTY, -1.0);  // +rx, which SERS does not follow
  fake.state.mode = Mode::Jogging;
  fake.state.unfollowed = (Twist() << 0, 0, 0, degToRad(4.5), 0, 0).finished();
  pj->setState(fake.state);
  pj->tick();
  const TeleopSample& s = panel->display()->sample();
  EXPECT_TRUE(s.raw.isApprox((Twist() << 0.55, 0, 0, 1.0, 0, 0).finished(), 1e-4));
  EXPECT_TRUE(s.commanded.isApprox((Twist() << 0.5, 0, 0, 1.0, 0, 0).finished(), 1e-4));
  EXPECT_NEAR(s.unfollowed[3], degToRad(4.5), 1e-12);
  EXPECT_EQ(s.gate, teleop::GateState::Jogging);
  EXPECT_NE(TeleopDisplay::headline(s).indexOf("jogging"), -1);
  const QImage img = panel->grab().toImage();
  img.save(test::artifactPath("teleop-input"));
  // The commanded rate's green is drawn: x at half, rx at full.
  EXPECT_GT(test::countColor(img, QColor(40, 170, 60), 10), 200);
  EXPECT_GT(test::countColor(img, QColor(200, 30, 30), 40), 5);  // the unfollowed rx in red
}

}  // namespace
