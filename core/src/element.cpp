#include "vgt/element.hpp"

#include "enum_names.hpp"

#include <array>

namespace vgt {

namespace {
constexpr std::array<std::string_view, 3> kStatusNames{
    "ok", "the lengths cannot be assembled", "module forward kinematics did not converge"};
static_assert(kStatusNames.size() == detail::countUpTo(KinematicsStatus::NoConvergence));
}  // namespace

std::string_view toString(KinematicsStatus s) {
  return detail::nameOf(s, kStatusNames);
}

void ChainElement::appendGeometry(const double* phi, const Pose& base, const Pose& end,
                                  int realOffset, TrussGeometry& out) const {
  ElementTruss t;
  if (!truss(phi, base, end, realOffset, t)) return;
  const int first = static_cast<int>(out.nodes.size());
  for (int k = 0; k < t.nodeCount; ++k) out.addNode(t.nodes[static_cast<std::size_t>(k)]);
  for (int k = 0; k < t.memberCount; ++k) {
    const TrussMember& m = t.members[static_cast<std::size_t>(k)];
    out.addMember(first + m.a, first + m.b, m.kind, m.realIndex);
  }
}

}  // namespace vgt
