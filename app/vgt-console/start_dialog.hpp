#pragma once
// The start dialog: which manipulator, which backend (and its CAN settings), and why the last
// attempt failed.

#include "start_options.hpp"

#include <QDialog>

class QComboBox;
class QLabel;
class QLineEdit;
class QRadioButton;

namespace vgt::gui {

class StartDialog : public QDialog {
  Q_OBJECT
 public:
  explicit StartDialog(const StartOptions& initial, QWidget* parent = nullptr);
  StartOptions options() const;
  void setMessage(const QString& message);

 private:
  StartOptions base_;
  QComboBox* config_ = nullptr;
  QLineEdit* file_ = nullptr;
  QRadioButton* sim_ = nullptr;
  QRadioButton* can_ = nullptr;
  QRadioButton* remote_ = nullptr;  // a vgt-runtime on the network: remoteName_
  QLineEdit* remoteName_ = nullptr;
  QComboBox* plugin_ = nullptr;
  QLineEdit* interface_ = nullptr;
  QComboBox* bitrate_ = nullptr;
  QComboBox* input_ = nullptr;
  QLabel* message_ = nullptr;
};

}  // namespace vgt::gui
