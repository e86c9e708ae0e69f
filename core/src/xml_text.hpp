#pragma once
// Inside the core only: text made safe for an XML attribute or element (the URDF export, the
// DDS configurations), the five characters XML reserves replaced by their entities.
#include <string>
#include <string_view>

namespace vgt {

inline std::string xmlEscaped(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace vgt
