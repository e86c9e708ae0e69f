// libFuzzer harness of the program parser (vgt::parseProgram), against the SERS description
// (the program format checks joint counts and limits against a manipulator).
#include "fuzz_support.hpp"

#include "vgt/config.hpp"
#include "vgt/runtime/program.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vgt;
  static const std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  const std::string text(reinterpret_cast<const char*>(data), size);
  Program p;
  try {
    p = parseProgram(text, fuzz::kSource, *m);
  } catch (const ProgramError& e) {
    fuzz::checkRefusal(e);
    return 0;
  } catch (const std::exception& e) {
    fuzz::finding("undocumented exception", e.what());
  }
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
    const Waypoint& w = p.waypoints[i];
    fuzz::check(w.speed >= kMinWaypointSpeed && w.speed <= 1.0, "speed out of range");
    fuzz::check(w.dwell >= 0.0 && w.dwell <= kMaxDwell, "dwell out of range");
    const MoveTarget t = p.target(i);
    if (w.realJoints) {
      for (int k = 0; k < m->realDof(); ++k)
        fuzz::check((*w.realJoints)[k] >= m->realMin()[k] - 1e-9 &&
                        (*w.realJoints)[k] <= m->realMax()[k] + 1e-9,
                    "real joint outside its limits");
    }
    if (t.kind != MoveTarget::Kind::Cartesian)
      fuzz::check(t.joints.allFinite(), "a non-finite joint target");
  }
  // What was read is written back and read again to the same program.
  const Program again = parseProgram(serializeProgram(p, *m), fuzz::kSource, *m);
  fuzz::check(again.waypoints.size() == p.waypoints.size(),
              "round trip changed the waypoint count");
  return 0;
}
