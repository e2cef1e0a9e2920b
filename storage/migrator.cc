#include "storage/migrator.h"

#include <cstring>

#include "storage/value_migrations.h"
#include "storage/transaction.h"

namespace bblib {

int LatestSchemaVersion() {
  const auto& migrations = EmbeddedMigrations();
  return migrations.empty() ? 0 : migrations.back().version;
}

MigrationStep CodeStepOf(const char* name) {
  if (std::strcmp(name, "0002_experience_values.sql") == 0) return MoveExperienceValuesIntoBlobs;
  if (std::strcmp(name, "0003_evaluation_stats_blob.sql") == 0) {
    return MoveEvaluationStatsIntoBlobs;
  }
  return nullptr;
}

Status CheckNotNewer(const std::string& display, std::int64_t version, int latest) {
  if (version > latest) {
    return FailedPrecondition(display + " has schema version " + std::to_string(version) +
                              ", newer than this bblib supports (" + std::to_string(latest) +
                              "): use a newer bblib");
  }
  return Status::Ok();
}

Status Migrate(Connection* connection, const std::vector<Migration>& migrations, int target) {
  int latest = migrations.empty() ? 0 : migrations.back().version;
  if (target < 0) target = latest;
  BBLIB_ASSIGN_OR_RETURN(std::int64_t version, connection->QueryInt("PRAGMA user_version"));
  BBLIB_RETURN_IF_ERROR(CheckNotNewer(connection->display(), version, latest));
  for (const Migration& migration : migrations) {
    if (migration.version <= version || migration.version > target) continue;
    BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection));
    // Re-read inside the write lock: another process may have migrated meanwhile.
    BBLIB_ASSIGN_OR_RETURN(std::int64_t now, connection->QueryInt("PRAGMA user_version"));
    if (now >= migration.version) {
      BBLIB_RETURN_IF_ERROR(scope.Commit());
      version = now;
      continue;
    }
    if (now != migration.version - 1) {
      return Internal(connection->display() + ": migrations are not contiguous at " +
                      migration.name);
    }
    Status status = connection->Exec(migration.sql);
    if (status.ok()) {
      if (MigrationStep step = CodeStepOf(migration.name)) status = step(connection);
    }
    if (!status.ok()) return status.Prefixed(std::string("migration ") + migration.name);
    // PRAGMA takes no bound values; the version is a number from the code, not from input.
    BBLIB_RETURN_IF_ERROR(
        connection->Exec("PRAGMA user_version = " + std::to_string(migration.version)));
    BBLIB_RETURN_IF_ERROR(scope.Commit());
    version = migration.version;
  }
  return Status::Ok();
}

}  // namespace bblib
