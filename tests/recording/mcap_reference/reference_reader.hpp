#pragma once
// Runs the MCAP project's reference reader (summarize.mjs on @mcap/core) on a file and returns
// what it found as JSON. For a test target set up with vgt_use_mcap_reference() in
// tests/recording/CMakeLists.txt, whose tests require the ctest fixture "mcap_reference".
//
//   VGT_REQUIRE_MCAP_REFERENCE();  // skips the test when node/npm were not found
//   const auto summary = vgt::mcap::reference::summarize(path, {.messages = true});
//   ASSERT_TRUE(summary.ok()) << summary.error();
//   (*summary)["channels"], ["messageCounts"], ["messages"], ... (see summarize.mjs)
#include "vgt/result.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace vgt::mcap::reference {

inline bool available() {
#ifdef VGT_MCAP_REFERENCE_DIR
  return true;
#else
  return false;
#endif
}

// gtest: skips the calling test when the reference reader is not configured.
#define VGT_REQUIRE_MCAP_REFERENCE()                                                          \
  do {                                                                                        \
    if (!::vgt::mcap::reference::available())                                                 \
      GTEST_SKIP() << "the MCAP reference reader needs node and npm (not found at configure " \
                      "time): install nodejs and npm and configure again";                    \
  } while (false)

struct Options {
  bool messages = false;  // every message with its data decoded as JSON
  bool stream = false;    // the streaming reader even for a complete file
};

inline std::string shellQuoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The reference reader's summary of `path`, or its refusal (its stderr) as the error.
inline Result<nlohmann::json> summarize(const std::string& path, Options options = {}) {
#ifdef VGT_MCAP_REFERENCE_DIR
  const std::string errFile = path + ".reference-stderr";
  const std::string cmd = shellQuoted(VGT_NODE_EXECUTABLE) + " " +
                          shellQuoted(std::string(VGT_MCAP_REFERENCE_DIR) + "/summarize.mjs") +
                          " " + shellQuoted(path) + (options.messages ? " --messages" : "") +
                          (options.stream ? " --stream" : "") + " 2>" + shellQuoted(errFile);
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return fail("cannot run the MCAP reference reader: " + cmd);
  std::string out;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = ::pclose(p);
  std::stringstream err;
  err << std::ifstream(errFile).rdbuf();
  ::unlink(errFile.c_str());
  if (status != 0 || out.empty())
    return fail("the MCAP reference reader refused " + path + " (exit status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + err.str());
  try {
    return nlohmann::json::parse(out);
  } catch (const std::exception& e) {
    return fail("the MCAP reference reader's output is not JSON: " + std::string(e.what()));
  }
#else
  (void)options;
  return fail("the MCAP reference reader is not configured (node/npm not found): " + path);
#endif
}

}  // namespace vgt::mcap::reference
