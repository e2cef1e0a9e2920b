// The --server variants of import, export, stats, forget and query: the same commands against a
// running bblib server through the C++ client (clients/cpp), for libraries a server holds.
// Files are read and resolved here (paper YAML with its state and topology files), then sent as
// one library document, so an import over HTTP means exactly what a local one does.
#include <cstdio>

#include "clients/cli/cli_common.h"
#include "clients/cpp/client.h"
#include "protocol/import.h"
#include "protocol/library_document.h"
#include "protocol/paper_export.h"
#include "protocol/query_json.h"
#include "query/answer_table.h"

namespace bblib::cli {
namespace {

Result<std::unique_ptr<client::Client>> Connect(const DbOptions& db) {
  client::ClientOptions options;
  options.url = db.server;
  options.token = db.token;
  return client::Client::Create(options);
}

// Every evaluation of a case base, page by page.
Result<std::vector<EvaluationRecord>> AllEvaluations(client::Client& c, const std::string& cb,
                                                     const Schema& schema,
                                                     const std::string& setup) {
  std::vector<EvaluationRecord> all;
  client::EvaluationFilter filter;
  filter.setup = setup;
  filter.limit = 10000;
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(client::EvaluationPage page, c.ListEvaluations(cb, schema, filter));
    for (auto& e : page.evaluations) all.push_back(std::move(e));
    if (page.next_offset < 0) break;
    filter.offset = page.next_offset;
  }
  return all;
}

}  // namespace

int RunRemoteStats(const StatsOptions& options) {
  auto c = Connect(options.db);
  if (!c.ok()) return Fail(c.status());
  auto health = (*c)->GetHealth();
  if (!health.ok()) return Fail(health.status());
  auto schema = (*c)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  Counts counts;
  for (const auto& info : health->casebases) {
    if (info.name == options.casebase) counts = info.counts;
  }
  auto evaluations = AllEvaluations(**c, options.casebase, *schema, options.setup);
  if (!evaluations.ok()) return Fail(evaluations.status());
  PrintStats(health->uuid, *schema, counts, *evaluations, options);
  return 0;
}

int RunRemoteImport(const ImportOptions& options) {
  auto c = Connect(options.db);
  if (!c.ok()) return Fail(c.status());
  auto schema = (*c)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  bblib::ImportOptions import_options;
  import_options.source = options.source;
  auto content = ImportFiles(options.files, *schema, import_options);
  if (!content.ok()) return Fail(content.status());
  auto report = (*c)->Import(options.casebase,
                             EncodeLibraryDocument(*content, DocumentFormat::kJson));
  if (!report.ok()) return Fail(report.status());
  PrintImportReport(options, " on " + options.db.server, *report);
  return 0;
}

int RunRemoteExport(const ExportOptions& options) {
  auto c = Connect(options.db);
  if (!c.ok()) return Fail(c.status());
  std::string casebase = options.casebase.empty() ? kDefaultCaseBase : options.casebase;
  std::string text;
  if (options.format == "paper") {
    auto schema = (*c)->GetCaseBase(casebase);
    if (!schema.ok()) return Fail(schema.status());
    auto document = (*c)->Export(casebase, client::ExportFormat::kJson);
    if (!document.ok()) return Fail(document.status());
    auto content = DecodeLibraryDocument(*document, options.db.server);
    if (!content.ok()) return Fail(content.status());
    auto evaluations = AllEvaluations(**c, casebase, *schema, "");
    if (!evaluations.ok()) return Fail(evaluations.status());
    if (content->casebases.empty()) return Fail(NotFound("no case base '" + casebase + "'"));
    text = EncodePaperYaml(content->casebases[0], *evaluations);
  } else {
    auto document = (*c)->Export(casebase, options.format == "yaml" ? client::ExportFormat::kYaml
                                                                    : client::ExportFormat::kJson);
    if (!document.ok()) return Fail(document.status());
    text = *document;
  }
  Status written = WriteOutput(options.out, text);
  return written.ok() ? 0 : Fail(written);
}

int RunRemoteForget(const ForgetOptions& options) {
  auto c = Connect(options.db);
  if (!c.ok()) return Fail(c.status());
  auto schema = (*c)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  auto report = (*c)->Forget(options.casebase, *schema, options.source);
  if (!report.ok()) return Fail(report.status());
  std::printf(
      "forgot source %s in %s on %s: %lld experiences and %lld imported evaluations removed, "
      "%lld evaluations recomputed, %lld left empty and removed\n",
      options.source.c_str(), options.casebase.c_str(), options.db.server.c_str(),
      static_cast<long long>(report->experiences_removed),
      static_cast<long long>(report->aggregates_removed),
      static_cast<long long>(report->evaluations_recomputed),
      static_cast<long long>(report->evaluations_removed));
  return 0;
}

int RunRemoteQuery(const QueryOptions& options) {
  auto body = ReadInput(options.json_file);
  if (!body.ok()) return Fail(body.status());
  auto c = Connect(options.db);
  if (!c.ok()) return Fail(c.status());
  auto schema = (*c)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  auto request = DecodeQuery(*body, *schema);
  if (!request.ok()) return Fail(request.status().Prefixed(options.json_file));
  auto answer = (*c)->Query(options.casebase, *schema, *request);
  if (!answer.ok()) return Fail(answer.status());
  std::string out = options.table ? query::RenderAnswerTable(*answer, *schema)
                                  : EncodeAnswer(*answer, *schema) + "\n";
  std::fputs(out.c_str(), stdout);
  return 0;
}

}  // namespace bblib::cli
