#include "console_app.hpp"

#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/teleop/teleop_panel.hpp"

#include <QApplication>
#include <QMessageBox>

#include <cstdio>
#include <vector>

namespace vgt::gui {

std::unique_ptr<ReplayWindow> openReplayWindow(const QString& path, QString* error,
                                               int rendererChoice) {
  std::optional<Session> session = openReplaySession(path, error);
  if (!session) return nullptr;
  auto r = std::make_unique<ReplayWindow>();
  r->session = std::make_unique<Session>(std::move(*session));
  r->window = std::make_unique<MainWindow>(*r->session, rendererChoice);
  return r;
}

namespace {

// The replay windows opened in this run, kept until the program ends; each window's File ->
// Open recording… opens another.
class Replays {
 public:
  void watch(MainWindow* w) {
    QObject::connect(w, &MainWindow::recordingChosen, w,
                     [this, w](const QString& path) { open(path, w); });
  }
  bool open(const QString& path, QWidget* parent, bool toStderr = false) {
    QString err;
    auto r = openReplayWindow(path, &err);
    if (!r) {
      if (toStderr) std::fprintf(stderr, "%s\n", err.toLocal8Bit().constData());
      QMessageBox::critical(parent, QObject::tr("Cannot open the recording"), err);
      return false;
    }
    watch(r->window.get());
    r->window->show();
    r->window->hub()->start();
    windows_.push_back(std::move(r));
    return true;
  }

 private:
  std::vector<std::unique_ptr<ReplayWindow>> windows_;
};

}  // namespace

int runConsole(StartOptions o) {
  Replays replays;
  if (!o.replay.isEmpty()) {
    if (!replays.open(o.replay, nullptr, true)) return 1;
    return qApp->exec();
  }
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
    replays.watch(&w);
    installTeleop(&w, w.hub(), o.input);
    w.show();
    w.hub()->start();
    return qApp->exec();
  }
}

}  // namespace vgt::gui
