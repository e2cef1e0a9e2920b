// The code steps of migrations 0002 and 0003 (run by Migrate after the migration's SQL,
// inside its transaction; CodeStepOf in migrator.h): they move an older library's value rows
// into the BLOBs of experience_values.h, bit for bit (the doubles and integers SQLite returns,
// never through text), then drop the old tables. Rows no reader of the older schema saw (a
// feature of another role or case base, or no parent row) go with the tables.
// Functions over a borrowed connection; thread-compatible; a failure rolls the migration back.
#pragma once

#include "core/status.h"
#include "storage/sqlite_connection.h"

namespace bblib {

// The code step of migration 0002_experience_values.sql (run by Migrate after its SQL, inside
// its transaction): fills experiences.state / performance from experience_state /
// experience_performance and drops those two tables.
Status MoveExperienceValuesIntoBlobs(Connection* connection);
// The code step of migration 0003_evaluation_stats_blob.sql: fills evaluations.stats from
// evaluation_stats and drops that table (rows of a feature not of the evaluation's case base
// were never read, and go with it).
Status MoveEvaluationStatsIntoBlobs(Connection* connection);

}  // namespace bblib
