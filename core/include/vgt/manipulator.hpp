#pragma once
// A manipulator: an ordered chain of elements (serial joints, static links, truss modules),
// the tool frame {P} and the Cartesian components the task controls. It owns the virtual
// serial chains of both models and maps virtual joints Phi to real joints L and back, module
// by module.

#include "vgt/element.hpp"
#include "vgt/virtual_chain.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vgt {

// dL/dPhi of the whole manipulator, filled by Manipulator::virtualToReal. It is block
// diagonal, one block per element with real joints (each element's inverseKinematics writes
// its own), so it is stored and applied block by block. Fixed storage: no allocation.
class ModuleJacobian {
 public:
  struct Block {
    int element = 0;  // index of the element in Manipulator::elements()
    int realOffset = 0, virtualOffset = 0, rows = 0, cols = 0;
    int data = 0;  // offset of its column-major entries
  };

  // dL = (dL/dPhi) dPhi
  void apply(const JointVector& dPhi, JointVector& dReal) const;
  // gPhi = (dL/dPhi)^T gReal: a gradient on L mapped to a gradient on Phi.
  void applyTransposed(const JointVector& gReal, JointVector& gPhi) const;
  // Entry (realIndex, virtualIndex); zero outside the blocks.
  double at(int realIndex, int virtualIndex) const;

  int blockCount() const { return blockCount_; }
  const Block& block(int b) const { return blocks_[static_cast<std::size_t>(b)]; }
  // The block's rows x cols entries, column-major.
  const double* blockData(int b) const { return data_.data() + block(b).data; }
  double* blockData(int b) { return data_.data() + block(b).data; }

 private:
  friend class Manipulator;
  std::array<Block, kMaxJoints> blocks_{};
  int blockCount_ = 0;
  int realDof_ = 0, virtualDof_ = 0;
  std::array<double, 9 * kMaxJoints> data_{};
};

struct ElementSlice {
  int virtualOffset = 0;
  int realOffset = 0;
  int firstStep[2] = {0, 0};  // per VirtualModel: index of the element's first step
};

class Manipulator {
 public:
  Manipulator(std::string name, std::vector<std::unique_ptr<ChainElement>> elements, Pose tool,
              TaskSelection task);

  const std::string& name() const { return name_; }
  std::string description;
  // The description's JSON text as it was parsed (empty for one built in code): a session
  // recording stores it, so that the recording replays on its own.
  std::string source;

  int virtualDof() const { return virtualDof_; }
  int realDof() const { return realDof_; }
  const std::vector<std::unique_ptr<ChainElement>>& elements() const { return elements_; }
  const ElementSlice& slice(int element) const {
    return slices_[static_cast<std::size_t>(element)];
  }
  const VirtualChain& chain(VirtualModel model) const;
  const Pose& tool() const { return tool_; }
  TaskSelection task() const { return task_; }

  const std::vector<std::string>& virtualNames() const { return virtualNames_; }
  const std::vector<std::string>& realNames() const { return realNames_; }
  bool virtualIsAngle(int i) const { return virtualIsAngle_[static_cast<std::size_t>(i)]; }
  bool realIsAngle(int i) const { return realIsAngle_[static_cast<std::size_t>(i)]; }
  const JointVector& realMin() const { return realMin_; }
  const JointVector& realMax() const { return realMax_; }
  // Index of a real or virtual joint by name, or -1.
  int realIndex(std::string_view name) const;
  int virtualIndex(std::string_view name) const;

  // Module inverse kinematics for every element: Phi -> L (and dL/dPhi when asked). Stops at
  // the first element that fails and names it. Does not allocate.
  KinematicsResult virtualToReal(const JointVector& phi, JointVector& real,
                                 ModuleJacobian* dRealdPhi = nullptr) const;
  // Module forward kinematics for every element: L -> Phi. `guess` may be null.
  KinematicsResult realToVirtual(const JointVector& real, JointVector& phi,
                                 const JointVector* guess = nullptr) const;
  // A configuration every element accepts (straight modules, joints at zero or their limit).
  JointVector neutralVirtual() const;

  // Poses in {B} of each element's base frame, plus one final entry: the frame after the last
  // element (before the tool). Always from the exact model: it is where the real truss is.
  std::vector<Pose> elementFrames(const JointVector& phi) const;
  // The same into caller storage, without allocating: `stepFrames` holds
  // chain(VirtualModel::Exact).stepCount() poses of scratch, `out` elements().size() + 1.
  void elementFrames(const JointVector& phi, Pose* stepFrames, Pose* out) const;
  // Every real node and member, in {B}.
  TrussGeometry geometry(const JointVector& phi) const;

  // Start configuration (real joints) given by the description, if any.
  std::optional<JointVector> startReal;
  // The work cell the description names ("cell"), empty if none: a vgt-obstacles file, its
  // path resolved against the description's directory; for a built-in description
  // (cellBuiltin) the name of a built-in cell, e.g. "obstacles/sers-cell.json". Read it with
  // loadManipulatorCell (vgt/controller/obstacle_file.hpp).
  std::string cell;
  bool cellBuiltin = false;

 private:
  std::string name_;
  std::vector<std::unique_ptr<ChainElement>> elements_;
  std::vector<ElementSlice> slices_;
  Pose tool_;
  TaskSelection task_;
  VirtualChain chains_[2];
  int virtualDof_ = 0;
  int realDof_ = 0;
  std::vector<std::string> virtualNames_, realNames_;
  std::vector<bool> virtualIsAngle_, realIsAngle_;
  JointVector realMin_, realMax_;
};

}  // namespace vgt
