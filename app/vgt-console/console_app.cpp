#include "console_app.hpp"

#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/teleop/teleop_panel.hpp"

#include <QApplication>
#include <QMessageBox>

namespace vgt::gui {

int runConsole(StartOptions o) {
  QString message;
  for (;;) {
    if (!o.skipDialog) {
      StartDialog d(o);
      d.setMessage(message);
      if (d.exec() != QDialog::Accepted) return 0;
      o = d.options();
    }
    QString err;
    auto session = startSession(o, &err);
    if (!session) {
      // Never a crash and never a dead end: say what is wrong and go back to the dialog.
      QMessageBox::critical(nullptr, QObject::tr("Cannot start"), err);
      message = err;
      o.skipDialog = false;
      continue;
    }
    MainWindow w(*session);
    installTeleop(&w, w.hub(), o.input);
    w.show();
    w.hub()->start();
    return qApp->exec();
  }
}

}  // namespace vgt::gui
