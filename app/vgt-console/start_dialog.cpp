#include "start_dialog.hpp"

#include "vgt/config.hpp"
#include "vgt/widgets/teleop/teleop_panel.hpp"

#include <QCanBus>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>

#include <algorithm>

namespace vgt::gui {

StartDialog::StartDialog(const StartOptions& initial, QWidget* parent)
    : QDialog(parent), base_(initial) {
  setWindowTitle(tr("VGT console — start"));
  setObjectName("startDialog");
  auto* lay = new QVBoxLayout(this);
  auto* man = new QGroupBox(tr("Manipulator"), this);
  auto* mf = new QFormLayout(man);
  config_ = new QComboBox(man);
  config_->setObjectName("startConfig");
  for (const auto& n : builtinConfigNames()) config_->addItem(QString::fromStdString(n));
  config_->addItem(tr("From file…"));
  file_ = new QLineEdit(man);
  file_->setObjectName("startFile");
  auto* browse = new QPushButton(tr("Browse…"), man);
  auto* fileRow = new QHBoxLayout();
  fileRow->addWidget(file_);
  fileRow->addWidget(browse);
  mf->addRow(tr("Built-in"), config_);
  mf->addRow(tr("File"), fileRow);
  const int idx = config_->findText(initial.config);
  if (idx >= 0)
    config_->setCurrentIndex(idx);
  else {
    config_->setCurrentIndex(config_->count() - 1);
    file_->setText(initial.config);
  }
  auto syncFile = [this] { file_->setEnabled(config_->currentIndex() == config_->count() - 1); };
  connect(config_, &QComboBox::currentIndexChanged, this, syncFile);
  syncFile();
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Manipulator description"), {},
                                                   tr("Descriptions (*.json)"));
    if (!f.isEmpty()) {
      config_->setCurrentIndex(config_->count() - 1);
      file_->setText(f);
    }
  });
  lay->addWidget(man);

  auto* be = new QGroupBox(tr("Backend"), this);
  auto* bf = new QFormLayout(be);
  sim_ = new QRadioButton(tr("Simulated"), be);
  can_ = new QRadioButton(tr("CAN (CANopen / CiA 402)"), be);
  sim_->setObjectName("startSim");
  can_->setObjectName("startCan");
  remote_ = new QRadioButton(tr("Remote runtime (vgt-runtime on the network)"), be);
  remote_->setObjectName("startRemote");
  (!initial.connect.isEmpty() ? remote_ : initial.backend == "can" ? can_ : sim_)->setChecked(true);
  bf->addRow(sim_);
  bf->addRow(can_);
  bf->addRow(remote_);
  remoteName_ = new QLineEdit(initial.connect, be);
  remoteName_->setObjectName("startRemoteName");
  remoteName_->setPlaceholderText(tr("its --name, e.g. sers_8dof"));
  bf->addRow(tr("Runtime name"), remoteName_);
  // The first entry of each means "what the description's hardware.can section says".
  plugin_ = new QComboBox(be);
  plugin_->setObjectName("startCanPlugin");
  plugin_->addItem(tr("from the description"), QString());
  for (const QString& p : QCanBus::instance()->plugins()) plugin_->addItem(p, p);
  if (!initial.canPlugin.isEmpty() && plugin_->findData(initial.canPlugin) < 0)
    plugin_->addItem(initial.canPlugin, initial.canPlugin);
  plugin_->setCurrentIndex(std::max(0, plugin_->findData(initial.canPlugin)));
  interface_ = new QLineEdit(initial.canInterface, be);
  interface_->setObjectName("startCanInterface");
  interface_->setPlaceholderText(
      tr("from the description (e.g. can0, tcp://127.0.0.1:35468/can0)"));
  bitrate_ = new QComboBox(be);
  bitrate_->addItem(tr("from the description"), 0);
  for (int b : {125000, 250000, 500000, 1000000}) bitrate_->addItem(QString::number(b), b);
  if (initial.canBitrate > 0 && bitrate_->findData(initial.canBitrate) < 0)
    bitrate_->addItem(QString::number(initial.canBitrate), initial.canBitrate);
  bitrate_->setCurrentIndex(std::max(0, bitrate_->findData(initial.canBitrate)));
  bf->addRow(tr("Plugin"), plugin_);
  bf->addRow(tr("Interface"), interface_);
  bf->addRow(tr("Bitrate (bit/s)"), bitrate_);
  auto syncCan = [this] {
    for (QWidget* w : {static_cast<QWidget*>(plugin_), static_cast<QWidget*>(interface_),
                       static_cast<QWidget*>(bitrate_)})
      w->setEnabled(can_->isChecked());
  };
  connect(can_, &QRadioButton::toggled, this, syncCan);
  syncCan();
  // A remote runtime brings its own manipulator and backend.
  auto syncRemote = [this, man] {
    remoteName_->setEnabled(remote_->isChecked());
    man->setEnabled(!remote_->isChecked());
  };
  connect(remote_, &QRadioButton::toggled, this, syncRemote);
  syncRemote();
  lay->addWidget(be);
  input_ = new QComboBox(this);
  input_->setObjectName("startInput");
  input_->addItems(teleopInputKinds());
  input_->setCurrentText(initial.input);
  auto* inputForm = new QFormLayout();
  inputForm->addRow(tr("Teleoperation input"), input_);
  lay->addLayout(inputForm);
  message_ = new QLabel(this);
  message_->setObjectName("startMessage");
  message_->setWordWrap(true);
  message_->setStyleSheet("color: #b00000");
  message_->hide();
  lay->addWidget(message_);
  auto* bb = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  bb->button(QDialogButtonBox::Ok)->setText(tr("Start"));
  connect(bb, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(bb, &QDialogButtonBox::rejected, this, &QDialog::reject);
  lay->addWidget(bb);
}

void StartDialog::setMessage(const QString& m) {
  message_->setText(m);
  message_->setVisible(!m.isEmpty());
}

StartOptions StartDialog::options() const {
  StartOptions o = base_;
  o.config =
      config_->currentIndex() == config_->count() - 1 ? file_->text() : config_->currentText();
  o.backend = can_->isChecked() ? "can" : "sim";
  o.connect = remote_->isChecked() ? remoteName_->text().trimmed() : QString();
  o.canPlugin = plugin_->currentData().toString();
  o.canInterface = interface_->text().trimmed();
  o.canBitrate = bitrate_->currentData().toInt();
  o.input = input_->currentText();
  return o;
}

}  // namespace vgt::gui
