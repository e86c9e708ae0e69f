#pragma once
// Reading JSON documents with errors that name the source, the JSON pointer of the field at
// fault and the reason (vgt::ConfigError). Private to the core's sources: nlohmann-json is not
// part of the installed interface.
#include "vgt/config.hpp"
#include "vgt/input_file.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace vgt::detail {

using nlohmann::json;

// Walks a JSON document and raises ConfigError with the JSON pointer of the node at fault.
class JsonReader {
 public:
  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  // The document, or a ConfigError with the line and column of a syntax error, or with the
  // JSON pointer of a number too large for a double (nlohmann's out_of_range.406, which would
  // otherwise reach the user raw).
  json parse(const std::string& text) const {
    try {
      return json::parse(text);
    } catch (const json::parse_error& e) {
      std::string what = e.what();
      const auto pos = what.find("syntax error");
      fail("", "JSON syntax error at " + lineColumn(text, e.byte > 0 ? e.byte - 1 : 0) + ": " +
                   (pos == std::string::npos ? what : what.substr(pos)));
    } catch (const json::out_of_range&) {
      const Where w = whereParsingFails(text);
      fail(w.pointer, "number out of range (larger than a double) at " +
                          lineColumn(text, w.byte > 0 ? w.byte - 1 : 0));
    } catch (const json::exception&) {
      const Where w = whereParsingFails(text);
      fail(w.pointer, "not readable as JSON at " + lineColumn(text, w.byte > 0 ? w.byte - 1 : 0));
    }
  }

  struct Where {
    std::string pointer;
    std::size_t byte = 0;
  };

  // Where the parser gives up, as a JSON pointer: a second pass with a SAX handler that keeps
  // the path of the value being read. Only run after a failure.
  static Where whereParsingFails(const std::string& text) {
    struct PathSax {
      struct Frame {
        bool array;
        std::size_t index;
        std::string key;
      };
      std::vector<Frame> stack;
      Where where;
      void done() {
        if (!stack.empty() && stack.back().array) ++stack.back().index;
      }
      bool value() {
        done();
        return true;
      }
      bool null() { return value(); }
      bool boolean(bool) { return value(); }
      bool number_integer(json::number_integer_t) { return value(); }
      bool number_unsigned(json::number_unsigned_t) { return value(); }
      bool number_float(json::number_float_t, const json::string_t&) { return value(); }
      bool string(json::string_t&) { return value(); }
      bool binary(json::binary_t&) { return value(); }
      bool start_object(std::size_t) {
        stack.push_back({false, 0, {}});
        return true;
      }
      bool key(json::string_t& k) {
        stack.back().key = k;
        return true;
      }
      bool end_object() {
        stack.pop_back();
        return value();
      }
      bool start_array(std::size_t) {
        stack.push_back({true, 0, {}});
        return true;
      }
      bool end_array() {
        stack.pop_back();
        return value();
      }
      bool parse_error(std::size_t byte, const std::string&, const nlohmann::detail::exception&) {
        where.byte = byte;
        for (const Frame& f : stack) {
          where.pointer.push_back('/');
          where.pointer.append(f.array ? std::to_string(f.index) : escapePointer(f.key));
        }
        return false;
      }
    } sax;
    json::sax_parse(text, &sax);
    return sax.where;
  }

  // A key as a JSON pointer token (RFC 6901): ~ and / escaped.
  static std::string escapePointer(const std::string& key) {
    std::string out;
    for (char c : key) {
      if (c == '~')
        out += "~0";
      else if (c == '/')
        out += "~1";
      else
        out += c;
    }
    return out;
  }

  // The document's "version": an integer equal to `expected`. Compared as the number written,
  // not after a conversion to int, which would read 4294967297 as 1.
  void version(const json& doc, int expected,
               const char* reads = "this program reads version ") const {
    const json& v = member(doc, "", "version");
    if (!v.is_number_integer())
      fail("/version", std::string("expected an integer, found ") + typeName(v));
    const bool same = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() == static_cast<std::uint64_t>(expected)
                          : v.get<std::int64_t>() == static_cast<std::int64_t>(expected);
    if (!same)
      fail("/version",
           "unsupported version " + v.dump() + " (" + reads + std::to_string(expected) + ")");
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

  double optionalNumber(const json& obj, const std::string& path, const char* key,
                        double fallback) const {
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

  // A number in [lo, hi]; `unit` follows the number in the message ("in", "deg").
  double inRange(const json& v, const std::string& path, double lo, double hi,
                 const char* unit) const {
    const double d = number(v, path);
    if (!(d >= lo && d <= hi))
      fail(path, "must lie in [" + fmt(lo) + ", " + fmt(hi) + "] " + unit + ", found " + fmt(d));
    return d;
  }
  double inRange(const json& obj, const std::string& path, const char* key, double lo, double hi,
                 const char* unit) const {
    return inRange(member(obj, path, key), path + "/" + key, lo, hi, unit);
  }
  // A length or a distance of a cell: positive and at most kMaxLength.
  double length(const json& obj, const std::string& path, const char* key) const {
    const double d = positive(obj, path, key);
    if (d > kMaxLength)
      fail(path + "/" + key, "must not exceed " + fmt(kMaxLength) + " in, found " + fmt(d));
    return d;
  }

  std::string string(const json& obj, const std::string& path, const char* key) const {
    const json& v = member(obj, path, key);
    if (!v.is_string())
      fail(path + "/" + key, std::string("expected a string, found ") + typeName(v));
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

  // vector3 with every component in [-bound, bound] (positions within kMaxLength, angles
  // within kMaxAngleDeg).
  Eigen::Vector3d vector3(const json& obj, const std::string& path, const char* key, double bound,
                          const char* unit) const {
    const Eigen::Vector3d v = vector3(obj, path, key);
    for (int k = 0; k < 3; ++k)
      if (std::abs(v[k]) > bound)
        fail(path + "/" + key + "/" + std::to_string(k), "must lie in [" + fmt(-bound) + ", " +
                                                             fmt(bound) + "] " + unit + ", found " +
                                                             fmt(v[k]));
    return v;
  }

  void onlyKeys(const json& obj, const std::string& path,
                std::initializer_list<const char*> keys) const {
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
    if (u.contains("length") && u.at("length") != "in")
      fail("/units/length", "only \"in\" (inches) is supported");
    if (u.contains("angle") && u.at("angle") != "deg")
      fail("/units/angle", "only \"deg\" (degrees) is supported");
  }

  static std::string fmt(double d) {
    std::ostringstream s;
    s << d;
    return s.str();
  }

 private:
  std::string source_;
};

// The whole file (a regular file within kMaxInputFileBytes), or a ConfigError naming it.
inline std::string readTextFile(const std::string& path) {
  InputFile f = readInputFile(path);
  if (!f.ok()) throw ConfigError(path, "", f.error);
  return std::move(f.text);
}

}  // namespace vgt::detail
