#include "server/service.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "server/metrics.h"
#include "server/snapshot_registry.h"
#include "server/store_follower.h"

namespace bblib {

Result<std::unique_ptr<Service>> Service::Open(const ServiceOptions& options, Metrics* metrics) {
  std::unique_ptr<Service> service(new Service());
  service->options_ = options;
  service->metrics_ = metrics;
  bool is_url = options.db.find("://") != std::string::npos;  // postgresql://: no file to check
  bool is_new = !is_url && !std::filesystem::exists(options.db);
  if (is_new && options.read_only) {
    return NotFound(options.db + " does not exist (a read-only server needs a library)");
  }
  OpenOptions open;
  open.create = true;
  open.sync = options.sync;
  open.hold_writer_lock = true;
  open.background_checkpoint = true;  // commits never wait for a large checkpoint
  // Failures after the open may reach a client: they name no path or URL (OpenStore's own
  // failures still do, for the startup message).
  open.display_name = OpenOptions::kServerDisplayName;
  BBLIB_ASSIGN_OR_RETURN(std::unique_ptr<Store> store, OpenStore(options.db, open));
  if (is_url && !options.read_only) {
    auto known = store->ListCaseBases();  // a database without case bases is a new library
    is_new = known.ok() && known->empty();
  }
  if (is_new) {
    Status created = store->CreateCaseBase(ReferenceHexapodSchema());
    // Another server on the same database may have created it meanwhile.
    if (!created.ok() && !(is_url && created.code() == StatusCode::kConflict)) return created;
  }
  // Only a label for /metrics: a store that cannot say is served all the same.
  Result<std::string> synchronous = store->SynchronousMode();
  service->synchronous_mode_ = synchronous.ok() ? *synchronous : "unknown";
  bool shared = store->shared();
  service->shared_ = shared;
  service->uuid_ = store->uuid();
  service->schema_version_ = store->schema_version();
  BBLIB_RETURN_IF_ERROR(service->RefreshSchemas(*store));
  // Snapshots are built from the write connection once; later writes update them.
  service->snapshots_ = std::make_unique<SnapshotRegistry>();
  service->batch_deltas_ = std::make_unique<SnapshotDeltas>();
  service->applied_ = std::make_unique<std::vector<SnapshotDeltas>>();
  for (const auto& schema : service->schemas_) {
    BBLIB_RETURN_IF_ERROR(service->snapshots_->Build(*store, *schema));
  }
  BBLIB_ASSIGN_OR_RETURN(service->readers_,
                         ReadPool::Open(options.db, std::max<std::size_t>(1, options.read_connections)));
  Service* self = service.get();
  if (shared && options.follow_interval.count() > 0) {
    // store->synced_changes(): the snapshots were built after it.
    BBLIB_ASSIGN_OR_RETURN(
        service->follower_,
        StoreFollower::Open(options.db, options.follow_interval, store->synced_changes()));
  }
  service->writer_ = std::make_unique<WriteQueue>(
      std::move(store), options.queue,
      [self](Store& s, bool committed, std::size_t size, std::chrono::nanoseconds commit_time) {
        self->OnCommit(s, committed, size, commit_time);
      },
      [](Store& s) { (void)s.Checkpoint(); }, [self] { self->OnAnswered(); });
  if (service->follower_) {
    service->follower_->Start([self](std::int64_t c) { return self->CatchUp(c); });
  }
  return service;
}

Service::~Service() { Stop(); }

void Service::Stop() {
  if (follower_) follower_->Stop();  // first: its catch-ups go through the writer
  if (writer_) writer_->Stop();
}

Status Service::CheckWritable() const {
  if (options_.read_only) return FailedPrecondition("the server is read-only (--read-only)");
  return Status::Ok();
}

Status Service::RefreshSchemas(Store& store) {
  BBLIB_ASSIGN_OR_RETURN(std::vector<Schema> schemas, store.ListCaseBases());
  std::vector<std::shared_ptr<const Schema>> shared;
  shared.reserve(schemas.size());
  for (auto& schema : schemas) shared.push_back(std::make_shared<const Schema>(std::move(schema)));
  std::unique_lock lock(schemas_mutex_);
  schemas_ = std::move(shared);
  return Status::Ok();
}

std::vector<std::shared_ptr<const Schema>> Service::Schemas() const {
  std::shared_lock lock(schemas_mutex_);
  return schemas_;
}

Status Service::RunWrite(const std::function<Status(Store&, SnapshotDeltas*)>& op,
                         Store& store) {
  SnapshotDeltas deltas;
  Status status = op(store, &deltas);
  if (status.ok()) {
    for (auto& [casebase, delta] : deltas) {
      SnapshotDelta& into = (*batch_deltas_)[casebase];
      for (auto& e : delta.evaluations) into.evaluations.push_back(std::move(e));
      for (auto& c : delta.configurations) into.configurations.push_back(std::move(c));
      for (auto& b : delta.behaviors) into.behaviors.push_back(std::move(b));
      into.rebuild = into.rebuild || delta.rebuild;
    }
  }
  return status;
}

Status Service::Write(const std::function<Status(Store&, SnapshotDeltas*)>& op) {
  BBLIB_RETURN_IF_ERROR(CheckWritable());
  return writer_->Submit([this, &op](Store& store) { return RunWrite(op, store); });
}

Status Service::CatchUp(std::int64_t changes) {
  return writer_->Submit([this, changes](Store&) {
    catch_up_to_ = std::max(catch_up_to_, changes);  // OnCommit looks at it (reads nothing here)
    return Status::Ok();
  });
}

void Service::RebuildAll(Store& store) {
  // The counter first: everything read after it includes every commit it counts.
  Result<std::int64_t> counter = store.ChangeCounter();
  Status status = counter.status();
  if (status.ok()) status = RefreshSchemas(store);
  for (const auto& schema : Schemas()) {
    if (status.ok()) status = snapshots_->Build(store, *schema);
  }
  if (status.ok()) {
    store.MarkSynced(*counter);
  } else {
    std::fprintf(stderr, "bblib serve: catching up with %s failed (will retry): %s\n",
                 store.location().c_str(), status.ToString().c_str());
  }
}

void Service::OnCommit(Store& store, bool committed, std::size_t batch_size,
                       std::chrono::nanoseconds commit_time) {
  SnapshotDeltas deltas;
  deltas.swap(*batch_deltas_);
  std::int64_t catch_up = std::exchange(catch_up_to_, 0);
  // Last, after the schema refresh and the snapshots, before the write is acknowledged: the
  // health counts are taken again. Also after a failed commit, whose outcome may be unknown.
  struct CountCommit {
    std::atomic<std::uint64_t>* commits;
    ~CountCommit() { commits->fetch_add(1, std::memory_order_release); }
  } count_commit{&commits_};
  if (!committed) return;
  if (metrics_ != nullptr) {
    metrics_->ObserveBatch(batch_size, std::chrono::duration<double>(commit_time).count());
  }
  bool schemas_changed = false;
  for (const auto& [casebase, delta] : deltas) schemas_changed = schemas_changed || delta.rebuild;
  if (schemas_changed) (void)RefreshSchemas(store);
  SnapshotDeltas incremental;
  for (auto& [casebase, delta] : deltas) {
    if (!delta.rebuild) {
      incremental.emplace(casebase, std::move(delta));
      continue;
    }
    for (const auto& schema : Schemas()) {
      if (schema->name == casebase) (void)snapshots_->Build(store, *schema, &replaced_);
    }
  }
  snapshots_->Apply(store, incremental, &replaced_);
  // The delta's records too are freed after the answers (OnAnswered).
  applied_->push_back(std::move(incremental));
  // Other servers committed since the snapshots were last complete: re-read everything.
  if (catch_up > store.synced_changes()) RebuildAll(store);
  if (follower_) follower_->Observe(store.synced_changes());
}

void Service::OnAnswered() {
  replaced_.clear();  // queries still reading one keep it alive
  applied_->clear();
}

bool Service::CachedHealth(std::uint64_t commits, std::int64_t changes, Health* out) {
  std::lock_guard lock(health_mutex_);
  if (!health_.valid || health_.commits != commits || health_.changes != changes) return false;
  out->casebases = health_.casebases;
  return true;
}

Result<Health> Service::GetHealth() {
  Health health;
  health.uuid = uuid_;
  health.schema_version = schema_version_;
  // The state first, then the counts (see HealthCounts in service.h).
  const std::uint64_t commits = commits_.load(std::memory_order_acquire);
  std::int64_t changes = 0;
  if (shared_) {
    // The cheap database check: one row, answered by PostgreSQL or kUnavailable (503).
    auto lease = readers_->Acquire();
    BBLIB_ASSIGN_OR_RETURN(changes, lease->ChangeCounter());
  }
  if (CachedHealth(commits, changes, &health)) return health;
  std::lock_guard count_lock(health_count_mutex_);
  if (CachedHealth(commits, changes, &health)) return health;  // counted while this one waited
  BBLIB_ASSIGN_OR_RETURN(std::vector<Schema> schemas, ListCaseBases());
  {
    auto lease = readers_->Acquire();
    for (const auto& schema : schemas) {
      BBLIB_ASSIGN_OR_RETURN(Counts counts, lease->Count(schema.name));
      health.casebases.emplace_back(schema.name, counts);
    }
  }
  std::lock_guard lock(health_mutex_);
  // Keep the newest state (a recount that waited for this lock may have read an older one).
  if (!health_.valid || commits > health_.commits ||
      (commits == health_.commits && changes >= health_.changes)) {
    health_ = {true, commits, changes, health.casebases};
  }
  return health;
}

Result<std::vector<Schema>> Service::ListCaseBases() {
  std::vector<Schema> out;
  for (const auto& schema : Schemas()) out.push_back(*schema);
  return out;
}

Result<std::shared_ptr<const Schema>> Service::SchemaOf(const std::string& casebase) {
  std::shared_lock lock(schemas_mutex_);
  for (const auto& schema : schemas_) {
    if (schema->name == casebase) return schema;
  }
  return NotFound("no case base '" + casebase + "'");
}

Result<Schema> Service::GetCaseBase(const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(std::shared_ptr<const Schema> schema, SchemaOf(casebase));
  return *schema;
}

Result<Counts> Service::Count(const std::string& casebase) {
  auto lease = readers_->Acquire();
  return lease->Count(casebase);
}

Status Service::CreateCaseBase(const Schema& schema) {
  return Write([&](Store& store, SnapshotDeltas* deltas) {
    BBLIB_RETURN_IF_ERROR(store.CreateCaseBase(schema));
    (*deltas)[schema.name].rebuild = true;
    return Status::Ok();
  });
}

Status Service::AddStateFeature(const std::string& casebase, const StateFeature& feature) {
  return Write([&](Store& store, SnapshotDeltas* deltas) {
    BBLIB_RETURN_IF_ERROR(store.AddStateFeature(casebase, feature));
    (*deltas)[casebase].rebuild = true;
    return Status::Ok();
  });
}

Status Service::AddPerformanceFeature(const std::string& casebase, const PerformanceFeature& feature) {
  return Write([&](Store& store, SnapshotDeltas* deltas) {
    BBLIB_RETURN_IF_ERROR(store.AddPerformanceFeature(casebase, feature));
    (*deltas)[casebase].rebuild = true;
    return Status::Ok();
  });
}

namespace {

// A 409 of a behavior or configuration names the field: its name is known with other content.
Status NameConflict(Status status) {
  return status.code() == StatusCode::kConflict ? status.With("field", "/name") : status;
}

}  // namespace

Result<PutReport> Service::PutBehavior(const std::string& casebase, const Behavior& behavior) {
  PutReport report;
  BBLIB_RETURN_IF_ERROR(NameConflict(Write([&](Store& store, SnapshotDeltas* deltas) {
    BBLIB_ASSIGN_OR_RETURN(report, store.PutBehavior(casebase, behavior, NamePolicy::kConflict));
    (*deltas)[casebase].behaviors.push_back(behavior);
    return Status::Ok();
  })));
  return report;
}

Result<Behavior> Service::GetBehavior(const std::string& casebase, const std::string& name) {
  auto lease = readers_->Acquire();
  return lease->GetBehavior(casebase, name);
}

Result<std::vector<Behavior>> Service::ListBehaviors(const std::string& casebase) {
  auto lease = readers_->Acquire();
  return lease->ListBehaviors(casebase);
}

Result<PutReport> Service::PutConfiguration(const std::string& casebase,
                                            const ConfigurationSpec& spec) {
  PutReport report;
  BBLIB_RETURN_IF_ERROR(NameConflict(Write([&](Store& store, SnapshotDeltas* deltas) {
    BBLIB_ASSIGN_OR_RETURN(report, store.PutConfiguration(casebase, spec, NamePolicy::kConflict));
    BBLIB_ASSIGN_OR_RETURN(ConfigurationSpec stored, store.GetConfiguration(casebase, report.name));
    (*deltas)[casebase].configurations.push_back(std::move(stored));
    return Status::Ok();
  })));
  return report;
}

Result<ConfigurationSpec> Service::GetConfiguration(const std::string& casebase,
                                                    const std::string& name) {
  auto lease = readers_->Acquire();
  return lease->GetConfiguration(casebase, name);
}

Result<std::vector<ConfigurationSpec>> Service::ListConfigurations(const std::string& casebase) {
  auto lease = readers_->Acquire();
  return lease->ListConfigurations(casebase);
}

namespace {

// The writer's part of RecordExperiences: the inline configurations, then the batch.
Status RecordOp(Store& store, SnapshotDeltas* deltas, const std::string& casebase,
                std::vector<ExperienceWrite>& writes, RecordReport& report) {
  SnapshotDelta& delta = (*deltas)[casebase];
  std::vector<Experience> experiences;
  experiences.reserve(writes.size());
  for (std::size_t i = 0; i < writes.size(); ++i) {
    auto& write = writes[i];
    if (write.has_inline) {
      for (const auto& behavior : write.definitions) {
        auto put = store.PutBehavior(casebase, behavior, NamePolicy::kConflict);
        if (!put.ok()) return put.status().With("index", std::to_string(i));
        delta.behaviors.push_back(behavior);
      }
      auto put = store.PutConfiguration(casebase, write.configuration, NamePolicy::kConflict);
      if (!put.ok()) return put.status().With("index", std::to_string(i));
      BBLIB_ASSIGN_OR_RETURN(ConfigurationSpec stored,
                             store.GetConfiguration(casebase, put->name));
      delta.configurations.push_back(std::move(stored));
    }
    experiences.push_back(std::move(write.experience));
  }
  BBLIB_ASSIGN_OR_RETURN(report, store.RecordExperiences(casebase, experiences));
  delta.evaluations = report.evaluations;
  return Status::Ok();
}

}  // namespace

Result<RecordReport> Service::RecordExperiences(const std::string& casebase,
                                                std::vector<ExperienceWrite> writes) {
  RecordReport report;
  BBLIB_RETURN_IF_ERROR(Write([&](Store& store, SnapshotDeltas* deltas) {
    return RecordOp(store, deltas, casebase, writes, report);
  }));
  return report;
}

Status Service::RecordExperiencesAsync(const std::string& casebase,
                                       std::vector<ExperienceWrite> writes, RecordDone done) {
  BBLIB_RETURN_IF_ERROR(CheckWritable());
  // What the writer's op fills and the callback reads (after the batch, on the answer thread).
  struct Pending {
    std::string casebase;
    std::vector<ExperienceWrite> writes;
    RecordReport report;
  };
  auto pending = std::make_shared<Pending>(Pending{casebase, std::move(writes), {}});
  return writer_->SubmitAsync(
      [this, pending](Store& store) {
        return RunWrite(
            [&](Store& s, SnapshotDeltas* deltas) {
              return RecordOp(s, deltas, pending->casebase, pending->writes, pending->report);
            },
            store);
      },
      [pending, done = std::move(done)](Status status) {
        if (!status.ok()) {
          done(std::move(status));
        } else {
          done(std::move(pending->report));
        }
      });
}

Result<std::vector<EvaluationRecord>> Service::ListEvaluations(const std::string& casebase,
                                                               const EvaluationFilter& filter) {
  auto lease = readers_->Acquire();
  return lease->ListEvaluations(casebase, filter);
}

Result<ForgetReport> Service::Forget(const std::string& casebase, const std::string& source) {
  ForgetReport report;
  BBLIB_RETURN_IF_ERROR(Write([&](Store& store, SnapshotDeltas* deltas) -> Status {
    BBLIB_ASSIGN_OR_RETURN(report, store.Forget(casebase, source));
    SnapshotDelta& delta = (*deltas)[casebase];
    delta.evaluations = report.evaluations;
    // Removed evaluations are not in the report: rebuild that snapshot instead.
    delta.rebuild = report.evaluations_removed > 0;
    return Status::Ok();
  }));
  return report;
}

Result<ApplyReport> Service::Import(const LibraryContent& content) {
  ApplyReport report;
  BBLIB_RETURN_IF_ERROR(Write([&](Store& store, SnapshotDeltas* deltas) -> Status {
    BBLIB_ASSIGN_OR_RETURN(report, store.Apply(content));
    // An import may create case bases and touch many evaluations: rebuild what it names.
    for (const auto& casebase : content.casebases) (*deltas)[casebase.schema.name].rebuild = true;
    return Status::Ok();
  }));
  return report;
}

Result<LibraryContent> Service::Export(const std::string& casebase) {
  auto lease = readers_->Acquire();
  return lease->Read(casebase);
}

Result<Answer> Service::Query(const std::string& casebase, const QueryRequest& request) {
  return snapshots_->Query(casebase, request);
}

}  // namespace bblib
