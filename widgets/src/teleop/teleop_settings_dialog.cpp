#include "vgt/widgets/teleop/teleop_settings_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace vgt::gui {

namespace {

const char* const kNames[6] = {"x", "y", "z", "rx", "ry", "rz"};

}  // namespace

TeleopSettingsDialog::TeleopSettingsDialog(TeleopJog* jog, QWidget* parent)
    : QDialog(parent), jog_(jog) {
  setObjectName("teleopSettings");
  setWindowTitle(tr("Teleoperation input"));
  auto* lay = new QVBoxLayout(this);
  auto* form = new QFormLayout();
  deadband_ = new QDoubleSpinBox(this);
  deadband_->setObjectName("teleopDeadband");
  deadband_->setRange(0.0, 0.9);
  deadband_->setSingleStep(0.01);
  deadband_->setDecimals(2);
  sensitivity_ = new QComboBox(this);
  sensitivity_->setObjectName("teleopSensitivity");
  sensitivity_->addItems({tr("linear"), tr("cubic (fine near neutral)")});
  lock_ = new QComboBox(this);
  lock_->setObjectName("teleopLock");
  lock_->addItems({tr("none"), tr("translation only"), tr("rotation only"),
                   tr("dominant axis only"), tr("one component")});
  component_ = new QComboBox(this);
  component_->setObjectName("teleopComponent");
  for (const char* n : kNames) component_->addItem(n);
  enabling_ = new QComboBox(this);
  enabling_->setObjectName("teleopEnabling");
  enabling_->addItems({tr("device button"), tr("Space key")});
  button_ = new QSpinBox(this);
  button_->setObjectName("teleopButton");
  button_->setRange(0, 31);
  form->addRow(tr("Deadband (of full travel)"), deadband_);
  form->addRow(tr("Sensitivity"), sensitivity_);
  form->addRow(tr("Lock"), lock_);
  form->addRow(tr("Locked to component"), component_);
  form->addRow(tr("Enabling control"), enabling_);
  form->addRow(tr("Enabling button number"), button_);
  lay->addLayout(form);

  auto* axes = new QGroupBox(tr("Axes"), this);
  auto* grid = new QGridLayout(axes);
  grid->addWidget(new QLabel(tr("invert"), axes), 0, 1);
  grid->addWidget(new QLabel(tr("gain"), axes), 0, 2);
  for (int i = 0; i < 6; ++i) {
    grid->addWidget(new QLabel(kNames[i], axes), i + 1, 0);
    invert_[static_cast<std::size_t>(i)] = new QCheckBox(axes);
    invert_[static_cast<std::size_t>(i)]->setObjectName(QString("teleopInvert%1").arg(i));
    auto* g = new QDoubleSpinBox(axes);
    g->setObjectName(QString("teleopGain%1").arg(i));
    g->setRange(0.0, 1.0);
    g->setSingleStep(0.05);
    gain_[static_cast<std::size_t>(i)] = g;
    grid->addWidget(invert_[static_cast<std::size_t>(i)], i + 1, 1);
    grid->addWidget(g, i + 1, 2);
  }
  lay->addWidget(axes);

  auto* cal = new QPushButton(tr("Calibrate neutral (let go of the device first)"), this);
  cal->setObjectName("teleopCalibrate");
  neutralLabel_ = new QLabel(this);
  neutralLabel_->setWordWrap(true);
  connect(cal, &QPushButton::clicked, this, [this] { calibrateNeutral(); });
  lay->addWidget(cal);
  lay->addWidget(neutralLabel_);
  auto* bb = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  connect(bb, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(bb, &QDialogButtonBox::rejected, this, &QDialog::reject);
  lay->addWidget(bb);
  display(jog_->settings());
}

void TeleopSettingsDialog::display(const TeleopSettings& s) {
  deadband_->setValue(s.shaping.deadband);
  sensitivity_->setCurrentIndex(s.shaping.sensitivity == teleop::Sensitivity::Cubic ? 1 : 0);
  lock_->setCurrentIndex(static_cast<int>(s.shaping.lock));
  component_->setCurrentIndex(s.shaping.component);
  enabling_->setCurrentIndex(s.enabling == EnablingControl::SpaceKey ? 1 : 0);
  button_->setValue(s.enablingButton);
  for (std::size_t i = 0; i < 6; ++i) {
    invert_[i]->setChecked(s.shaping.axes[i].invert);
    gain_[i]->setValue(s.shaping.axes[i].gain);
  }
  neutral_ = s.shaping.neutral;
  neutralLabel_->setText(tr("Neutral: %1 %2 %3 %4 %5 %6")
                             .arg(neutral_[0], 0, 'f', 3)
                             .arg(neutral_[1], 0, 'f', 3)
                             .arg(neutral_[2], 0, 'f', 3)
                             .arg(neutral_[3], 0, 'f', 3)
                             .arg(neutral_[4], 0, 'f', 3)
                             .arg(neutral_[5], 0, 'f', 3));
}

bool TeleopSettingsDialog::calibrateNeutral() {
  const TeleopSample& s = jog_->sample();
  if (!s.live) {
    neutralLabel_->setText(tr("Cannot calibrate: %1").arg(s.status));
    return false;
  }
  TeleopSettings t = settings();
  t.shaping.neutral = s.raw;
  display(t);
  return true;
}

TeleopSettings TeleopSettingsDialog::settings() const {
  TeleopSettings s = jog_->settings();
  s.shaping.deadband = deadband_->value();
  s.shaping.sensitivity =
      sensitivity_->currentIndex() == 1 ? teleop::Sensitivity::Cubic : teleop::Sensitivity::Linear;
  s.shaping.lock = static_cast<teleop::Lock>(lock_->currentIndex());
  s.shaping.component = component_->currentIndex();
  s.enabling =
      enabling_->currentIndex() == 1 ? EnablingControl::SpaceKey : EnablingControl::DeviceButton;
  s.enablingButton = button_->value();
  for (std::size_t i = 0; i < 6; ++i) {
    s.shaping.axes[i].invert = invert_[i]->isChecked();
    s.shaping.axes[i].gain = gain_[i]->value();
  }
  s.shaping.neutral = neutral_;
  return s;
}

}  // namespace vgt::gui
