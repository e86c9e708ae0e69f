#include "export.hpp"

#include "cli.hpp"

#include "vgt/atomic_file.hpp"
#include "vgt/recording/session_recording.hpp"

#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace vgt::cli {

const char* const kExportUsage =
    "usage: vgt-sim export FILE.mcap --csv DIR\n"
    "One CSV per channel of a session recording into DIR (made if missing): joints.csv,\n"
    "pose.csv, status.csv, commands.csv, events.csv, loop.csv. The first column is the log\n"
    "time, s; the others are the message's JSON fields flattened with '.' (joints by name:\n"
    "phi.theta1, real_commanded.L11, ...). Values in the recording's units: in, rad, s.\n"
    "Each file is written whole or not at all.";

namespace {

using nlohmann::json;

// The joint names of the joints channel's metadata ("virtual_names", "real_names").
std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

struct Table {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<std::string>> rows;

  std::size_t column(const std::string& name) {
    const auto it = index.find(name);
    if (it != index.end()) return it->second;
    columns.push_back(name);
    return index[name] = columns.size() - 1;
  }
};

std::string cell(const json& v) {
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  if (v.is_null()) return "";
  return v.dump();
}

// Objects by key, arrays by index or, where the channel names its joints, by joint name.
void flatten(const json& v, const std::string& name,
             const std::map<std::string, std::vector<std::string>>& names, Table& t,
             std::vector<std::string>& row) {
  if (v.is_object()) {
    for (const auto& [k, x] : v.items())
      flatten(x, name.empty() ? k : name + "." + k, names, t, row);
    return;
  }
  if (v.is_array()) {
    const auto n = names.find(name);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string key =
          n != names.end() && i < n->second.size() ? n->second[i] : std::to_string(i);
      flatten(v[i], name + "." + key, names, t, row);
    }
    return;
  }
  const std::size_t c = t.column(name);
  if (row.size() <= c) row.resize(c + 1);
  row[c] = cell(v);
}

}  // namespace

int runExport(int argc, char** argv) {
  std::string file, dir;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "-h" || arg == "--help") {
      std::cout << kExportUsage << "\n";
      return 0;
    }
    if (arg == "--csv") {
      if (a + 1 >= argc) throw UsageError("missing value for --csv");
      dir = argv[++a];
    } else if (arg.rfind("--", 0) == 0) {
      throw UsageError("unknown option " + arg + " for export (try vgt-sim export --help)");
    } else if (file.empty()) {
      file = arg;
    } else {
      throw UsageError("export takes one recording, found a second: " + arg);
    }
  }
  if (file.empty()) throw UsageError("missing the recording (vgt-sim export FILE.mcap --csv DIR)");
  if (dir.empty()) throw UsageError("missing --csv DIR");

  const Result<SessionRecording> opened = SessionRecording::open(file);
  if (!opened) {
    std::cerr << "vgt-sim export: " << opened.error() << "\n";
    return 1;
  }
  const mcap::McapReader& r = opened->file();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "vgt-sim export: " << dir << ": cannot create the directory: " << ec.message()
              << "\n";
    return 1;
  }
  std::map<std::uint16_t, Table> tables;
  std::map<std::uint16_t, std::map<std::string, std::vector<std::string>>> jointNames;
  for (const mcap::Channel& c : r.channels()) {
    tables[c.id].column("log_time");
    auto& names = jointNames[c.id];
    if (const auto v = c.metadata.find("virtual_names"); v != c.metadata.end())
      names["phi"] = split(v->second);
    if (const auto l = c.metadata.find("real_names"); l != c.metadata.end())
      names["real_commanded"] = names["real_measured"] = split(l->second);
  }
  std::string error;
  const Result<> read = r.readMessages([&](const mcap::Message& m) {
    const json j = json::parse(m.data, nullptr, false);
    if (j.is_discarded()) {
      error = file + ": message " + std::to_string(m.sequence) + " of channel " +
              std::to_string(m.channelId) + ": not JSON";
      return false;
    }
    Table& t = tables[m.channelId];
    std::vector<std::string> row;
    char time[32];
    std::snprintf(time, sizeof time, "%.9f", static_cast<double>(m.logTime) * 1e-9);
    row.emplace_back(time);
    flatten(j, "", jointNames[m.channelId], t, row);
    t.rows.push_back(std::move(row));
    return true;
  });
  if (!read) error = read.error();
  if (!error.empty()) {
    std::cerr << "vgt-sim export: " << error << "\n";
    return 1;
  }
  for (const mcap::Channel& c : r.channels()) {
    const Table& t = tables[c.id];
    std::string name = c.topic.rfind("/vgt/", 0) == 0 ? c.topic.substr(5) : c.topic;
    for (char& ch : name)
      if (ch == '/') ch = '_';
    std::string text;
    for (std::size_t i = 0; i < t.columns.size(); ++i) text += (i ? "," : "") + t.columns[i];
    text += "\n";
    for (const auto& row : t.rows) {
      for (std::size_t i = 0; i < t.columns.size(); ++i) {
        if (i) text += ",";
        if (i < row.size()) text += row[i];
      }
      text += "\n";
    }
    const std::string path = dir + "/" + name + ".csv";
    if (const Result<> saved = saveFileAtomically(path, text); !saved) {
      std::cerr << "vgt-sim export: " << saved.error() << "\n";
      return 1;
    }
    std::cout << path << ": " << t.rows.size() << " rows\n";
  }
  if (opened->truncated())
    std::cerr << "vgt-sim export: " << file
              << ": the recording was cut short; exported up to its last complete chunk\n";
  return 0;
}

}  // namespace vgt::cli
