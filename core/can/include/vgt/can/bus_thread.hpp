#pragma once
// A Qt thread with its own event loop, for the bus I/O of the CAN master and of the drive
// emulator. Everything that touches a QCanBusDevice runs on it; other threads hand it work
// with post() (fire and forget) or call() (wait for the result; never from the bus thread).

#include <QObject>
#include <QThread>

#include <functional>
#include <memory>

namespace vgt::can {

// Qt event loops need a QCoreApplication. A program without one (vgt-sim, the tests) gets one
// here, created on the calling thread on first use; a Qt program keeps its own.
void ensureQtApplication();

// Qt's virtualcan relays every frame as a small write over loopback TCP. With Nagle's
// algorithm and delayed ACKs such writes can wait tens of milliseconds, far beyond a control
// period. This sets TCP_NODELAY on every TCP socket of the process (the plugin's server and
// client sockets are not reachable through its API). Cheap; call it after connections appear.
void disableNagleOnProcessSockets();

class BusThread {
 public:
  explicit BusThread(const char* name);
  ~BusThread();  // runs the shutdown hooks on the thread, then ends it
  BusThread(const BusThread&) = delete;
  BusThread& operator=(const BusThread&) = delete;

  // An object that lives on the thread: parent of the thread's QObjects, context of timers.
  QObject* context() const { return context_; }
  bool isCurrent() const { return QThread::currentThread() == thread_.get(); }

  // SCHED_FIFO at `priority` (1..99) for this thread, best effort: false if the system refuses
  // (no CAP_SYS_NICE). Bus I/O on a loaded machine misses its deadlines without it.
  bool setRealtimePriority(int priority) const;

  void post(std::function<void()> fn) const;
  // Runs fn on the thread and waits for it; runs it directly if already on the thread.
  void call(const std::function<void()>& fn) const;

 private:
  std::unique_ptr<QThread> thread_;
  QObject* context_ = nullptr;
};

}  // namespace vgt::can
