// `bblib query --db FILE --json QUERY.json [--table]`: builds the case base's query snapshot
// from the library file and answers one query (SPEC section 4) as JSON or a readable table.
#include <cstdio>

#include "clients/cli/cli_common.h"
#include "protocol/query_json.h"
#include "query/retrieve.h"
#include "query/snapshot.h"
#include "query/answer_table.h"

namespace bblib::cli {

int RunQuery(const QueryOptions& options) {
  if (!options.db.server.empty()) return RunRemoteQuery(options);
  auto body = ReadInput(options.json_file);
  if (!body.ok()) return Fail(body.status());
  auto store = OpenForRead(options.db.db);
  if (!store.ok()) return Fail(store.status());
  auto schema = (*store)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  auto request = DecodeQuery(*body, *schema);
  if (!request.ok()) return Fail(request.status().Prefixed(options.json_file));
  auto configurations = (*store)->ListConfigurations(options.casebase);
  if (!configurations.ok()) return Fail(configurations.status());
  auto behaviors = (*store)->ListBehaviors(options.casebase);
  if (!behaviors.ok()) return Fail(behaviors.status());
  auto evaluations = (*store)->ListEvaluations(options.casebase, {});
  if (!evaluations.ok()) return Fail(evaluations.status());
  auto snapshot = query::Snapshot::Build(*schema, *configurations, *behaviors, *evaluations);
  if (!snapshot.ok()) return Fail(snapshot.status());
  auto answer = query::Retrieve(**snapshot, *request);
  if (!answer.ok()) return Fail(answer.status());
  std::string out = options.table ? query::RenderAnswerTable(*answer, *schema)
                                  : EncodeAnswer(*answer, *schema) + "\n";
  std::fputs(out.c_str(), stdout);
  return 0;
}

}  // namespace bblib::cli
