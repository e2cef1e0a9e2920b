// The `bblib` command-line tool's commands, one function each, independent of the argument
// parser (main.cc holds CLI11). Each returns the process exit code (0 only on success) and
// writes errors to stderr as "bblib: error: ...".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace bblib::cli {

inline constexpr const char* kDefaultCaseBase = "hexapod";

struct DbOptions {
  std::string db = "./bblib.db";
  std::string sync = "full";  // full | normal
  std::string server;         // a bblib server's URL: talk to it instead of opening `db`
  std::string token;          // bearer token for --server
};

struct InitOptions {
  DbOptions db;
  std::string schema;  // SCHEMA.json|.yml; empty: the reference case base
};

struct ImportOptions {
  DbOptions db;
  std::string casebase = kDefaultCaseBase;
  std::string source;  // source tag for imported aggregates; default: the file stem
  std::vector<std::string> files;
};

struct ExportOptions {
  DbOptions db;
  std::string casebase;  // empty: every case base (json, yaml); paper needs one
  std::string format = "json";  // json | yaml | paper
  std::string out;              // empty: stdout
};

struct MergeOptions {
  std::string into;
  std::vector<std::string> inputs;
  std::string sync = "full";
};

struct StatsOptions {
  DbOptions db;
  std::string casebase = kDefaultCaseBase;
  std::string setup;  // filter: a setup (sim admits sim:*), empty for all
  std::string source;  // filter: a source, empty for all
  bool json = false;
  std::int64_t min_n = 5;  // confidence: evaluations with n below it
  std::size_t top = 10;    // most visited contexts listed
  std::string compare;         // a second library, side by side
  std::string compare_source;  // a second source of the same library, side by side
};

struct ForgetOptions {
  DbOptions db;
  std::string casebase = kDefaultCaseBase;
  std::string source;
};

struct AddFeatureOptions {
  DbOptions db;
  std::string casebase = kDefaultCaseBase;
  std::string role;  // state | performance
  std::string name;
  std::string unit;
  double min = 0;
  double max = 1;
  double step = 0;     // state
  double weight = 1;   // state
  std::string kind = "action";  // performance: action | meta
  std::string optimum;          // meta: min | max
  std::vector<std::string> aliases;
};

struct BackupOptions {
  std::string db = "./bblib.db";
  std::string out;
};

struct QueryOptions {
  DbOptions db;
  std::string casebase = kDefaultCaseBase;
  std::string json_file;  // QUERY.json ("-" for stdin)
  bool table = false;
};

struct PlotOptions {
  DbOptions db;
  std::string casebase = kDefaultCaseBase;
  std::string out;
  std::string setup;
  std::string source;
  std::string heatmap;  // "X,Y": two state features
};

struct CheckGraphOptions {
  std::string file;
  std::vector<std::string> inputs;  // NAME=LO:HI
};

int RunInit(const InitOptions& options);
int RunImport(const ImportOptions& options);
int RunExport(const ExportOptions& options);
int RunMerge(const MergeOptions& options);
int RunStats(const StatsOptions& options);
int RunForget(const ForgetOptions& options);
int RunAddFeature(const AddFeatureOptions& options);
int RunBackup(const BackupOptions& options);
int RunQuery(const QueryOptions& options);
int RunCheckGraph(const CheckGraphOptions& options);
int RunPlot(const PlotOptions& options);

// Prints "bblib: error: <status>" to stderr and returns 1.
int Fail(const Status& status);

}  // namespace bblib::cli
