#include "jog_trace.hpp"

namespace vgt::cli {

namespace {

const char* unit(bool isAngle) {
  return isAngle ? "[deg]" : "[in]";
}

double display(bool isAngle, double v) {
  return isAngle ? radToDeg(v) : v;
}

}  // namespace

JogTrace::JogTrace(const Manipulator& m, const std::string& path) : manipulator_(m), file_(path) {
  text_.precision(10);
  text_ << "t[s]";
  for (int i = 0; i < manipulator_.virtualDof(); ++i)
    text_ << ",phi." << manipulator_.virtualNames()[static_cast<std::size_t>(i)]
          << unit(manipulator_.virtualIsAngle(i));
  for (int i = 0; i < manipulator_.realDof(); ++i)
    text_ << ",L." << manipulator_.realNames()[static_cast<std::size_t>(i)]
          << unit(manipulator_.realIsAngle(i));
  text_ << ",P.x[in],P.y[in],P.z[in]\n";
}

void JogTrace::row(double t, const JointVector& phi, const JointVector& real,
                   const Eigen::Vector3d& p) {
  text_ << t;
  for (int i = 0; i < manipulator_.virtualDof(); ++i)
    text_ << ',' << display(manipulator_.virtualIsAngle(i), phi[i]);
  for (int i = 0; i < manipulator_.realDof(); ++i)
    text_ << ',' << display(manipulator_.realIsAngle(i), real[i]);
  text_ << ',' << p.x() << ',' << p.y() << ',' << p.z() << '\n';
  flush(false);
}

void JogTrace::flush(bool force) {
  if (!force && text_.tellp() < (1 << 16)) return;
  file_.write(text_.str());
  text_.str({});
}

bool JogTrace::commit() {
  flush(true);
  return file_.commit();
}

TraceRing::TraceRing(const Manipulator& m, std::size_t capacity)
    : virtualDof_(m.virtualDof()),
      realDof_(m.realDof()),
      width_(static_cast<std::size_t>(1 + virtualDof_ + realDof_ + 3)),
      capacity_(capacity),
      rows_(capacity_ * width_) {}

void TraceRing::push(double t, const JointVector& phi, const JointVector& real,
                     const Eigen::Vector3d& p) {
  const std::uint64_t h = head_.load(std::memory_order_relaxed);
  if (h - tail_.load(std::memory_order_acquire) >= capacity_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  double* r = rows_.data() + (h % capacity_) * width_;
  *r++ = t;
  for (int i = 0; i < virtualDof_; ++i) *r++ = phi[i];
  for (int i = 0; i < realDof_; ++i) *r++ = real[i];
  for (int k = 0; k < 3; ++k) *r++ = p[k];
  head_.store(h + 1, std::memory_order_release);
}

void TraceRing::drainInto(JogTrace& trace) {
  JointVector phi(virtualDof_), real(realDof_);
  std::uint64_t t = tail_.load(std::memory_order_relaxed);
  const std::uint64_t h = head_.load(std::memory_order_acquire);
  for (; t < h; ++t) {
    const double* r = rows_.data() + (t % capacity_) * width_;
    for (int i = 0; i < virtualDof_; ++i) phi[i] = r[1 + i];
    for (int i = 0; i < realDof_; ++i) real[i] = r[1 + virtualDof_ + i];
    const double* p = r + 1 + virtualDof_ + realDof_;
    trace.row(r[0], phi, real, Eigen::Vector3d(p[0], p[1], p[2]));
    tail_.store(t + 1, std::memory_order_release);
  }
}

}  // namespace vgt::cli
