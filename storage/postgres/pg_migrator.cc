#include "storage/postgres/pg_migrator.h"

namespace bblib::pg {

int LatestSchemaVersion() {
  const auto& migrations = EmbeddedPgMigrations();
  return migrations.empty() ? 0 : migrations.back().version;
}

Result<int> ReadSchemaVersion(Tx& tx, const std::string& display) {
  pqxx::row row = tx.exec1(
      "SELECT current_schema() IS NOT NULL, to_regclass('schema_version') IS NOT NULL, "
      "to_regclass('meta') IS NOT NULL");
  if (!row[0].as<bool>()) {
    return FailedPrecondition(display +
                              ": the search_path names no existing schema (create it first)");
  }
  bool versioned = row[1].as<bool>();
  bool has_meta = row[2].as<bool>();
  if (!versioned) {
    if (has_meta) return DataLoss(display + " is not a bblib library (no schema_version table)");
    return 0;
  }
  pqxx::row version = tx.exec1("SELECT coalesce(max(version), 0) FROM schema_version");
  return static_cast<int>(Int(version[0]));
}

Status Migrate(Tx& tx, const std::vector<Migration>& migrations, const std::string& display,
               int target) {
  int latest = migrations.empty() ? 0 : migrations.back().version;
  if (target < 0) target = latest;
  // One migrator per schema at a time (key: a constant and the schema's name hash).
  tx.exec("SELECT pg_advisory_xact_lock(1651076204, hashtext(coalesce(current_schema(), '')))");
  BBLIB_ASSIGN_OR_RETURN(int version, ReadSchemaVersion(tx, display));
  BBLIB_RETURN_IF_ERROR(CheckNotNewer(display, version, latest));
  if (version >= target) return Status::Ok();
  tx.exec(
      "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY, name TEXT NOT "
      "NULL, applied_at TIMESTAMPTZ NOT NULL DEFAULT now())");
  for (const Migration& migration : migrations) {
    if (migration.version <= version || migration.version > target) continue;
    if (migration.version != version + 1) {
      return Internal(display + ": migrations are not contiguous at " + migration.name);
    }
    try {
      tx.exec(migration.sql);
    } catch (const pqxx::sql_error& e) {
      return Internal(std::string("migration ") + migration.name + ": " + e.what());
    }
    tx.exec_params("INSERT INTO schema_version (version, name) VALUES ($1, $2)",
                   migration.version, std::string(migration.name));
    version = migration.version;
  }
  return Status::Ok();
}

}  // namespace bblib::pg
