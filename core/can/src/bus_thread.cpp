#include "vgt/can/bus_thread.hpp"

#include <QCoreApplication>
#include <QMetaObject>

#include <cstdlib>
#include <memory>
#include <mutex>

#include <dirent.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sched.h>

// Qt is not built with ThreadSanitizer: the mutexes and atomics inside QMetaObject::invokeMethod
// are invisible to it, so every hand-over through post()/call() would look like a race. Under
// TSan the hand-over is announced explicitly: release before the work is queued, acquire when
// it runs (and the same back for call()'s return). Real races in our code are still reported.
#if defined(__SANITIZE_THREAD__)
#define VGT_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define VGT_TSAN 1
#endif
#endif
#ifdef VGT_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace vgt::can {

namespace {
#ifdef VGT_TSAN
void handOver(void* key) { __tsan_release(key); }
void takeOver(void* key) { __tsan_acquire(key); }
#else
void handOver(void*) {}
void takeOver(void*) {}
#endif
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
    if (getsockopt(fd, SOL_SOCKET, SO_DOMAIN, &domain, &len) != 0 || (domain != AF_INET && domain != AF_INET6)) continue;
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
  auto task = std::make_shared<std::function<void()>>(std::move(fn));
  handOver(task.get());
  QMetaObject::invokeMethod(
      context_,
      [task] {
        takeOver(task.get());
        (*task)();
      },
      Qt::QueuedConnection);
}

void BusThread::call(const std::function<void()>& fn) const {
  if (isCurrent()) {
    fn();
    return;
  }
  int key = 0;
  handOver(&key);
  QMetaObject::invokeMethod(
      context_,
      [&] {
        takeOver(&key);
        fn();
        handOver(&key);
      },
      Qt::BlockingQueuedConnection);
  takeOver(&key);
}

}  // namespace vgt::can
