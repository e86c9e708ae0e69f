#include "vgt/manipulator.hpp"

#include <stdexcept>

namespace vgt {

void ModuleJacobian::apply(const JointVector& dPhi, JointVector& dReal) const {
  dReal.resize(realDof_);
  for (int b = 0; b < blockCount_; ++b) {
    const Block& bl = blocks_[static_cast<std::size_t>(b)];
    const double* d = data_.data() + bl.data;
    const double* x = dPhi.data() + bl.virtualOffset;
    double* y = dReal.data() + bl.realOffset;
    if (bl.rows == 3 && bl.cols == 3) {  // a truss module: constant trip counts, unrolled
      for (int i = 0; i < 3; ++i) y[i] = d[i] * x[0] + d[3 + i] * x[1] + d[6 + i] * x[2];
      continue;
    }
    for (int i = 0; i < bl.rows; ++i) {
      double acc = 0.0;
      for (int j = 0; j < bl.cols; ++j) acc += d[j * bl.rows + i] * x[j];
      y[i] = acc;
    }
  }
}

void ModuleJacobian::applyTransposed(const JointVector& gReal, JointVector& gPhi) const {
  gPhi.setZero(virtualDof_);
  for (int b = 0; b < blockCount_; ++b) {
    const Block& bl = blocks_[static_cast<std::size_t>(b)];
    const double* d = data_.data() + bl.data;
    const double* g = gReal.data() + bl.realOffset;
    double* y = gPhi.data() + bl.virtualOffset;
    if (bl.rows == 3 && bl.cols == 3) {
      for (int j = 0; j < 3; ++j)
        y[j] = d[3 * j] * g[0] + d[3 * j + 1] * g[1] + d[3 * j + 2] * g[2];
      continue;
    }
    for (int j = 0; j < bl.cols; ++j) {
      double acc = 0.0;
      for (int i = 0; i < bl.rows; ++i) acc += d[j * bl.rows + i] * g[i];
      y[j] = acc;
    }
  }
}

double ModuleJacobian::at(int realIndex, int virtualIndex) const {
  for (int b = 0; b < blockCount_; ++b) {
    const Block& bl = blocks_[static_cast<std::size_t>(b)];
    const int i = realIndex - bl.realOffset, j = virtualIndex - bl.virtualOffset;
    if (i >= 0 && i < bl.rows && j >= 0 && j < bl.cols)
      return data_[static_cast<std::size_t>(bl.data + j * bl.rows + i)];
  }
  return 0.0;
}

Manipulator::Manipulator(std::string name, std::vector<std::unique_ptr<ChainElement>> elements,
                         Pose tool, TaskSelection task)
    : name_(std::move(name)), elements_(std::move(elements)), tool_(tool), task_(task) {
  std::vector<ChainStep> steps[2];
  for (const auto& e : elements_) {
    ElementSlice sl;
    sl.virtualOffset = virtualDof_;
    sl.realOffset = realDof_;
    for (int m = 0; m < 2; ++m) {
      sl.firstStep[m] = static_cast<int>(steps[m].size());
      e->appendSteps(static_cast<VirtualModel>(m), virtualDof_, steps[m]);
    }
    slices_.push_back(sl);
    for (const auto& n : e->virtualNames()) virtualNames_.push_back(n);
    for (const auto& n : e->realNames()) realNames_.push_back(n);
    for (int k = 0; k < e->virtualCount(); ++k) virtualIsAngle_.push_back(e->virtualIsAngle(k));
    for (int k = 0; k < e->realCount(); ++k) realIsAngle_.push_back(e->realIsAngle(k));
    virtualDof_ += e->virtualCount();
    realDof_ += e->realCount();
    if (virtualDof_ > kMaxJoints || realDof_ > kMaxJoints) {
      throw std::length_error("manipulator has more than " + std::to_string(kMaxJoints) +
                              " joints");
    }
  }
  for (int m = 0; m < 2; ++m) chains_[m] = VirtualChain(std::move(steps[m]), tool_, virtualDof_);
  realMin_.resize(realDof_);
  realMax_.resize(realDof_);
  for (std::size_t e = 0; e < elements_.size(); ++e) {
    for (int k = 0; k < elements_[e]->realCount(); ++k) {
      const JointLimits l = elements_[e]->realLimits(k);
      realMin_[slices_[e].realOffset + k] = l.min;
      realMax_[slices_[e].realOffset + k] = l.max;
    }
  }
}

const VirtualChain& Manipulator::chain(VirtualModel model) const {
  return chains_[static_cast<int>(model)];
}

int Manipulator::realIndex(std::string_view n) const {
  for (std::size_t i = 0; i < realNames_.size(); ++i)
    if (realNames_[i] == n) return static_cast<int>(i);
  return -1;
}

int Manipulator::virtualIndex(std::string_view n) const {
  for (std::size_t i = 0; i < virtualNames_.size(); ++i)
    if (virtualNames_[i] == n) return static_cast<int>(i);
  return -1;
}

KinematicsResult Manipulator::virtualToReal(const JointVector& phi, JointVector& real,
                                            ModuleJacobian* dRealdPhi) const {
  real.resize(realDof_);
  if (dRealdPhi) {
    dRealdPhi->blockCount_ = 0;
    dRealdPhi->realDof_ = realDof_;
    dRealdPhi->virtualDof_ = virtualDof_;
  }
  int data = 0;
  for (std::size_t e = 0; e < elements_.size(); ++e) {
    const ChainElement& el = *elements_[e];
    if (el.realCount() == 0) continue;
    const ElementSlice& sl = slices_[e];
    double* jac = nullptr;
    if (dRealdPhi) {
      auto& b = dRealdPhi->blocks_[static_cast<std::size_t>(dRealdPhi->blockCount_++)];
      b = {static_cast<int>(e), sl.realOffset,     sl.virtualOffset,
           el.realCount(),      el.virtualCount(), data};
      jac = dRealdPhi->data_.data() + data;
      data += el.realCount() * el.virtualCount();
    }
    const KinematicsStatus st =
        el.inverseKinematics(phi.data() + sl.virtualOffset, real.data() + sl.realOffset, jac);
    if (st != KinematicsStatus::Ok) return {st, static_cast<int>(e)};
  }
  return {};
}

KinematicsResult Manipulator::realToVirtual(const JointVector& real, JointVector& phi,
                                            const JointVector* guess) const {
  phi.resize(virtualDof_);
  for (std::size_t e = 0; e < elements_.size(); ++e) {
    const ChainElement& el = *elements_[e];
    if (el.virtualCount() == 0) continue;
    const ElementSlice& sl = slices_[e];
    const KinematicsStatus st =
        el.forwardKinematics(real.data() + sl.realOffset, phi.data() + sl.virtualOffset,
                             guess ? guess->data() + sl.virtualOffset : nullptr);
    if (st != KinematicsStatus::Ok) return {st, static_cast<int>(e)};
  }
  return {};
}

JointVector Manipulator::neutralVirtual() const {
  JointVector phi(virtualDof_);
  for (std::size_t e = 0; e < elements_.size(); ++e)
    elements_[e]->neutralVirtual(phi.data() + slices_[e].virtualOffset);
  return phi;
}

std::vector<Pose> Manipulator::elementFrames(const JointVector& phi) const {
  std::vector<Pose> steps(static_cast<std::size_t>(chain(VirtualModel::Exact).stepCount()));
  std::vector<Pose> out(elements_.size() + 1);
  elementFrames(phi, steps.data(), out.data());
  return out;
}

void Manipulator::elementFrames(const JointVector& phi, Pose* stepFrames, Pose* out) const {
  const VirtualChain& ch = chain(VirtualModel::Exact);
  const int count = ch.stepCount();
  if (count > 0) ch.stepFrames(phi, stepFrames);
  const int exact = static_cast<int>(VirtualModel::Exact);
  for (std::size_t e = 0; e < elements_.size(); ++e) {
    const int first = slices_[e].firstStep[exact];
    out[e] = first == 0 ? Pose::Identity() : stepFrames[first - 1];
  }
  out[elements_.size()] = count > 0 ? stepFrames[count - 1] : Pose::Identity();
}

TrussGeometry Manipulator::geometry(const JointVector& phi) const {
  const std::vector<Pose> frames = elementFrames(phi);
  TrussGeometry g;
  for (std::size_t e = 0; e < elements_.size(); ++e) {
    const std::size_t first = g.members.size();
    elements_[e]->appendGeometry(phi.data() + slices_[e].virtualOffset, frames[e], frames[e + 1],
                                 slices_[e].realOffset, g);
    for (std::size_t k = first; k < g.members.size(); ++k)
      g.members[k].element = static_cast<int>(e);
  }
  return g;
}

}  // namespace vgt
