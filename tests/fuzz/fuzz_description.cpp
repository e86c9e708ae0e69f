// libFuzzer harness of the manipulator description parser (vgt::parseManipulator).
#include "fuzz_support.hpp"

#include "vgt/config.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vgt;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::unique_ptr<Manipulator> m;
  try {
    m = parseManipulator(text, fuzz::kSource);
  } catch (const ConfigError& e) {
    fuzz::checkRefusal(e);
    return 0;
  } catch (const std::exception& e) {
    fuzz::finding("undocumented exception", e.what());
  }
  // A description that loads is one the rest of the program can trust.
  fuzz::check(m != nullptr, "no manipulator and no error");
  fuzz::check(m->realDof() > 0 && m->virtualDof() > 0, "a manipulator without joints");
  for (int k = 0; k < m->realDof(); ++k) {
    const double lo = m->realMin()[k], hi = m->realMax()[k];
    fuzz::check(std::isfinite(lo) && std::isfinite(hi) && lo < hi, "real limits not a finite range",
                m->realNames()[static_cast<std::size_t>(k)]);
    if (m->realIsAngle(k))
      fuzz::check(std::abs(lo) <= degToRad(kMaxAngleDeg) + 1e-12 &&
                      std::abs(hi) <= degToRad(kMaxAngleDeg) + 1e-12,
                  "angle limit beyond one turn");
    else
      fuzz::check(std::abs(lo) <= kMaxLength && std::abs(hi) <= kMaxLength,
                  "length limit beyond kMaxLength");
  }
  if (m->startReal) {
    for (int k = 0; k < m->realDof(); ++k)
      fuzz::check((*m->startReal)[k] >= m->realMin()[k] - 1e-9 &&
                      (*m->startReal)[k] <= m->realMax()[k] + 1e-9,
                  "start outside the limits");
  }
  return 0;
}
