#include "vgt/widgets/teleop/teleop_settings.hpp"

#include "vgt/widgets/teleop/gamepad_device.hpp"
#include "vgt/widgets/teleop/spacemouse_device.hpp"

namespace vgt::gui {

namespace {

const char* const kAxisKeys[6] = {"x", "y", "z", "rx", "ry", "rz"};

}  // namespace

TeleopSettings defaultTeleopSettings(const QString& kind) {
  TeleopSettings s;
  s.enablingButton = kind == QLatin1String("gamepad") ? GamepadDevice::kDefaultEnablingButton
                                                      : SpaceMouseDevice::kDefaultEnablingButton;
  return s;
}

TeleopSettings loadTeleopSettings(QSettings& store, const QString& kind, QString* error) {
  TeleopSettings defaults = defaultTeleopSettings(kind);
  TeleopSettings s = defaults;
  store.beginGroup("teleop/" + kind);
  teleop::ShapingSettings& sh = s.shaping;
  sh.deadband = store.value("deadband", sh.deadband).toDouble();
  sh.sensitivity = store.value("sensitivity").toString() == QLatin1String("cubic")
                       ? teleop::Sensitivity::Cubic
                       : teleop::Sensitivity::Linear;
  const int lock = store.value("lock", 0).toInt();
  sh.lock = lock >= 0 && lock <= static_cast<int>(teleop::Lock::SingleComponent)
                ? static_cast<teleop::Lock>(lock)
                : teleop::Lock::None;
  sh.component = store.value("component", 0).toInt();
  for (int i = 0; i < 6; ++i) {
    const QString k = kAxisKeys[i];
    auto& a = sh.axes[static_cast<std::size_t>(i)];
    a.gain = store.value(k + "/gain", a.gain).toDouble();
    a.invert = store.value(k + "/invert", a.invert).toBool();
    sh.neutral[i] = store.value(k + "/neutral", 0.0).toDouble();
  }
  s.enabling = store.value("enabling").toString() == QLatin1String("space")
                   ? EnablingControl::SpaceKey
                   : EnablingControl::DeviceButton;
  s.enablingButton = store.value("button", s.enablingButton).toInt();
  store.endGroup();
  const char* why = teleop::invalidReason(sh);
  if (why[0] == '\0' && (s.enablingButton < 0 || s.enablingButton > 31))
    why = "enabling button must be 0..31";
  if (why[0] != '\0') {
    if (error)
      *error = QString("%1: [teleop/%2]: %3; using the defaults")
                   .arg(store.fileName(), kind, QString::fromUtf8(why));
    return defaults;
  }
  return s;
}

void saveTeleopSettings(QSettings& store, const QString& kind, const TeleopSettings& s) {
  store.beginGroup("teleop/" + kind);
  const teleop::ShapingSettings& sh = s.shaping;
  store.setValue("deadband", sh.deadband);
  store.setValue("sensitivity", sh.sensitivity == teleop::Sensitivity::Cubic ? "cubic" : "linear");
  store.setValue("lock", static_cast<int>(sh.lock));
  store.setValue("component", sh.component);
  for (int i = 0; i < 6; ++i) {
    const QString k = kAxisKeys[i];
    const auto& a = sh.axes[static_cast<std::size_t>(i)];
    store.setValue(k + "/gain", a.gain);
    store.setValue(k + "/invert", a.invert);
    store.setValue(k + "/neutral", sh.neutral[i]);
  }
  store.setValue("enabling", s.enabling == EnablingControl::SpaceKey ? "space" : "button");
  store.setValue("button", s.enablingButton);
  store.endGroup();
}

}  // namespace vgt::gui
