#pragma once
// Whether the operator's input that holds a hold-to-run control is still live.
//
// A held control re-sends its command every 50 ms, and the runtime stops the motion once the
// re-sends stop (its deadman timeout, ConsoleState::deadmanTimeout). Re-sending on a timer alone
// would keep a motion alive for as long as the release event is missing: a release that goes to
// another window, a window that no longer gets the keyboard, a button that was hidden while held.
// The guard is what makes a re-send depend on evidence that the input is still there, the way a
// teach pendant's enabling switch must stay pressed:
//  - it reports, at once, the events after which the release can no longer be seen: the
//    window deactivated, the application inactive, the control hidden or disabled, and for
//    the keyboard any move of the keyboard focus;
//  - check() (called before each re-send) says whether the input is still live: the control
//    still shown, enabled, held down (a button), in the active window of the active
//    application, and fresh input seen recently enough (kKeyQuietMs, kPointerQuietMs).
// After a loss the hold is over: the operator presses again to go on.

#include <QObject>
#include <QPointer>
#include <QString>
#include <QWidget>

#include <cmath>
#include <functional>

namespace vgt::gui {

class HoldGuard : public QObject {
  Q_OBJECT
 public:
  enum class Input { Pointer, Keys };
  // Longest a keyboard hold goes without a key event of its keys. While a key is held the
  // window system repeats the last key pressed (X11: after 660 ms, then 25 per second; the
  // common desktops start at 500 to 600 ms), so a held jog key refreshes this; silence
  // means its release went elsewhere, or the keyboard's auto-repeat is off.
  static constexpr int kKeyQuietMs = 1000;
  // Longest a button hold goes without a pointer event on the button (the press, or a move
  // over it). A held mouse button repeats nothing, so this bounds a release that Qt never
  // saw; moving the pointer within the held button renews it.
  static constexpr int kPointerQuietMs = 30000;

  // How often a held control re-sends: three times within the runtime's deadman timeout (s),
  // so that one late timer tick does not stop the motion; never slower than every 50 ms.
  static int refreshIntervalMs(double deadmanTimeout) {
    const int third = static_cast<int>(std::lround(deadmanTimeout * 1000.0)) / 3;
    return third < 10 ? 10 : (third > 50 ? 50 : third);
  }

  explicit HoldGuard(QObject* parent = nullptr);
  ~HoldGuard() override;

  // Start guarding a hold worked by `source`: the held button, or for the keyboard the
  // widget whose keys jog. Counts as fresh input.
  void arm(QWidget* source, Input input);
  void disarm();
  bool armed() const { return armed_; }
  // Fresh evidence that the input is still held (a key's auto-repeat).
  void touch();
  // Empty while the input is live, else why not, in the operator's words.
  QString check() const;
  // Milliseconds on a monotonic clock; tests replace it with their virtual time.
  void setClock(std::function<qint64()> nowMs);

 signals:
  // The input stopped being live: the holder stops the motion now. Once per hold.
  void lost(const QString& why);

 protected:
  bool eventFilter(QObject* o, QEvent* e) override;

 private:
  void lose(const QString& why);
  void watch(QObject* o);
  void unwatch();
  qint64 now() const;

  bool armed_ = false;
  Input input_ = Input::Pointer;
  QPointer<QWidget> source_;
  QPointer<QWidget> window_;
  qint64 lastInput_ = 0;
  std::function<qint64()> clock_;
};

}  // namespace vgt::gui
