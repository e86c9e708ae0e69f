// The URDF of every built-in description, read back with liburdfdom and moved joint by joint
// (mimic joints applied, the dependent twist set from its formula), against vgt's own forward
// kinematics: the pose of {P}, the frame at the end of every element and every visual.
#include "vgt/config.hpp"
#include "vgt/urdf_export.hpp"

#include <urdf_parser/urdf_parser.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <ostream>
#include <random>
#include <string>

namespace {

using vgt::Manipulator;
using vgt::Pose;
using vgt::VirtualModel;

constexpr double kTol = 1e-9;  // metres, or radians of rotation
constexpr double kM = 0.0254;  // metres per inch, the URDF's unit against the core's

Pose fromUrdf(const urdf::Pose& p) {
  Pose t = Pose::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

// {B} pose in metres.
Pose inMetres(Pose p) {
  p.translation() *= kM;
  return p;
}

double poseError(const Pose& a, const Pose& b) {
  return std::max((a.translation() - b.translation()).norm(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

// The URDF joint values for virtual joints phi, by the export's documented naming: a joint
// named after a virtual joint takes its value (metres, radians); a mimic joint follows its
// master; `<element>_twist` is 2 atan(tan(alpha/2) tan(beta/2)) of that module's alpha, beta.
std::map<std::string, double> jointValues(const Manipulator& m, const urdf::ModelInterface& u,
                                          const vgt::JointVector& phi) {
  std::map<std::string, double> v;
  for (int i = 0; i < m.virtualDof(); ++i)
    v[m.virtualNames()[static_cast<std::size_t>(i)]] = m.virtualIsAngle(i) ? phi[i] : phi[i] * kM;
  for (std::size_t e = 0; e < m.elements().size(); ++e) {
    const int o = m.slice(static_cast<int>(e)).virtualOffset;
    if (m.elements()[e]->type() == "double_octahedral")
      v[m.elements()[e]->name() + "_twist"] =
          2.0 * std::atan(std::tan(phi[o] / 2.0) * std::tan(phi[o + 1] / 2.0));
  }
  for (const auto& [name, joint] : u.joints_)
    if (joint->mimic)
      v[name] = joint->mimic->multiplier * v.at(joint->mimic->joint_name) + joint->mimic->offset;
  return v;
}

// Pose of a link in the root link, composed from the joints above it.
Pose linkPose(const urdf::ModelInterface& u, const std::string& link,
              const std::map<std::string, double>& values) {
  Pose t = Pose::Identity();
  for (urdf::LinkConstSharedPtr l = u.getLink(link); l && l->parent_joint; l = l->getParent()) {
    const urdf::Joint& j = *l->parent_joint;
    Pose motion = Pose::Identity();
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
      motion.linear() = Eigen::AngleAxisd(values.at(j.name), axis.normalized()).toRotationMatrix();
    } else if (j.type == urdf::Joint::PRISMATIC) {
      motion.translation() = values.at(j.name) * axis;
    } else {
      EXPECT_EQ(j.type, urdf::Joint::FIXED) << j.name;
    }
    t = fromUrdf(j.parent_to_joint_origin_transform) * motion * t;
  }
  return t;
}

struct Case {
  std::string config;
  VirtualModel model;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.config << (c.model == VirtualModel::Exact ? " exact" : " paper");
}

class UrdfExport : public ::testing::TestWithParam<Case> {};

TEST_P(UrdfExport, ForwardKinematicsMatchesVgtAtRandomConfigurations) {
  const auto m = vgt::loadManipulator(GetParam().config);
  const VirtualModel model = GetParam().model;
  const urdf::ModelInterfaceSharedPtr u = urdf::parseURDF(vgt::exportUrdf(*m, model));
  ASSERT_TRUE(u);
  ASSERT_EQ(u->getRoot()->name, "B");
  ASSERT_TRUE(u->getLink("P"));
  // Every virtual joint is a joint of the URDF, of its kind.
  for (int i = 0; i < m->virtualDof(); ++i) {
    const auto j = u->getJoint(m->virtualNames()[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(j) << m->virtualNames()[static_cast<std::size_t>(i)];
    EXPECT_FALSE(j->mimic);
    EXPECT_EQ(j->type, m->virtualIsAngle(i) ? urdf::Joint::REVOLUTE : urdf::Joint::PRISMATIC);
  }

  std::mt19937 rng(17);
  int tested = 0;
  double worstTool = 0.0, worstFrame = 0.0, worstVisual = 0.0;
  int visuals = 0;
  for (int trial = 0; trial < 200 && tested < 25; ++trial) {
    vgt::JointVector real(m->realDof()), phi;
    for (int i = 0; i < m->realDof(); ++i)
      real[i] = std::uniform_real_distribution<double>(m->realMin()[i], m->realMax()[i])(rng);
    if (!m->realToVirtual(real, phi).ok()) continue;
    ++tested;
    const auto values = jointValues(*m, *u, phi);
    for (const auto& [name, j] : u->joints_)
      if (j->type != urdf::Joint::FIXED) {
        ASSERT_TRUE(values.count(name)) << "free joint " << name;
      }

    const Pose expected = inMetres(m->chain(model).forward(phi));
    worstTool = std::max(worstTool, poseError(linkPose(*u, "P", values), expected));
    if (model != VirtualModel::Exact) continue;
    const std::vector<Pose> frames = m->elementFrames(phi);
    for (std::size_t e = 0; e < m->elements().size(); ++e) {
      const auto& name = m->elements()[e]->name();
      ASSERT_TRUE(u->getLink(name)) << name;
      worstFrame =
          std::max(worstFrame, poseError(linkPose(*u, name, values), inMetres(frames[e + 1])));
    }
    // Every visual is a member of the real truss where vgt puts it.
    const vgt::TrussGeometry g = m->geometry(phi);
    for (const auto& [name, link] : u->links_) {
      const Pose lp = linkPose(*u, name, values);
      for (const auto& vis : link->visual_array) {
        ASSERT_EQ(vis->geometry->type, urdf::Geometry::CYLINDER);
        const double len = std::static_pointer_cast<urdf::Cylinder>(vis->geometry)->length;
        const Pose vp = lp * fromUrdf(vis->origin);
        const Eigen::Vector3d a = vp * Eigen::Vector3d(0, 0, -len / 2),
                              b = vp * Eigen::Vector3d(0, 0, len / 2);
        double best = 1e300;
        for (const auto& mem : g.members) {
          const Eigen::Vector3d ga = g.nodes[static_cast<std::size_t>(mem.a)] * kM;
          const Eigen::Vector3d gb = g.nodes[static_cast<std::size_t>(mem.b)] * kM;
          best = std::min({best, std::max((a - ga).norm(), (b - gb).norm()),
                           std::max((a - gb).norm(), (b - ga).norm())});
        }
        worstVisual = std::max(worstVisual, best);
        ++visuals;
      }
    }
  }
  ASSERT_GE(tested, 10);
  // The figures docs/urdf.md quotes (--gtest_output=xml shows them).
  RecordProperty("configurations", tested);
  RecordProperty("worst_tool_m", testing::PrintToString(worstTool));
  RecordProperty("worst_frame_m", testing::PrintToString(worstFrame));
  RecordProperty("worst_visual_m", testing::PrintToString(worstVisual));
  if (model == VirtualModel::Exact) {
    EXPECT_GT(visuals, 0);
  }
  EXPECT_LT(worstTool, kTol);
  EXPECT_LT(worstFrame, kTol);
  EXPECT_LT(worstVisual, kTol);
}

TEST_P(UrdfExport, JointLimitsAreOrderedAndHoldTheNeutralConfiguration) {
  const auto m = vgt::loadManipulator(GetParam().config);
  const urdf::ModelInterfaceSharedPtr u = urdf::parseURDF(vgt::exportUrdf(*m, GetParam().model));
  ASSERT_TRUE(u);
  const vgt::JointVector phi = m->neutralVirtual();
  const auto values = jointValues(*m, *u, phi);
  for (const auto& [name, j] : u->joints_) {
    if (j->type == urdf::Joint::FIXED) continue;
    ASSERT_TRUE(j->limits) << name;
    EXPECT_LE(j->limits->lower, j->limits->upper) << name;
    EXPECT_GE(values.at(name), j->limits->lower - 1e-12) << name;
    EXPECT_LE(values.at(name), j->limits->upper + 1e-12) << name;
  }
}

std::vector<Case> allCases() {
  std::vector<Case> out;
  for (const auto& c : vgt::builtinConfigNames())
    for (const VirtualModel model : {VirtualModel::Exact, VirtualModel::Paper})
      out.push_back({c, model});
  return out;
}

INSTANTIATE_TEST_SUITE_P(BuiltinConfigs, UrdfExport, ::testing::ValuesIn(allCases()),
                         [](const auto& param) {
                           std::string n =
                               param.param.config +
                               (param.param.model == VirtualModel::Exact ? "_exact" : "_paper");
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
