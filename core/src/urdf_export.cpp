#include "vgt/urdf_export.hpp"
#include "xml_text.hpp"

#include "units.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace vgt {

namespace {

// Shortest text that reads back as the same double: the URDF's kinematics is exact to rounding.
std::string num(double v) {
  if (v == 0.0) return "0";  // and not "-0"
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, res.ptr};
}

// Text inside an XML comment may not hold "--".
std::string commentText(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '-' && !out.empty() && out.back() == '-') out += ' ';
    out += c;
  }
  return out;
}

// URDF's rpy (R = RotZ(yaw) RotY(pitch) RotX(roll)). Pitch from atan2, not asin, so that it
// stays exact to rounding near +-90 degrees, where the quarter turns of the chain put it.
Eigen::Vector3d urdfRpy(const Eigen::Matrix3d& r) {
  const double cp = std::hypot(r(0, 0), r(1, 0));
  const double pitch = std::atan2(-r(2, 0), cp);
  if (cp < 1e-12) return {std::atan2(-r(1, 2), r(1, 1)), pitch, 0.0};
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

std::string originXml(const Pose& p) {
  const Eigen::Vector3d t = p.translation() * kMetresPerInch;
  const Eigen::Vector3d rpy = urdfRpy(p.linear());
  return "<origin xyz=\"" + num(t.x()) + " " + num(t.y()) + " " + num(t.z()) + "\" rpy=\"" +
         num(rpy.x()) + " " + num(rpy.y()) + " " + num(rpy.z()) + "\"/>";
}

Pose stepMotion(StepMotion m, double q) {
  const Eigen::Vector3d axis = stepAxis(m);
  Pose t = Pose::Identity();
  if (m == StepMotion::RotX || m == StepMotion::RotY || m == StepMotion::RotZ)
    t.linear() = Eigen::AngleAxisd(q, axis).toRotationMatrix();
  else
    t.translation() = q * axis;
  return t;
}

bool prismatic(const ChainStep& s) {
  return s.moves() && !s.revolute();
}

// A step's URDF joint value per unit of its own motion value: metres per inch or 1.
double unitOf(const ChainStep& s) {
  return prismatic(s) ? kMetresPerInch : 1.0;
}

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
  Range scaled(double k) const {
    Range r;
    r.add(k * min);
    r.add(k * max);
    return r;
  }
};

// Virtual configurations of one element (its own Phi): the neutral one and the module forward
// kinematics of a grid over the box of its real joints L, the points that assemble.
std::vector<JointVector> sampleElement(const ChainElement& e) {
  const int nv = e.virtualCount(), nr = e.realCount();
  JointVector neutral = JointVector::Zero(nv);
  e.neutralVirtual(neutral.data());
  std::vector<JointVector> out{neutral};
  if (nr == 0) return out;
  const int perAxis = nr <= 3 ? 9 : 3;
  long total = 1;
  for (int k = 0; k < nr; ++k) total *= perAxis;
  std::vector<double> real(static_cast<std::size_t>(nr));
  for (long n = 0; n < total; ++n) {
    long rest = n;
    for (int k = 0; k < nr; ++k) {
      const JointLimits lim = e.realLimits(k);
      const double f = static_cast<double>(rest % perAxis) / (perAxis - 1);
      rest /= perAxis;
      real[static_cast<std::size_t>(k)] = lim.min + f * (lim.max - lim.min);
    }
    JointVector phi = JointVector::Zero(nv);
    if (e.forwardKinematics(real.data(), phi.data(), neutral.data()) == KinematicsStatus::Ok &&
        phi.allFinite())
      out.push_back(phi);
  }
  return out;
}

// The frame after every step of an element's own chain, from its base.
std::vector<Pose> localFrames(const VirtualChain& chain, const JointVector& phi) {
  std::vector<Pose> frames(static_cast<std::size_t>(chain.stepCount()));
  chain.stepFrames(phi, frames.data());
  return frames;
}

VirtualChain localChain(const ChainElement& e, VirtualModel model) {
  std::vector<ChainStep> steps;
  e.appendSteps(model, 0, steps);
  return {std::move(steps), Pose::Identity(), e.virtualCount()};
}

struct Visual {
  Eigen::Vector3d a, b;  // in the link's frame, inches
  MemberKind kind;
};

std::string_view materialOf(MemberKind k) {
  switch (k) {
    case MemberKind::Actuator:
      return "actuator";
    case MemberKind::Node:
      return "node";
    case MemberKind::Rigid:
      break;
  }
  return "rigid";
}

double radiusOf(MemberKind k) {
  switch (k) {
    case MemberKind::Actuator:
      return 0.75 * kMetresPerInch;
    case MemberKind::Node:
      return 0.35 * kMetresPerInch;
    case MemberKind::Rigid:
      break;
  }
  return 0.5 * kMetresPerInch;
}

// Returns the number of visuals written.
int writeLink(std::ostringstream& xml, const std::string& name,
              const std::vector<Visual>& visuals) {
  if (visuals.empty()) {
    xml << "  <link name=\"" << xmlEscaped(name) << "\"/>\n";
    return 0;
  }
  int written = 0;
  xml << "  <link name=\"" << xmlEscaped(name) << "\">\n";
  for (std::size_t i = 0; i < visuals.size(); ++i) {
    const Visual& v = visuals[i];
    // Two modules share the plate between them, and each one's truss holds it: draw it once.
    const auto same = [&v](const Visual& w) {
      return ((w.a - v.a).norm() < 1e-9 && (w.b - v.b).norm() < 1e-9) ||
             ((w.a - v.b).norm() < 1e-9 && (w.b - v.a).norm() < 1e-9);
    };
    if (std::any_of(visuals.begin(), visuals.begin() + static_cast<std::ptrdiff_t>(i), same))
      continue;
    ++written;
    const Eigen::Vector3d d = v.b - v.a;
    Pose origin = Pose::Identity();
    origin.translation() = 0.5 * (v.a + v.b);
    origin.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    xml << "    <visual>\n      " << originXml(origin) << "\n"
        << "      <geometry><cylinder radius=\"" << num(radiusOf(v.kind)) << "\" length=\""
        << num(d.norm() * kMetresPerInch) << "\"/></geometry>\n"
        << "      <material name=\"" << materialOf(v.kind) << "\"/>\n    </visual>\n";
  }
  xml << "  </link>\n";
  return written;
}

// The element's members by the link that carries them: entry 0 is the element's base, entry
// s + 1 the link after step s. A member goes to the first of those in which both its ends stay
// put over all samples; one that moves relative to every link is counted in `omitted`.
std::vector<std::vector<Visual>> placeMembers(const ChainElement& e, const VirtualChain& chain,
                                              const VirtualChain& exact,
                                              const std::vector<JointVector>& samples,
                                              std::vector<std::string>& omitted) {
  const int stepCount = chain.stepCount();
  std::vector<std::vector<Visual>> out(static_cast<std::size_t>(stepCount) + 1);
  // The truss is where the exact chain puts the element's end, whatever the exported model.
  std::vector<ElementTruss> trusses;
  std::vector<std::vector<Pose>> frames;
  for (const JointVector& phi : samples) {
    ElementTruss t;
    if (!e.truss(phi.data(), Pose::Identity(), localFrames(exact, phi).back(), 0, t)) continue;
    trusses.push_back(t);
    frames.push_back(localFrames(chain, phi));
  }
  if (trusses.empty()) {
    omitted.push_back(e.name() + ": the whole truss (does not assemble)");
    return out;
  }
  const auto endsIn = [&](std::size_t j, int link, int member) {
    const Pose inv =
        link == 0 ? Pose::Identity() : frames[j][static_cast<std::size_t>(link - 1)].inverse();
    const TrussMember& mem = trusses[j].members[static_cast<std::size_t>(member)];
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>{
        inv * trusses[j].nodes[static_cast<std::size_t>(mem.a)],
        inv * trusses[j].nodes[static_cast<std::size_t>(mem.b)]};
  };
  for (int k = 0; k < trusses[0].memberCount; ++k) {
    const MemberKind kind = trusses[0].members[static_cast<std::size_t>(k)].kind;
    bool placed = false;
    for (int link = 0; !placed && link <= stepCount; ++link) {
      const auto [a, b] = endsIn(0, link, k);
      const double tol = 1e-9 * (1.0 + a.norm() + b.norm());
      bool rigid = true;
      for (std::size_t j = 1; rigid && j < trusses.size(); ++j) {
        const auto [aj, bj] = endsIn(j, link, k);
        rigid = (aj - a).norm() < tol && (bj - b).norm() < tol;
      }
      if (!rigid) continue;
      placed = true;
      if ((b - a).norm() > 1e-9) out[static_cast<std::size_t>(link)].push_back({a, b, kind});
    }
    if (!placed) omitted.push_back(e.name() + ": " + std::string(materialOf(kind)));
  }
  return out;
}

// What the file's header comment lists.
struct ExportNotes {
  const std::vector<std::string>& mimics;
  const std::vector<std::string>& notExpressible;
  const std::vector<std::string>& omitted;  // one entry per member left out
  int drawn;
};

void writeHeader(std::ostringstream& xml, const Manipulator& m, VirtualModel model,
                 const ExportNotes& notes) {
  const auto& [mimics, notExpressible, omitted, drawn] = notes;
  xml << "<?xml version=\"1.0\"?>\n<!--\n"
      << commentText("The virtual serial chain of the manipulator description '" + m.name() +
                     "', " + (model == VirtualModel::Exact ? "exact" : "paper") +
                     " model, written by vgt (docs/urdf.md).")
      << "\nLinks: B is {B}, P is {P}; the link named after an element is the frame at its end.\n"
         "Lengths in metres (the description's inches times 0.0254), angles in radians.\n"
         "Joints named after a virtual joint Phi take its value.\n";
  xml << "\nMimic joints (linear couplings):\n";
  if (mimics.empty()) xml << "  none\n";
  for (const auto& s : mimics) xml << "  " << commentText(s) << "\n";
  xml << "\nNot expressible in URDF:\n";
  if (notExpressible.empty()) xml << "  nothing\n";
  for (const auto& s : notExpressible) xml << "  " << commentText(s) << "\n";
  xml << "\nLimits: the range of each joint over the module forward kinematics of a grid over\n"
         "the real joints' limits. The reachable set of Phi is not a box: inside these\n"
         "limits a real joint can still be out of its own. effort and velocity are not modelled\n"
         "(0).\n"
         "\nVisuals: the members of the real truss that are rigid with a link ("
      << drawn
      << "), drawn on it.\nMembers that move relative to every link, in a way no rigid visual\n"
         "follows, are left out ("
      << omitted.size() << (omitted.empty() ? ").\n" : "), per element and kind:\n");
  // Counted per element and kind, not listed one by one.
  std::vector<std::pair<std::string, int>> counts;
  for (const auto& s : omitted) {
    auto it =
        std::find_if(counts.begin(), counts.end(), [&](const auto& p) { return p.first == s; });
    if (it == counts.end())
      counts.emplace_back(s, 1);
    else
      ++it->second;
  }
  for (const auto& [what, n] : counts) xml << "  " << commentText(what) << " x" << n << "\n";
}

}  // namespace

std::string exportUrdf(const Manipulator& m, VirtualModel model) {
  const auto& elements = m.elements();
  std::set<std::string> linkNames{std::string(kUrdfBaseLink), std::string(kUrdfToolLink)};
  for (const auto& e : elements)
    if (!linkNames.insert(e->name()).second)
      throw std::invalid_argument("URDF export: element name '" + e->name() +
                                  "' is used twice or is a frame's link name");

  std::ostringstream body;
  std::vector<std::string> mimics, notExpressible, omitted;
  int drawn = 0;
  std::string parent(kUrdfBaseLink);
  std::vector<Visual> parentVisuals;
  // The link before an element's first step carries the members rigid with the element's base;
  // it is written once its visuals from both sides are known.
  for (std::size_t ei = 0; ei < elements.size(); ++ei) {
    const ChainElement& e = *elements[ei];
    const int phiOffset = m.slice(static_cast<int>(ei)).virtualOffset;
    const VirtualChain chain = localChain(e, model);
    const std::vector<JointVector> samples = sampleElement(e);
    const int stepCount = chain.stepCount();

    const std::vector<std::vector<Visual>> visuals =
        placeMembers(e, chain, localChain(e, VirtualModel::Exact), samples, omitted);
    for (const Visual& v : visuals[0]) parentVisuals.push_back(v);
    drawn += writeLink(body, parent, parentVisuals);

    // Per virtual joint of this element: the joint ranges over the samples, and the step that
    // is its master joint (the first with weight +-1, else the first).
    const int nv = e.virtualCount();
    std::vector<Range> phiRange(static_cast<std::size_t>(nv));
    for (const JointVector& s : samples)
      for (int i = 0; i < nv; ++i) phiRange[static_cast<std::size_t>(i)].add(s[i]);
    std::vector<int> master(static_cast<std::size_t>(nv), -1);
    for (int s = 0; s < stepCount; ++s) {
      const ChainStep& st = chain.steps()[static_cast<std::size_t>(s)];
      if (!st.moves() || st.source != StepSource::Linear) continue;
      int& mi = master[static_cast<std::size_t>(st.index[0])];
      if (mi < 0 || (std::abs(chain.steps()[static_cast<std::size_t>(mi)].weight) != 1.0 &&
                     std::abs(st.weight) == 1.0))
        mi = s;
    }
    std::vector<int> mimicCount(static_cast<std::size_t>(nv), 0);

    for (int s = 0; s < stepCount; ++s) {
      const ChainStep& st = chain.steps()[static_cast<std::size_t>(s)];
      const std::string child =
          s + 1 == stepCount ? e.name() : e.name() + "_s" + std::to_string(s + 1);
      Pose origin = st.fixed;
      std::string name, type = "fixed", extra;
      Eigen::Vector3d axis = stepAxis(st.motion);
      Range limit;
      if (st.moves() && st.source == StepSource::Linear) {
        const auto local = static_cast<std::size_t>(st.index[0]);
        const std::string& phiName = m.virtualNames()[static_cast<std::size_t>(phiOffset) + local];
        origin = origin * stepMotion(st.motion, st.offset);
        type = st.revolute() ? "revolute" : "prismatic";
        const ChainStep& ms = chain.steps()[static_cast<std::size_t>(master[local])];
        const double masterScale = unitOf(ms) * std::abs(ms.weight);
        if (master[local] == s) {
          name = phiName;
          if (st.weight < 0.0) axis = -axis;
          limit = phiRange[local].scaled(masterScale);
        } else {
          const int n = ++mimicCount[local];
          name = phiName + "_mimic" + (n == 1 ? std::string() : std::to_string(n));
          const double multiplier = unitOf(st) * st.weight / masterScale;
          extra = "    <mimic joint=\"" + xmlEscaped(phiName) + "\" multiplier=\"" +
                  num(multiplier) + "\" offset=\"0\"/>\n";
          limit = phiRange[local].scaled(unitOf(st) * st.weight);
          mimics.push_back(name + " = " + num(multiplier) + " * " + phiName);
        }
      } else if (st.moves()) {
        const auto ia = static_cast<std::size_t>(st.index[0]);
        const auto ib = static_cast<std::size_t>(st.index[1]);
        const std::string& an = m.virtualNames()[static_cast<std::size_t>(phiOffset) + ia];
        const std::string& bn = m.virtualNames()[static_cast<std::size_t>(phiOffset) + ib];
        name = e.name() + std::string(kUrdfTwistSuffix);
        type = "revolute";
        for (const JointVector& smp : samples)
          limit.add(twistOf(smp[st.index[0]], smp[st.index[1]]).tau);
        notExpressible.push_back(name + " = 2 atan(tan(" + an + "/2) tan(" + bn +
                                 "/2)): not linear, so not a mimic joint; it is a joint of its "
                                 "own, and whoever sets the joints sets it from " +
                                 an + " and " + bn);
      } else {
        name = e.name() + "_fixed" + (stepCount == 1 ? std::string() : std::to_string(s + 1));
      }
      body << "  <joint name=\"" << xmlEscaped(name) << "\" type=\"" << type << "\">\n"
           << "    <parent link=\"" << xmlEscaped(parent) << "\"/>\n    <child link=\""
           << xmlEscaped(child) << "\"/>\n    " << originXml(origin) << "\n";
      if (type != "fixed") {
        body << "    <axis xyz=\"" << num(axis.x()) << " " << num(axis.y()) << " " << num(axis.z())
             << "\"/>\n    <limit lower=\"" << num(limit.min) << "\" upper=\"" << num(limit.max)
             << "\" effort=\"0\" velocity=\"0\"/>\n"
             << extra;
      }
      body << "  </joint>\n";
      parent = child;
      parentVisuals = visuals[static_cast<std::size_t>(s) + 1];
      if (s + 1 < stepCount) drawn += writeLink(body, parent, parentVisuals);
    }
  }
  drawn += writeLink(body, parent, parentVisuals);
  body << "  <joint name=\"tool\" type=\"fixed\">\n    <parent link=\"" << xmlEscaped(parent)
       << "\"/>\n    <child link=\"" << kUrdfToolLink << "\"/>\n    " << originXml(m.tool())
       << "\n  </joint>\n  <link name=\"" << kUrdfToolLink << "\"/>\n";

  std::ostringstream xml;
  writeHeader(xml, m, model, {mimics, notExpressible, omitted, drawn});
  xml << "-->\n<robot name=\"" << xmlEscaped(m.name()) << "\">\n"
      << "  <material name=\"rigid\"><color rgba=\"0.6 0.6 0.65 1\"/></material>\n"
      << "  <material name=\"node\"><color rgba=\"0.3 0.3 0.35 1\"/></material>\n"
      << "  <material name=\"actuator\"><color rgba=\"0.9 0.55 0.1 1\"/></material>\n"
      << body.str() << "</robot>\n";
  return xml.str();
}

}  // namespace vgt
