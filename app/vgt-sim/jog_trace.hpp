#pragma once
// The trace of `vgt-sim jog --csv`: one format for both runs (virtual time and through the
// runtime), so that a run on a backend can be laid over the virtual-time run of the same
// command. Each column's name carries its unit:
//
//   t[s], phi.<virtual joint>[deg|in]..., L.<real joint>[deg|in]..., P.x[in], P.y[in], P.z[in]
//
// One row at t = 0 (the start), then one per control step that moved (a blocked step takes no
// time), t counting those steps at the period --dt. L is what the controller commands; {P} is
// in {B}. The file appears under its name only when the run is over (vgt::AtomicFile): an
// interrupted run leaves an earlier file of that name as it was.
#include "vgt/atomic_file.hpp"
#include "vgt/manipulator.hpp"

#include <atomic>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace vgt::cli {

class JogTrace {
 public:
  JogTrace(const Manipulator& m, const std::string& path);
  // False when the file cannot be created or a write failed; error() names the file and why.
  bool ok() const { return file_.ok(); }
  const std::string& error() const { return file_.error(); }

  void row(double t, const JointVector& phi, const JointVector& real, const Eigen::Vector3d& p);
  // Writes what is left and puts the file in place; false (error()) if that failed.
  bool commit();

 private:
  void flush(bool force);

  const Manipulator& manipulator_;
  AtomicFile file_;
  std::ostringstream text_;
};

// The rows of a run through the runtime, from the control thread to the program's thread: a
// fixed-capacity ring with one producer, which never allocates and never waits (a full ring
// drops the row and counts it), and one consumer that drains it into the JogTrace.
class TraceRing {
 public:
  TraceRing(const Manipulator& m, std::size_t capacity);

  void push(double t, const JointVector& phi, const JointVector& real, const Eigen::Vector3d& p);
  void drainInto(JogTrace& trace);
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  int virtualDof_, realDof_;
  std::size_t width_, capacity_;
  std::vector<double> rows_;
  std::atomic<std::uint64_t> head_{0}, tail_{0}, dropped_{0};
};

}  // namespace vgt::cli
