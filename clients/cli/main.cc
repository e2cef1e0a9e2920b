// `bblib`: the command-line tool on library files (SPEC section 7). The only file that
// includes CLI11; every command is a function in commands.h.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <thread>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "clients/cli/commands.h"
#include "server/serve.h"

namespace {

using bblib::cli::DbOptions;

void AddDb(CLI::App* app, DbOptions* db, bool with_sync = true) {
  app->add_option("--db", db->db, "library file")->capture_default_str();
  if (with_sync) {
    app->add_option("--sync", db->sync, "SQLite synchronous mode: full (power-loss safe) or normal")
        ->check(CLI::IsMember({"full", "normal"}))
        ->capture_default_str();
  }
}

// --server URL and --token for the commands that can also talk to a running server.
void AddServer(CLI::App* app, DbOptions* db) {
  app->add_option("--server", db->server,
                  "a running bblib server's URL (http://host:port) instead of --db");
  app->add_option("--token", db->token, "bearer token for --server");
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = bblib::cli;
  CLI::App app{"bblib: the behavior library of walking robots (stores behaviors, the contexts "
               "they were tried in and how they performed; merges, queries and reports)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "bblib 0.1.0");
  int code = 0;

  cli::InitOptions init;
  auto* c_init = app.add_subcommand("init", "create a library with a case base");
  AddDb(c_init, &init.db);
  c_init->add_option("--schema", init.schema,
                     "case base schema (JSON or YAML); default: the reference case base hexapod");
  c_init->callback([&] { code = cli::RunInit(init); });

  cli::ImportOptions import;
  auto* c_import = app.add_subcommand(
      "import", "import paper YAML, bblib library documents (JSON/YAML) and Bagel graphs");
  AddDb(c_import, &import.db);
  AddServer(c_import, &import.db);
  c_import->add_option("--casebase", import.casebase, "case base")->capture_default_str();
  c_import->add_option("--source", import.source,
                       "source tag of imported evaluations (default: the file's stem)");
  c_import->add_option("files", import.files, "files to import")->required();
  c_import->callback([&] { code = cli::RunImport(import); });

  cli::ExportOptions export_options;
  auto* c_export = app.add_subcommand("export", "export a library (deterministic output)");
  AddDb(c_export, &export_options.db, false);
  AddServer(c_export, &export_options.db);
  c_export->add_option("--casebase", export_options.casebase,
                       "case base (default: all for json/yaml, hexapod for paper)");
  c_export->add_option("--format", export_options.format, "json, yaml or paper")
      ->check(CLI::IsMember({"json", "yaml", "paper"}))
      ->capture_default_str();
  c_export->add_option("--out", export_options.out, "output file (default: stdout)");
  c_export->callback([&] { code = cli::RunExport(export_options); });

  cli::MergeOptions merge;
  auto* c_merge = app.add_subcommand(
      "merge", "merge libraries into OUT exactly and idempotently; prints the sizes");
  c_merge->add_option("--into", merge.into, "the library to merge into (new or existing)")
      ->required();
  c_merge->add_option("--sync", merge.sync, "full or normal")
      ->check(CLI::IsMember({"full", "normal"}));
  c_merge->add_option("inputs", merge.inputs, "libraries to merge (opened read-only)")
      ->required();
  c_merge->callback([&] { code = cli::RunMerge(merge); });

  cli::StatsOptions stats;
  auto* c_stats = app.add_subcommand("stats", "maturity statistics of a case base");
  AddDb(c_stats, &stats.db, false);
  AddServer(c_stats, &stats.db);
  c_stats->add_option("--casebase", stats.casebase, "case base")->capture_default_str();
  c_stats->add_option("--setup", stats.setup, "only evaluations of this setup (sim admits sim:*)");
  c_stats->add_option("--source", stats.source, "only contributions of this source");
  c_stats->add_flag("--json", stats.json, "print JSON");
  c_stats->add_option("--min-n", stats.min_n, "confidence: count evaluations with n below it")
      ->capture_default_str();
  c_stats->add_option("--top", stats.top, "most visited contexts to list")->capture_default_str();
  c_stats->add_option("--compare", stats.compare, "a second library FILE, side by side");
  c_stats->add_option("--compare-source", stats.compare_source,
                      "a second source of the same library, side by side");
  c_stats->callback([&] { code = cli::RunStats(stats); });

  cli::PlotOptions plot;
  auto* c_plot = app.add_subcommand("plot", "SVG plots of a case base's maturity");
  AddDb(c_plot, &plot.db, false);
  c_plot->add_option("--casebase", plot.casebase, "case base")->capture_default_str();
  c_plot->add_option("--out", plot.out, "output directory")->required();
  c_plot->add_option("--setup", plot.setup, "only evaluations of this setup");
  c_plot->add_option("--source", plot.source, "only contributions of this source");
  c_plot->add_option("--heatmap", plot.heatmap,
                     "two state features for the coverage heatmap: X,Y (default: the first two)");
  c_plot->callback([&] { code = cli::RunPlot(plot); });

  cli::ForgetOptions forget;
  auto* c_forget = app.add_subcommand(
      "forget", "remove a source's contributions and recompute the evaluations they touched");
  AddDb(c_forget, &forget.db);
  AddServer(c_forget, &forget.db);
  c_forget->add_option("--casebase", forget.casebase, "case base")->capture_default_str();
  c_forget->add_option("--source", forget.source, "operator or run name")->required();
  c_forget->callback([&] { code = cli::RunForget(forget); });

  auto* c_schema = app.add_subcommand("schema", "change a case base's schema");
  c_schema->require_subcommand(1);
  cli::AddFeatureOptions feature;
  auto* c_add = c_schema->add_subcommand(
      "add-feature", "add a state or performance feature (existing ones never change)");
  AddDb(c_add, &feature.db);
  c_add->add_option("--casebase", feature.casebase, "case base")->capture_default_str();
  c_add->add_option("--role", feature.role, "state or performance")
      ->required()
      ->check(CLI::IsMember({"state", "performance"}));
  c_add->add_option("--name", feature.name, "feature name")->required();
  c_add->add_option("--unit", feature.unit, "unit")->required();
  c_add->add_option("--min", feature.min, "range minimum")->required();
  c_add->add_option("--max", feature.max, "range maximum")->required();
  c_add->add_option("--step", feature.step, "discretization step (state features)");
  c_add->add_option("--weight", feature.weight, "default weight (state features)")
      ->capture_default_str();
  c_add->add_option("--kind", feature.kind, "action or meta (performance features)")
      ->check(CLI::IsMember({"action", "meta"}))
      ->capture_default_str();
  c_add->add_option("--optimum", feature.optimum, "min or max (meta features)")
      ->check(CLI::IsMember({"min", "max"}));
  c_add->add_option("--alias", feature.aliases, "another name of the feature");
  c_add->callback([&] { code = cli::RunAddFeature(feature); });

  cli::BackupOptions backup;
  auto* c_backup = app.add_subcommand(
      "backup", "consistent copy of a library (SQLite online backup; works while a server runs)");
  c_backup->add_option("--db", backup.db, "library file")->capture_default_str();
  c_backup->add_option("--out", backup.out, "the copy")->required();
  c_backup->callback([&] { code = cli::RunBackup(backup); });

  cli::QueryOptions query;
  auto* c_query = app.add_subcommand(
      "query", "case-based reasoning: which configuration to run in a context for a task");
  AddDb(c_query, &query.db, false);
  AddServer(c_query, &query.db);
  c_query->add_option("--casebase", query.casebase, "case base")->capture_default_str();
  c_query->add_option("--json", query.json_file, "the query body (SPEC section 5), - for stdin")
      ->required();
  c_query->add_flag("--table", query.table, "print a readable table instead of JSON");
  c_query->callback([&] { code = cli::RunQuery(query); });

  cli::CheckGraphOptions check;
  auto* c_check = app.add_subcommand(
      "check-graph", "interval analysis of a Bagel graph: output ranges and singularities");
  c_check->add_option("file", check.file, "Bagel graph (YAML)")->required();
  c_check->add_option("--input", check.inputs, "input range NAME=LO:HI (repeatable)");
  c_check->callback([&] { code = cli::RunCheckGraph(check); });

  bblib::ServeOptions serve;
  std::string serve_sync = "full";
  // A few workers per core, at least 8 (each connection holds one while it is open).
  int serve_threads = std::max(8, 4 * static_cast<int>(std::thread::hardware_concurrency()));
  auto* c_serve = app.add_subcommand(
      "serve", "the HTTP/JSON server (SPEC section 5); holds the library while it runs");
  c_serve->add_option("--db", serve.service.db, "library file (created with hexapod when new)")
      ->capture_default_str();
  c_serve->add_option("--host", serve.http.host, "address to bind (non-loopback needs --token)")
      ->capture_default_str();
  c_serve->add_option("--port", serve.http.port, "port (0: chosen by the OS)")
      ->capture_default_str();
  c_serve->add_option("--token", serve.http.token, "bearer token required for writes");
  c_serve->add_option("--read-token", serve.http.read_token, "bearer token required for reads");
  c_serve->add_option("--sync", serve_sync, "full (power-loss safe, default) or normal")
      ->check(CLI::IsMember({"full", "normal"}));
  c_serve->add_flag("--read-only", serve.service.read_only, "refuse every write");
  c_serve->add_option("--threads", serve_threads, "request worker threads")
      ->check(CLI::Range(1, 512))
      ->capture_default_str();
  c_serve->add_option("--request-timeout", serve.http.request_timeout_s,
                      "seconds a request may take to arrive, headers and body (+1 s per MiB); "
                      "slower connections are cut (0: no limit)")
      ->check(CLI::Range(0, 86400))
      ->capture_default_str();
  // The largest body a request may declare (413 from its headers, before the body is read);
  // at most 1 GiB (kMaxBodyCeiling): a larger cap is a mistake, not a use.
  constexpr std::int64_t kMaxBodyCeiling = std::int64_t{1} << 30;
  std::int64_t serve_max_body = static_cast<std::int64_t>(serve.http.body_cap);
  c_serve->add_option("--max-body", serve_max_body,
                      "largest request body in bytes (import: 256 MiB or this if larger)")
      ->check(CLI::Validator(
          [kMaxBodyCeiling](std::string& value) -> std::string {
            std::int64_t bytes = 0;
            const char* end = value.data() + value.size();
            auto [at, error] = std::from_chars(value.data(), end, bytes);
            if (error == std::errc() && at == end && bytes >= 1 && bytes <= kMaxBodyCeiling) {
              return "";
            }
            return "the largest body is a whole number of bytes from 1 to " +
                   std::to_string(kMaxBodyCeiling) + " (1 GiB), not '" + value + "'";
          },
          "BYTES"))
      ->capture_default_str();
  c_serve->add_option("--allow-host", serve.http.allowed_hosts,
                      "another Host header value to accept (behind a proxy)");
  c_serve->add_option("--cors-origin", serve.http.cors_origin,
                      "send CORS headers for this origin (none by default)");
  c_serve->add_option("--port-file", serve.port_file, "write the bound port to this file");
  c_serve->add_flag("!--no-log", serve.http.log_requests, "no per-request log lines");
  int serve_read_connections = 0;
  c_serve->add_option("--read-connections", serve_read_connections,
                      "read-only connections to the library (0: max(2, threads / 2))")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  int serve_follow_ms = 250;
  c_serve->add_option("--follow-ms", serve_follow_ms,
                      "PostgreSQL: how often (ms) to look for other servers' writes (0: never)")
      ->check(CLI::Range(0, 600000))
      ->capture_default_str();
  c_serve->callback([&] {
    serve.service.sync = serve_sync == "normal" ? bblib::SyncMode::kNormal : bblib::SyncMode::kFull;
    serve.http.threads = static_cast<std::size_t>(serve_threads);
    serve.http.body_cap = static_cast<std::size_t>(serve_max_body);
    serve.service.follow_interval = std::chrono::milliseconds(serve_follow_ms);
    serve.service.read_connections = static_cast<std::size_t>(
        serve_read_connections > 0 ? serve_read_connections : std::max(2, serve_threads / 2));
    code = bblib::RunServe(serve);
  });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return code;
}
