// Library commands that need no wire format: forget, schema add-feature, backup.
#include <cmath>
#include <cstdio>

#include "clients/cli/cli_common.h"

namespace bblib::cli {

int RunForget(const ForgetOptions& options) {
  if (options.source.empty()) return Fail(InvalidArgument("--source is empty"));
  if (!options.db.server.empty()) return RunRemoteForget(options);
  auto store = OpenForWrite(options.db, /*create=*/false);
  if (!store.ok()) return Fail(store.status());
  auto report = (*store)->Forget(options.casebase, options.source);
  if (!report.ok()) return Fail(report.status());
  std::printf(
      "forgot source %s in %s: %lld experiences and %lld imported evaluations removed, %lld "
      "evaluations recomputed, %lld left empty and removed\n",
      options.source.c_str(), options.casebase.c_str(),
      static_cast<long long>(report->experiences_removed),
      static_cast<long long>(report->aggregates_removed),
      static_cast<long long>(report->evaluations_recomputed),
      static_cast<long long>(report->evaluations_removed));
  return 0;
}

int RunAddFeature(const AddFeatureOptions& options) {
  auto store = OpenForWrite(options.db, /*create=*/false);
  if (!store.ok()) return Fail(store.status());
  Status status;
  if (options.role == "state") {
    if (!(options.step > 0)) {
      return Fail(InvalidArgument("a state feature needs --step > 0", "--step"));
    }
    StateFeature f{options.name, options.unit, options.min, options.max, options.step,
                   options.weight, options.aliases};
    status = (*store)->AddStateFeature(options.casebase, f);
  } else {
    PerformanceFeature f;
    f.name = options.name;
    f.unit = options.unit;
    f.min = options.min;
    f.max = options.max;
    f.kind = options.kind == "meta" ? PerformanceKind::kMeta : PerformanceKind::kAction;
    f.optimum = options.optimum == "min"   ? Optimum::kMin
                : options.optimum == "max" ? Optimum::kMax
                                           : Optimum::kNone;
    f.aliases = options.aliases;
    status = (*store)->AddPerformanceFeature(options.casebase, f);
  }
  if (!status.ok()) return Fail(status);
  std::printf("added %s feature %s to %s\n", options.role.c_str(), options.name.c_str(),
              options.casebase.c_str());
  return 0;
}

int RunBackup(const BackupOptions& options) {
  auto store = OpenForRead(options.db);
  if (!store.ok()) return Fail(store.status());
  Status status = (*store)->Backup(options.out);
  if (!status.ok()) return Fail(status);
  std::printf("backed up %s to %s\n", options.db.c_str(), options.out.c_str());
  return 0;
}

}  // namespace bblib::cli
