#pragma once
// What every parser harness asserts: an input either parses to a valid result or is refused
// with the project's error type, whose message names the source and gives a reason. Anything
// else (another exception, a crash, a sanitizer report, a hang past -timeout) is a finding.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace vgt::fuzz {

// The name the harnesses give their input; every error message must carry it.
inline const std::string kSource = "fuzz-input.json";

[[noreturn]] inline void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "FUZZ FINDING: %s: %s\n", what, detail.c_str());
  std::abort();
}

inline void check(bool ok, const char* what, const std::string& detail = {}) {
  if (!ok) finding(what, detail);
}

// A refusal as documented: the file is the source, the reason is not empty, and the message a
// person sees carries both.
template <typename Error>
void checkRefusal(const Error& e) {
  const std::string what = e.what();
  check(e.file() == kSource, "error names another source", what);
  check(!e.reason().empty(), "error without a reason", what);
  check(what.rfind(kSource + ": ", 0) == 0, "message does not start with the source", what);
  check(e.path().empty() || e.path()[0] == '/', "path is not a JSON pointer", what);
}

}  // namespace vgt::fuzz
