#include "controller/obstacle_objective.hpp"

#include <algorithm>
#include <limits>

namespace vgt::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

ObstacleObjective::ObstacleObjective(const Manipulator& manipulator) : manipulator_(manipulator) {
  const auto elements = manipulator_.elements().size();
  stepFrames_.resize(
      static_cast<std::size_t>(std::max(1, manipulator_.chain(VirtualModel::Exact).stepCount())));
  elementFrames_.resize(elements + 1);
  // A link member exists only while its end is away from its base: one spare per element.
  const TrussGeometry g = manipulator_.geometry(manipulator_.neutralVirtual());
  segA_.resize(g.members.size() + elements);
  segB_.resize(g.members.size() + elements);
}

void ObstacleObjective::configure(const std::vector<Obstacle>& obstacles) {
  obstacles_ = &obstacles;
  bounds_.resize(obstacles.size());
  boxInverse_.assign(obstacles.size(), Pose::Identity());
  near_.assign(obstacles.size(), 0);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    Eigen::Vector4d& b = bounds_[k];
    if (const auto* sp = std::get_if<SphereObstacle>(&obstacles[k])) {
      b << sp->centre, sp->radius;
    } else if (const auto* c = std::get_if<CapsuleObstacle>(&obstacles[k])) {
      b << 0.5 * (c->a + c->b), 0.5 * (c->b - c->a).norm() + c->radius;
    } else {
      const auto& box = std::get<BoxObstacle>(obstacles[k]);
      b << box.pose.translation(), box.halfExtents.norm();
      boxInverse_[k] = box.pose.inverse();
    }
  }
}

int ObstacleObjective::members(const JointVector& phi) {
  manipulator_.elementFrames(phi, stepFrames_.data(), elementFrames_.data());
  const auto& elements = manipulator_.elements();
  int count = 0;
  ElementTruss t;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const ElementSlice& sl = manipulator_.slice(static_cast<int>(e));
    if (!elements[e]->truss(phi.data() + sl.virtualOffset, elementFrames_[e], elementFrames_[e + 1],
                            sl.realOffset, t))
      return -1;
    for (int k = 0; k < t.memberCount && count < static_cast<int>(segA_.size()); ++k, ++count) {
      const TrussMember& m = t.members[static_cast<std::size_t>(k)];
      segA_[static_cast<std::size_t>(count)] = t.nodes[static_cast<std::size_t>(m.a)];
      segB_[static_cast<std::size_t>(count)] = t.nodes[static_cast<std::size_t>(m.b)];
    }
  }
  return count;
}

double ObstacleObjective::measure(const JointVector& phi, double rho, double* minDistance,
                                  ObstacleScan scan) {
  const int count = members(phi);
  if (count < 0) return kInf;
  // A pair whose bounding-sphere distance (a lower bound of the true distance) is at least
  // rho adds nothing to H: the exact distance, the expensive part (golden-section search
  // for a box), is skipped. Mark remembers the obstacles within rho + kNearMargin of some
  // member; a difference step of 1e-6 moves no member by more than about 1e-3 in, so the
  // others add nothing at Phi +- h either, and Marked skips them altogether.
  constexpr double kNearMargin = 0.1;  // in
  const std::vector<Obstacle>& obstacles = *obstacles_;
  const std::size_t n = obstacles.size();
  if (scan == ObstacleScan::Mark) std::fill(near_.begin(), near_.end(), std::uint8_t{0});
  double h = 0.0, dmin = kInf;
  for (int s = 0; s < count; ++s) {
    const Eigen::Vector3d& a = segA_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d& b = segB_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d ab = b - a;
    const double ab2 = ab.squaredNorm();
    for (std::size_t k = 0; k < n; ++k) {
      if (scan == ObstacleScan::Marked && !near_[k]) continue;
      if (scan != ObstacleScan::Exact) {
        const Eigen::Vector3d c = bounds_[k].head<3>();
        const double t = ab2 > 0.0 ? std::clamp((c - a).dot(ab) / ab2, 0.0, 1.0) : 0.0;
        const double bound = (a + t * ab - c).norm() - bounds_[k][3];
        if (bound >= rho + kNearMargin) continue;
        near_[k] = 1;
        if (bound >= rho) continue;
      }
      const double d = distanceToObstacle(obstacles[k], a, b);
      dmin = std::min(dmin, d);
      if (d < rho) h += 0.5 * (rho - d) * (rho - d);
    }
  }
  if (minDistance) *minDistance = dmin;
  return h;
}

int ObstacleObjective::clearance(const JointVector& phi, double exactBelow, double* perMember,
                                 int* perObstacle, Clearance& nearest) {
  nearest = Clearance{};
  std::fill(perMember, perMember + segA_.size(), kInf);
  std::fill(perObstacle, perObstacle + segA_.size(), -1);
  const int count = members(phi);
  if (count < 0) return -1;
  const std::vector<Obstacle>& obstacles = *obstacles_;
  for (int s = 0; s < count; ++s) {
    const Eigen::Vector3d& a = segA_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d& b = segB_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d ab = b - a;
    const double ab2 = ab.squaredNorm();
    double& best = perMember[s];
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      // Outside the bounding sphere its distance is a lower bound of the true one; for a box,
      // so is the gap between the box and the segment along each of the box's axes (a flat
      // floor's bounding sphere holds the whole truss).
      const Eigen::Vector3d c = bounds_[k].head<3>();
      const double t = ab2 > 0.0 ? std::clamp((c - a).dot(ab) / ab2, 0.0, 1.0) : 0.0;
      double bound = (a + t * ab - c).norm() - bounds_[k][3];
      if (const auto* box = std::get_if<BoxObstacle>(&obstacles[k])) {
        const Eigen::Vector3d la = boxInverse_[k] * a, lb = boxInverse_[k] * b;
        for (int i = 0; i < 3; ++i) {
          const double h = box->halfExtents[i];
          bound =
              std::max(bound, std::max(std::min(la[i], lb[i]) - h, -h - std::max(la[i], lb[i])));
        }
      }
      if (bound > 0.0 && bound >= best) continue;
      if (bound > 0.0 && bound >= exactBelow && bound >= nearest.distance) {
        if (bound < best) {  // a lower bound, above exactBelow
          best = bound;
          perObstacle[s] = static_cast<int>(k);
        }
        continue;
      }
      const double d = distanceToObstacle(obstacles[k], a, b);
      if (d < best) {
        best = d;
        perObstacle[s] = static_cast<int>(k);
      }
    }
    if (best < nearest.distance) {
      nearest.distance = best;
      nearest.member = s;
      nearest.obstacle = perObstacle[s];
    }
  }
  return count;
}

double ObstacleObjective::pairDistance(int member, int obstacle) const {
  return distanceToObstacle((*obstacles_)[static_cast<std::size_t>(obstacle)],
                            segA_[static_cast<std::size_t>(member)],
                            segB_[static_cast<std::size_t>(member)]);
}

}  // namespace vgt::detail
