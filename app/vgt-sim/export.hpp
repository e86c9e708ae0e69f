#pragma once
// `vgt-sim export FILE.mcap --csv DIR`: a session recording (docs/recording.md) as one CSV
// file per channel, for a spreadsheet or a plotting script.
namespace vgt::cli {

extern const char* const kExportUsage;

// argv[0] is "export". Returns the exit status; errors name the file and the reason.
int runExport(int argc, char** argv);

}  // namespace vgt::cli
