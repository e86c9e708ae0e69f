#pragma once
// Text helpers of the CAN master's operator messages, shared by its source files.

#include <chrono>
#include <sstream>
#include <string>

namespace vgt::can::detail {

inline std::string fixed(double v, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

// Up to three decimals, no trailing zeros: "60.7", "39", "55.5".
inline std::string compact(double v) {
  std::string s = fixed(v, 3);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

inline double msBetween(std::chrono::steady_clock::time_point a,
                        std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace vgt::can::detail
