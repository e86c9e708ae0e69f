#pragma once
// Reading JSON documents with errors that name the source, the JSON pointer of the field at
// fault and the reason (vgt::ConfigError). Private to the core's sources: nlohmann-json is not
// part of the installed interface.
#include "vgt/config.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>

namespace vgt::detail {

using nlohmann::json;

// Walks a JSON document and raises ConfigError with the JSON pointer of the node at fault.
class JsonReader {
 public:
  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  // The document, or a ConfigError with the line and column of a syntax error.
  json parse(const std::string& text) const {
    try {
      return json::parse(text);
    } catch (const json::parse_error& e) {
      std::string what = e.what();
      const auto pos = what.find("syntax error");
      fail("", "JSON syntax error at " + lineColumn(text, e.byte > 0 ? e.byte - 1 : 0) + ": " +
                   (pos == std::string::npos ? what : what.substr(pos)));
    }
  }

  static std::string lineColumn(const std::string& text, std::size_t byte) {
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(col);
  }

  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw ConfigError(source_, path, reason);
  }

  const json& member(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) fail(path + "/" + key, "required field is missing");
    return obj.at(key);
  }

  static const char* typeName(const json& v) { return v.type_name(); }

  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, std::string("expected a number, found ") + typeName(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "expected a finite number");
    return d;
  }

  double number(const json& obj, const std::string& path, const char* key) const {
    return number(member(obj, path, key), path + "/" + key);
  }

  double optionalNumber(const json& obj, const std::string& path, const char* key, double fallback) const {
    return obj.contains(key) ? number(obj.at(key), path + "/" + key) : fallback;
  }

  double positive(const json& obj, const std::string& path, const char* key) const {
    const double d = number(obj, path, key);
    if (!(d > 0.0)) fail(path + "/" + key, "must be positive, found " + fmt(d));
    return d;
  }

  double nonNegative(const json& obj, const std::string& path, const char* key) const {
    const double d = number(obj, path, key);
    if (d < 0.0) fail(path + "/" + key, "must not be negative, found " + fmt(d));
    return d;
  }

  std::string string(const json& obj, const std::string& path, const char* key) const {
    const json& v = member(obj, path, key);
    if (!v.is_string()) fail(path + "/" + key, std::string("expected a string, found ") + typeName(v));
    return v.get<std::string>();
  }

  const json& object(const json& v, const std::string& path) const {
    if (!v.is_object()) fail(path, std::string("expected an object, found ") + typeName(v));
    return v;
  }

  const json& array(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, std::string("expected an array, found ") + typeName(v));
    return v;
  }

  Eigen::Vector3d vector3(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) return Eigen::Vector3d::Zero();
    const std::string p = path + "/" + key;
    const json& v = array(obj.at(key), p);
    if (v.size() != 3) fail(p, "expected 3 numbers, found " + std::to_string(v.size()));
    return {number(v[0], p + "/0"), number(v[1], p + "/1"), number(v[2], p + "/2")};
  }

  void onlyKeys(const json& obj, const std::string& path, std::initializer_list<const char*> keys) const {
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
        fail(path + "/" + it.key(), "unknown field (expected one of: " + list + ")");
      }
    }
  }

  // The optional "units" object of a document: this program reads inches and degrees only.
  void inchesAndDegrees(const json& doc) const {
    if (!doc.contains("units")) return;
    const json& u = object(doc.at("units"), "/units");
    onlyKeys(u, "/units", {"length", "angle"});
    if (u.contains("length") && u.at("length") != "in") fail("/units/length", "only \"in\" (inches) is supported");
    if (u.contains("angle") && u.at("angle") != "deg") fail("/units/angle", "only \"deg\" (degrees) is supported");
  }

  static std::string fmt(double d) {
    std::ostringstream s;
    s << d;
    return s.str();
  }

 private:
  std::string source_;
};

// The whole file, or a ConfigError naming it.
inline std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace vgt::detail
