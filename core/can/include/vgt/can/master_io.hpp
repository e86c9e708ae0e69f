#pragma once
// The buffer between the control thread (CanBackend) and the CAN master on the bus thread.
// Both sides only copy under the mutex; no frame is ever sent or received while it is held.

#include "vgt/can/can_backend.hpp"
#include "vgt/hardware/backend.hpp"

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

namespace vgt::can {

// A mutex with priority inheritance. The bus thread may run SCHED_FIFO while the control
// thread does not: with a plain mutex, a control thread preempted inside readMeasured() held
// the bus thread (and so the SYNC) for 100 ms on a loaded machine. With inheritance the holder
// runs at the waiter's priority until it unlocks, which takes microseconds.
class PiMutex {
 public:
  PiMutex() {
    pthread_mutexattr_t a;
    pthread_mutexattr_init(&a);
    pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
    pthread_mutex_init(&mutex_, &a);
    pthread_mutexattr_destroy(&a);
  }
  ~PiMutex() { pthread_mutex_destroy(&mutex_); }
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock() { pthread_mutex_lock(&mutex_); }
  void unlock() { pthread_mutex_unlock(&mutex_); }

 private:
  pthread_mutex_t mutex_;
};

struct SharedIo {
  PiMutex m;
  JointVector measured;
  bool haveMeasured = false;
  BackendStatus status;
  std::chrono::steady_clock::time_point faultTime{};
  JointVector command;
  bool commandNew = false;
  bool refused = false;
  int refusedJoint = -1;
  std::string refusedMessage;
  CanBackend::Stats stats;
  // Per real joint: the operator's permission to enable a drive measured outside its limits,
  // for motion back towards them only (CanBackend::permitRecovery). The master clears it once
  // the joint is back inside. recoveryLo/Hi: what a command may be meanwhile (core units).
  std::vector<char> recoveryPermitted;
  std::vector<double> recoveryLo, recoveryHi;
  // Outside the mutex: set from any thread, taken by the bus thread's next tick.
  std::atomic<bool> quickStopRequested{false};
};

}  // namespace vgt::can
