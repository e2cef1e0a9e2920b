// Commands that read or write the wire formats: init (with a schema file), import, export.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "clients/cli/cli_common.h"
#include "protocol/import.h"
#include "protocol/json_codec.h"
#include "protocol/library_document.h"
#include "protocol/paper_export.h"
#include "protocol/schema_file.h"

namespace bblib::cli {
int RunInit(const InitOptions& options) {
  Schema schema = ReferenceHexapodSchema();
  if (!options.schema.empty()) {
    auto loaded = LoadSchemaFile(options.schema);
    if (!loaded.ok()) return Fail(loaded.status());
    schema = std::move(loaded).value();
  }
  bool existed = std::filesystem::exists(options.db.db);
  auto store = OpenForWrite(options.db, /*create=*/true);
  if (!store.ok()) return Fail(store.status());
  auto known = (*store)->GetCaseBase(schema.name);
  if (known.ok()) {
    auto differences = known->Differences(schema);
    if (!differences.empty()) {
      std::string message = options.db.db + " already has case base " + schema.name +
                            " with another schema:";
      for (const auto& d : differences) message += "\n  " + d;
      return Fail(Conflict(message));
    }
    std::printf("%s already holds case base %s (library %s)\n", options.db.db.c_str(),
                schema.name.c_str(), (*store)->uuid().c_str());
    return 0;
  }
  Status created = (*store)->CreateCaseBase(schema);
  if (!created.ok()) return Fail(created);
  std::printf("%s %s with case base %s (library %s)\n", existed ? "updated" : "created",
              options.db.db.c_str(), schema.name.c_str(), (*store)->uuid().c_str());
  return 0;
}

int RunImport(const ImportOptions& options) {
  if (!options.db.server.empty()) return RunRemoteImport(options);
  auto store = OpenForWrite(options.db, /*create=*/false);
  if (!store.ok()) return Fail(store.status());
  auto schema = (*store)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  bblib::ImportOptions import_options;
  import_options.source = options.source;
  auto content = ImportFiles(options.files, *schema, import_options);
  if (!content.ok()) return Fail(content.status());
  auto report = (*store)->Apply(*content);
  if (!report.ok()) return Fail(report.status());
  PrintImportReport(options, "", *report);
  return 0;
}

int RunExport(const ExportOptions& options) {
  if (!options.db.server.empty()) return RunRemoteExport(options);
  auto store = OpenForRead(options.db.db);
  if (!store.ok()) return Fail(store.status());
  std::string text;
  if (options.format == "paper") {
    std::string casebase = options.casebase.empty() ? kDefaultCaseBase : options.casebase;
    auto content = (*store)->Read(casebase);
    if (!content.ok()) return Fail(content.status());
    auto evaluations = (*store)->ListEvaluations(casebase, {});
    if (!evaluations.ok()) return Fail(evaluations.status());
    if (content->casebases.empty()) return Fail(NotFound("no case base '" + casebase + "'"));
    text = EncodePaperYaml(content->casebases[0], *evaluations);
  } else {
    if (!options.casebase.empty()) {
      auto known = (*store)->GetCaseBase(options.casebase);
      if (!known.ok()) return Fail(known.status());
    }
    auto content = (*store)->Read(options.casebase);
    if (!content.ok()) return Fail(content.status());
    text = EncodeLibraryDocument(*content, options.format == "yaml" ? DocumentFormat::kYaml
                                                                     : DocumentFormat::kJson);
  }
  Status written = WriteOutput(options.out, text);
  if (!written.ok()) return Fail(written);
  return 0;
}

}  // namespace bblib::cli
