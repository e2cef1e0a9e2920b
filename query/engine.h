// The query engine's public API (component bblib_query; docs/query.md): case-based reasoning
// of SPEC section 4 over an immutable in-memory snapshot of one case base. It knows nothing of
// SQLite or HTTP: its inputs are core values, its request and answer are core/query_request.h.
//
//   // Build from what the store lists (schema, configurations, behaviors, evaluations):
//   auto snapshot = query::Snapshot::Build(schema, configurations, behaviors, evaluations);
//   if (!snapshot.ok()) return snapshot.status();
//   query::SnapshotHolder holder(*snapshot);
//
//   // Any thread: query the current snapshot.
//   Result<Answer> answer = query::Retrieve(*holder.Get(), request);
//   std::string text = query::RenderAnswerTable(*answer, schema);   // `bblib query --table`
//
//   // After each committed write: publish the next snapshot (shares unchanged blocks).
//   Status s = holder.Update(report.evaluations, new_configurations, new_behaviors);
//
// The JSON codec of the request and the answer lives in protocol/query_json.h.
#pragma once

#include "core/query_request.h"
#include "query/answer_table.h"
#include "query/retrieve.h"
#include "query/snapshot.h"
#include "query/snapshot_holder.h"
