#include "vgt/widgets/truss_scene.hpp"

#include "vgt/elements/double_octahedral_module.hpp"
#include "vgt/elements/serial_joint.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

namespace vgt::gui {

double marginFraction(double value, double min, double max) {
  const double range = max - min;
  if (range <= 0) return 0.0;
  return std::min(value - min, max - value) / range;
}

MarginBand marginBand(double value, double min, double max, MarginThresholds t) {
  const double f = marginFraction(value, min, max);
  if (f < t.red) return MarginBand::Red;
  if (f < t.amber) return MarginBand::Amber;
  return MarginBand::Green;
}

QColor bandColor(MarginBand band) {
  switch (band) {
    case MarginBand::Green:
      return palette::actuatorGreen;
    case MarginBand::Amber:
      return palette::actuatorAmber;
    case MarginBand::Red:
      return palette::actuatorRed;
  }
  return palette::actuatorRed;
}

MarginBand clearanceBand(double distance, double minimum) {
  if (distance < minimum) return MarginBand::Red;
  if (distance < 2.0 * minimum) return MarginBand::Amber;
  return MarginBand::Green;
}

void PathTrail::add(const Eigen::Vector3d& p) {
  if (!points_.empty() && (points_.back() - p).norm() < minStep_) return;
  points_.push_back(p);
  // Keep the newest points; drop every other old point rather than the oldest, so a long path
  // keeps its shape.
  if (points_.size() > max_) {
    std::vector<Eigen::Vector3d> kept;
    kept.reserve(max_);
    const std::size_t half = points_.size() / 2;
    for (std::size_t i = 0; i < half; i += 2) kept.push_back(points_[i]);
    for (std::size_t i = half; i < points_.size(); ++i) kept.push_back(points_[i]);
    points_.swap(kept);
  }
}

namespace {
void grow(QVector3D& mn, QVector3D& mx, const QVector3D& p) {
  mn = QVector3D(std::min(mn.x(), p.x()), std::min(mn.y(), p.y()), std::min(mn.z(), p.z()));
  mx = QVector3D(std::max(mx.x(), p.x()), std::max(mx.y(), p.y()), std::max(mx.z(), p.z()));
}

double niceSpacing(double extent) {
  // 12 in (a foot) for the SERS; a 1-2-5 series of feet otherwise.
  const double raw = extent / 18.0;
  const double steps[] = {1, 3, 6, 12, 24, 60, 120, 240, 600, 1200};
  for (double s : steps)
    if (s >= raw) return s;
  return 1200;
}
}  // namespace

TrussScene::TrussScene(std::shared_ptr<const Manipulator> manipulator)
    : manip_(std::move(manipulator)) {
  // Size everything from the start geometry so radii, the grid and the floor suit the config.
  JointVector phi;
  if (!manip_->startReal || manip_->realToVirtual(*manip_->startReal, phi) != KinematicsStatus::Ok)
    phi = manip_->neutralVirtual();
  const TrussGeometry g = manip_->geometry(phi);
  QVector3D mn(0, 0, 0), mx(0, 0, 0);
  for (const auto& n : g.nodes) grow(mn, mx, toQt(n));
  extent_ = std::max(10.0, static_cast<double>((mx - mn).length()));
  gridSpacing_ = niceSpacing(extent_);
  floorZ_ =
      std::floor((static_cast<double>(mn.z()) - 0.125 * extent_) / gridSpacing_) * gridSpacing_;
  // The floor covers the start pose's footprint plus a margin, on whole grid cells.
  const double sp = gridSpacing_, pad = 0.25 * extent_;
  auto down = [sp](double v) { return static_cast<float>(std::floor(v / sp) * sp); };
  auto up = [sp](double v) { return static_cast<float>(std::ceil(v / sp) * sp); };
  gridMin_ = QVector3D(down(static_cast<double>(mn.x()) - pad),
                       down(static_cast<double>(mn.y()) - pad), static_cast<float>(floorZ_));
  gridMax_ = QVector3D(up(static_cast<double>(mx.x()) + pad), up(static_cast<double>(mx.y()) + pad),
                       static_cast<float>(floorZ_));
}

void TrussScene::addObstacle(SceneContent& c, const Obstacle& obstacle) {
  const QColor& col = palette::obstacle;
  constexpr float alpha = 0.4f;
  std::visit(
      [&](const auto& o) {
        using T = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<T, SphereObstacle>) {
          c.spheres.push_back(
              {toQt(o.centre), static_cast<float>(o.radius), col, alpha, SceneRole::Obstacle});
        } else if constexpr (std::is_same_v<T, BoxObstacle>) {
          const Eigen::Quaterniond q(o.pose.linear());
          c.boxes.push_back({toQt(o.pose.translation()), toQt(2.0 * o.halfExtents), col, alpha,
                             SceneRole::Obstacle,
                             QQuaternion(static_cast<float>(q.w()), static_cast<float>(q.x()),
                                         static_cast<float>(q.y()), static_cast<float>(q.z()))});
        } else {
          // A capsule: its segment as a cylinder of its radius, closed by a sphere at each end.
          const float r = static_cast<float>(o.radius);
          SceneCylinder cy{toQt(o.a), toQt(o.b), r, col, alpha, SceneRole::Obstacle};
          c.cylinders.push_back(cy);
          c.spheres.push_back({toQt(o.a), r, col, alpha, SceneRole::Obstacle});
          c.spheres.push_back({toQt(o.b), r, col, alpha, SceneRole::Obstacle});
        }
      },
      obstacle);
}

void TrussScene::addTriad(SceneContent& c, const Pose& pose, double length) const {
  const QVector3D o = toQt(pose.translation());
  const float r = static_cast<float>(extent_ * 0.0028);
  const QColor cols[3] = {palette::axisX, palette::axisY, palette::axisZ};
  for (int k = 0; k < 3; ++k) {
    SceneCylinder cy;
    cy.a = o;
    cy.b = o + toQt(pose.linear().col(k) * length);
    cy.radius = r;
    cy.color = cols[k];
    cy.role = SceneRole::FrameAxis;
    c.cylinders.push_back(cy);
  }
}

SceneContent TrussScene::build(const ConsoleState& state, const std::vector<Eigen::Vector3d>& path,
                               const std::vector<Pose>& waypoints) const {
  const Manipulator& m = *manip_;
  SceneContent c;
  const float ext = static_cast<float>(extent_);
  const float rMember = ext * 0.0025f, rActuator = ext * 0.0045f, rNode = ext * 0.005f;

  // The real truss is drawn from the measured lengths; Phi is only the fallback when they do
  // not assemble (a fault, or before the first feedback).
  JointVector phi = state.phi;
  c.fromMeasured = false;
  if (state.realMeasured.size() == m.realDof()) {
    JointVector fromMeasured;
    if (m.realToVirtual(state.realMeasured, fromMeasured,
                        state.phi.size() == m.virtualDof() ? &state.phi : nullptr) ==
        KinematicsStatus::Ok) {
      phi = fromMeasured;
      c.fromMeasured = true;
    }
  }
  if (phi.size() != m.virtualDof()) phi = m.neutralVirtual();
  const JointVector& lengths = c.fromMeasured ? state.realMeasured : state.realCommanded;

  const TrussGeometry g = m.geometry(phi);
  QVector3D mn = toQt(g.nodes.empty() ? Eigen::Vector3d::Zero() : g.nodes.front()), mx = mn;
  for (const auto& n : g.nodes) grow(mn, mx, toQt(n));
  c.boundsMin = mn;
  c.boundsMax = mx;

  // Proximity colours: a member nearer the cell than twice the minimum clearance is amber, one
  // nearer than the minimum red. They win over an actuator's margin colour, since the margin
  // has its own readout and a member about to touch a pipe does not; a member clear of the
  // cell keeps its normal colour (grey, or the actuator's margin colour).
  std::vector<double> clearances;
  if (!state.cell.obstacles.empty()) trussClearance(g, state.cell.obstacles, &clearances);
  for (std::size_t k = 0; k < g.members.size(); ++k) {
    const TrussMember& mem = g.members[k];
    SceneCylinder cy;
    cy.member = static_cast<int>(k);
    cy.a = toQt(g.nodes[static_cast<std::size_t>(mem.a)]);
    cy.b = toQt(g.nodes[static_cast<std::size_t>(mem.b)]);
    cy.realIndex = mem.realIndex;
    switch (mem.kind) {
      case MemberKind::Rigid:
        cy.radius = rMember;
        cy.color = palette::rigid;
        cy.role = SceneRole::Rigid;
        break;
      case MemberKind::Node:
        cy.radius = rMember * 1.2f;
        cy.color = palette::nodeOffset;
        cy.role = SceneRole::NodeOffset;
        break;
      case MemberKind::Actuator: {
        cy.radius = rActuator;
        cy.role = SceneRole::Actuator;
        const int i = mem.realIndex;
        const double v = i >= 0 && i < lengths.size() ? lengths[i] : m.realMin()[i];
        cy.color = bandColor(marginBand(v, m.realMin()[i], m.realMax()[i], thresholds));
        break;
      }
    }
    if (k < clearances.size()) {
      cy.clearance = clearances[k];
      cy.clearanceBand = clearanceBand(cy.clearance, state.clearance);
      if (cy.clearanceBand != MarginBand::Green) cy.color = bandColor(cy.clearanceBand);
    }
    c.cylinders.push_back(cy);
  }
  for (const auto& n : g.nodes)
    c.spheres.push_back({toQt(n), rNode, palette::node, 1.0f, SceneRole::Node});

  // Base joints (an axis drum on each serial joint, coloured by its margin ring), the
  // pedestal under {B}, and the static sections: tapered trusses between module plates.
  const std::vector<Pose> frames = m.elementFrames(phi);
  const VirtualChain& exact = m.chain(VirtualModel::Exact);
  std::vector<Pose> steps(static_cast<std::size_t>(exact.stepCount()));
  if (!steps.empty()) exact.stepFrames(phi, steps.data());
  {
    SceneBox pedestal;
    pedestal.role = SceneRole::Pedestal;
    pedestal.color = palette::pedestal;
    const float h = static_cast<float>(-floorZ_) - ext * 0.03f;
    pedestal.size = QVector3D(ext * 0.12f, ext * 0.12f, std::max(1.0f, h));
    pedestal.center = QVector3D(0, 0, static_cast<float>(floorZ_) + 0.5f * pedestal.size.z());
    c.boxes.push_back(pedestal);
  }
  const auto& els = m.elements();
  for (std::size_t e = 0; e < els.size(); ++e) {
    const ElementSlice& sl = m.slice(static_cast<int>(e));
    if (const auto* sj = dynamic_cast<const SerialJoint*>(els[e].get())) {
      const int first = sl.firstStep[static_cast<int>(VirtualModel::Exact)];
      const Pose& f =
          steps[static_cast<std::size_t>(std::clamp(first, 0, std::max(0, exact.stepCount() - 1)))];
      const Eigen::Vector3d axis = f.linear().col(2);
      const float len = ext * 0.05f;
      SceneCylinder drum;
      drum.a = toQt(f.translation() - axis * len * 0.5);
      drum.b = toQt(f.translation() + axis * len * 0.5);
      drum.radius = ext * (sj->kind() == SerialJoint::Kind::Revolute ? 0.02f : 0.012f) *
                    (e == 0 ? 1.3f : 1.0f);
      drum.color = palette::baseJoint;
      drum.role = SceneRole::BaseJoint;
      drum.realIndex = sl.realOffset;
      c.cylinders.push_back(drum);
    } else if (dynamic_cast<const StaticLink*>(els[e].get())) {
      // The top plate of the module before (or the joint point) to the base plate of the next.
      std::vector<Eigen::Vector3d> from, to;
      if (e > 0)
        if (const auto* prev = dynamic_cast<const DoubleOctahedralModule*>(els[e - 1].get())) {
          DoubleOctahedralNodes nd;
          if (prev->nodes(phi.data() + m.slice(static_cast<int>(e - 1)).virtualOffset, nd))
            for (const auto& t : nd.top) from.push_back(frames[e - 1] * t);
        }
      if (e + 1 < els.size())
        if (const auto* next = dynamic_cast<const DoubleOctahedralModule*>(els[e + 1].get()))
          for (const auto& b : next->baseNodes()) to.push_back(frames[e + 1] * b);
      auto strut = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        c.cylinders.push_back({toQt(a), toQt(b), rMember * 1.3f, palette::staticSection, 1.0f,
                               SceneRole::StaticSection, -1});
      };
      if (from.size() == 3 && to.size() == 3) {
        for (int k = 0; k < 3; ++k) {
          strut(from[static_cast<std::size_t>(k)], to[static_cast<std::size_t>(k)]);
          strut(from[static_cast<std::size_t>(k)], to[static_cast<std::size_t>((k + 1) % 3)]);
        }
      } else if (to.size() == 3) {
        for (const auto& b : to) strut(frames[e].translation(), b);
      }
    }
  }

  // {P}: a marker sphere of a colour used nowhere else.
  c.tool = toQt(state.toolInBase.translation());
  c.spheres.push_back({c.tool, ext * 0.012f, palette::tool, 1.0f, SceneRole::Tool});

  if (options.ghost) {
    // The virtual serial model: links between the frames of the moving steps, and each
    // revolute joint's axis, drawn translucent over the truss.
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (int s = 0; s < exact.stepCount(); ++s) {
      const Pose& f = steps[static_cast<std::size_t>(s)];
      const ChainStep& st = exact.steps()[static_cast<std::size_t>(s)];
      if ((f.translation() - last).norm() > 1e-6) {
        c.cylinders.push_back({toQt(last), toQt(f.translation()), rMember * 1.6f, palette::ghost,
                               0.45f, SceneRole::Ghost, -1});
        last = f.translation();
      }
      if (st.revolute()) {
        const Eigen::Vector3d ax = f.linear() * stepAxis(st.motion);
        const double l = extent_ * 0.03;
        c.cylinders.push_back({toQt(f.translation() - ax * l), toQt(f.translation() + ax * l),
                               rMember * 1.1f, palette::ghost, 0.6f, SceneRole::GhostAxis, -1});
      }
    }
    const Eigen::Vector3d p = state.toolInBase.translation();
    if ((p - last).norm() > 1e-6)
      c.cylinders.push_back(
          {toQt(last), toQt(p), rMember * 1.6f, palette::ghost, 0.45f, SceneRole::Ghost, -1});
  }

  if (options.frames) {
    addTriad(c, Pose::Identity(), extent_ * 0.12);
    addTriad(c, state.toolInBase, extent_ * 0.08);
    if (state.frame.kind == ControlFrame::Kind::User)
      addTriad(c, state.frameInBase, extent_ * 0.08);
  }

  if (options.path && path.size() >= 2) {
    for (std::size_t i = 1; i < path.size(); ++i)
      c.cylinders.push_back({toQt(path[i - 1]), toQt(path[i]), rMember * 0.9f, palette::path, 1.0f,
                             SceneRole::Path, -1});
  }

  if (options.waypoints)
    for (const auto& w : waypoints)
      c.spheres.push_back(
          {toQt(w.translation()), ext * 0.008f, palette::waypoint, 0.9f, SceneRole::Waypoint});

  if (options.obstacles)
    for (const Obstacle& o : state.cell.obstacles) addObstacle(c, o);

  if (options.grid) {
    const float sp = static_cast<float>(gridSpacing_), z = static_cast<float>(floorZ_),
                r = ext * 0.0008f;
    for (float x = gridMin_.x(); x <= gridMax_.x() + 1e-3f; x += sp)
      c.cylinders.push_back({QVector3D(x, gridMin_.y(), z), QVector3D(x, gridMax_.y(), z), r,
                             palette::grid, 1.0f, SceneRole::Grid, -1});
    for (float y = gridMin_.y(); y <= gridMax_.y() + 1e-3f; y += sp)
      c.cylinders.push_back({QVector3D(gridMin_.x(), y, z), QVector3D(gridMax_.x(), y, z), r,
                             palette::grid, 1.0f, SceneRole::Grid, -1});
  }
  return c;
}

}  // namespace vgt::gui
