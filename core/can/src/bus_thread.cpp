#include "vgt/can/bus_thread.hpp"

#include <QCoreApplication>
#include <QMetaObject>

#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <mutex>

#include <dirent.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/stat.h>

namespace vgt::can {

namespace {

// Work handed to a bus thread waits here, under a std::mutex, not inside Qt's event: Qt is not
// built with ThreadSanitizer, so the mutex and atomics of its event queue are invisible to it,
// and a functor handed over inside the event would look like a race. The event itself carries
// a lambda without captures (nothing to read), which drains the thread's queue.
struct Queues {
  std::mutex m;
  std::map<const QThread*, std::deque<std::function<void()>>> pending;
};
Queues& queues() {
  static Queues q;
  return q;
}

void drainCurrentThread() {
  const QThread* self = QThread::currentThread();
  for (;;) {
    std::function<void()> fn;
    {
      std::lock_guard lock(queues().m);
      auto it = queues().pending.find(self);
      if (it == queues().pending.end() || it->second.empty()) return;
      fn = std::move(it->second.front());
      it->second.pop_front();
    }
    fn();
  }
}

}  // namespace

void ensureQtApplication() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (QCoreApplication::instance()) return;
    static int argc = 1;
    static char name[] = "vgt";
    static char* argv[] = {name, nullptr};
    // Never destroyed: it must outlive every bus thread, which may end at exit.
    new QCoreApplication(argc, argv);
  });
}

BusThread::BusThread(const char* name) {
  ensureQtApplication();
  thread_ = std::make_unique<QThread>();
  thread_->setObjectName(QString::fromUtf8(name));
  context_ = new QObject;
  context_->moveToThread(thread_.get());
  thread_->start();
}

BusThread::~BusThread() {
  // The context and its children (devices, timers) must die on their own thread.
  // Children first, on the thread (deleting the receiver of the running call itself would not
  // be safe); the bare context after the thread has ended.
  QObject* ctx = context_;
  call([ctx] { qDeleteAll(ctx->children()); });
  thread_->quit();
  thread_->wait();
  delete ctx;
  // Work posted after the end is dropped, as Qt drops the events of a finished thread; a later
  // thread at the same address must not inherit it.
  std::lock_guard lock(queues().m);
  queues().pending.erase(thread_.get());
}

void disableNagleOnProcessSockets() {
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return;
  while (dirent* e = readdir(dir)) {
    const int fd = std::atoi(e->d_name);
    if (fd <= 2) continue;
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISSOCK(st.st_mode)) continue;
    int domain = 0;
    socklen_t len = sizeof domain;
    if (getsockopt(fd, SOL_SOCKET, SO_DOMAIN, &domain, &len) != 0 ||
        (domain != AF_INET && domain != AF_INET6))
      continue;
    int type = 0;
    len = sizeof type;
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_STREAM) continue;
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  closedir(dir);
}

bool BusThread::setRealtimePriority(int priority) const {
  bool ok = false;
  call([&] {
    sched_param p{};
    p.sched_priority = priority;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  });
  return ok;
}

void BusThread::post(std::function<void()> fn) const {
  {
    std::lock_guard lock(queues().m);
    queues().pending[thread_.get()].push_back(std::move(fn));
  }
  QMetaObject::invokeMethod(
      context_, [] { drainCurrentThread(); }, Qt::QueuedConnection);
}

void BusThread::call(const std::function<void()>& fn) const {
  if (isCurrent()) {
    fn();
    return;
  }
  {
    std::lock_guard lock(queues().m);
    queues().pending[thread_.get()].push_back([&fn] { fn(); });
  }
  QMetaObject::invokeMethod(
      context_, [] { drainCurrentThread(); }, Qt::BlockingQueuedConnection);
  // The drain took the queue's mutex after fn ran: taking it here orders what fn wrote
  // before what this thread reads next, for ThreadSanitizer as for the hardware.
  std::lock_guard lock(queues().m);
}

}  // namespace vgt::can
