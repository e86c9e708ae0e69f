#pragma once
// The one interface every element of a manipulator's chain implements: serial joints, static
// links and the parallel-actuated truss modules. An element owns a slice of the virtual joints
// Phi and of the real joints L, contributes elementary steps to the virtual serial chain, and
// maps its virtual joints to its real joints (module inverse kinematics) and back (module
// forward kinematics).

#include "vgt/chain_step.hpp"
#include "vgt/types.hpp"

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace vgt {

enum class MemberKind {
  Rigid,     // a fixed-length strut, plate edge or static link
  Actuator,  // a real joint: a linear actuator (batten)
  Node,      // the short rigid offset S inside a mid node
};

struct TrussMember {
  int a = 0;  // node indices
  int b = 0;
  MemberKind kind = MemberKind::Rigid;
  int realIndex = -1;  // for actuators: index into the manipulator's real joints L
  int element = -1;    // in a TrussGeometry: index of the element in Manipulator::elements()
};

// Real nodes and members of a manipulator, for drawing and for distance queries.
struct TrussGeometry {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<TrussMember> members;

  int addNode(const Eigen::Vector3d& p) {
    nodes.push_back(p);
    return static_cast<int>(nodes.size()) - 1;
  }
  void addMember(int a, int b, MemberKind kind, int realIndex = -1) {
    members.push_back({a, b, kind, realIndex});
  }
};

// The real truss of one element: its nodes in {B} and the members between them (node indices
// local to the element), in fixed storage so that the control step can ask for it.
struct ElementTruss {
  static constexpr int kMaxNodes = 16;
  static constexpr int kMaxMembers = 32;
  std::array<Eigen::Vector3d, kMaxNodes> nodes;
  std::array<TrussMember, kMaxMembers> members;
  int nodeCount = 0;
  int memberCount = 0;

  int addNode(const Eigen::Vector3d& p) {
    nodes[static_cast<std::size_t>(nodeCount)] = p;
    return nodeCount++;
  }
  void addMember(int a, int b, MemberKind kind, int realIndex = -1) {
    members[static_cast<std::size_t>(memberCount++)] = {a, b, kind, realIndex};
  }
  void clear() { nodeCount = memberCount = 0; }
};

// Why a module's forward or inverse kinematics has no solution.
enum class KinematicsStatus {
  Ok,
  Unassemblable,  // the given lengths cannot be put together as a truss of this module
  NoConvergence,  // the iterative module FK did not converge
};

std::string_view toString(KinematicsStatus s);

// The outcome of a kinematics map over a whole manipulator: the status, and the first element
// that failed (-1 when none did).
struct KinematicsResult {
  KinematicsStatus status = KinematicsStatus::Ok;
  int element = -1;

  bool ok() const { return status == KinematicsStatus::Ok; }
  friend bool operator==(const KinematicsResult& r, KinematicsStatus s) { return r.status == s; }
  friend bool operator==(const KinematicsResult&, const KinematicsResult&) = default;
};

struct JointLimits {
  double min = 0.0;
  double max = 0.0;
};

class ChainElement {
 public:
  virtual ~ChainElement() = default;

  virtual std::string_view type() const = 0;
  const std::string& name() const { return name_; }

  virtual int virtualCount() const = 0;
  virtual int realCount() const = 0;
  // Names of this element's virtual and real joints; `moduleNumber` is the 1-based count of
  // truss modules up to this one (battens are named L{k}{module}).
  virtual std::vector<std::string> virtualNames() const = 0;
  virtual std::vector<std::string> realNames() const = 0;
  virtual bool realIsAngle(int k) const = 0;
  virtual bool virtualIsAngle(int k) const = 0;
  virtual JointLimits realLimits(int k) const = 0;

  // Append this element's steps; `phiOffset` is the index of its first virtual joint.
  virtual void appendSteps(VirtualModel model, int phiOffset,
                           std::vector<ChainStep>& steps) const = 0;

  // Module inverse kinematics, closed form: virtual joints -> real joints. When `dRealdPhi` is
  // not null it receives the realCount x virtualCount Jacobian, column-major.
  virtual KinematicsStatus inverseKinematics(const double* phi, double* real,
                                             double* dRealdPhi) const = 0;
  // Module forward kinematics: real joints -> virtual joints. `guess` may be null.
  virtual KinematicsStatus forwardKinematics(const double* real, double* phi,
                                             const double* guess) const = 0;
  // A valid virtual configuration to start iterative solvers from.
  virtual void neutralVirtual(double* phi) const = 0;

  // The element's real nodes and members at `phi` (its own virtual joints), the one description
  // of its truss. `base` and `end` are the poses of the element's base and end frames in {B}
  // (from the exact chain), `realOffset` the index of its first real joint. False (and `out`
  // left empty) when the element cannot be assembled there. Does not allocate.
  virtual bool truss(const double* phi, const Pose& base, const Pose& end, int realOffset,
                     ElementTruss& out) const = 0;
  // truss(), appended to a manipulator's geometry.
  void appendGeometry(const double* phi, const Pose& base, const Pose& end, int realOffset,
                      TrussGeometry& out) const;

 protected:
  explicit ChainElement(std::string name) : name_(std::move(name)) {}

 private:
  std::string name_;
};

}  // namespace vgt
