#include "query/snapshot_updater.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

#include <algorithm>
#include <iterator>
#include <new>
#include <cmath>
#include <tuple>

namespace bblib::query {
namespace {

bool SameEvaluation(const Slot& a, const Slot& b) {
  return a.config == b.config && a.setup == b.setup && a.bins == b.bins;
}
bool SameContextRun(const Slot& a, const Slot& b) {
  return a.config == b.config && a.bins == b.bins;
}

}  // namespace

Snapshot::Updater::Updater(const Snapshot& base)
    : next_(std::shared_ptr<Snapshot>(new Snapshot(base))) {}

Status Snapshot::Updater::AddBehaviors(const std::vector<Behavior>& behaviors) {
  if (behaviors.empty()) return Status::Ok();
  auto index = std::make_shared<BehaviorIndex>(*next_->behaviors_);
  for (const Behavior& behavior : behaviors) {
    (*index)[behavior.name] = behavior;
    for (const auto& alias : behavior.aliases) (*index)[alias] = behavior;
  }
  next_->behaviors_ = std::move(index);
  return Status::Ok();
}

Status Snapshot::Updater::AddConfigurations(
    const std::vector<ConfigurationSpec>& configurations) {
  if (configurations.empty()) return Status::Ok();
  auto ids = std::make_shared<std::unordered_map<std::string, std::uint32_t>>(*next_->config_ids_);
  for (std::size_t i = 0; i < configurations.size(); ++i) {
    const ConfigurationSpec& spec = configurations[i];
    std::string field = "/configurations/" + std::to_string(i);
    Status valid = spec.Validate();
    if (!valid.ok()) return valid.Prefixed("configuration '" + spec.name + "'").With("field", field);
    auto parameters = ResolveParameters(spec, *next_->behaviors_);
    if (!parameters.ok()) return parameters.status();
    ConfigInfo info{spec, *parameters, ParameterLayout(spec.topology, *parameters)};
    auto it = ids->find(spec.name);
    if (it != ids->end()) {
      next_->configs_.Set(it->second, std::move(info));
    } else {
      auto id = static_cast<std::uint32_t>(next_->configs_.size());
      next_->configs_.PushBack(std::move(info));
      next_->config_blocks_.PushBack({});
      const std::size_t performance = next_->schema_->performance.size();
      for (std::size_t j = 0; j < performance; ++j) next_->task_boxes_.PushBack(2.0f);
      for (std::size_t j = 0; j < performance; ++j) next_->task_boxes_.PushBack(-1.0f);
      for (std::size_t j = 0; j < performance; ++j) next_->task_boxes_.PushBack(0.0f);
      next_->config_setup_bits_.PushBack(0);
      (*ids)[spec.name] = id;
      for (const auto& alias : spec.aliases) ids->emplace(alias, id);
    }
  }
  next_->config_ids_ = std::move(ids);
  return Status::Ok();
}

Result<Slot> Snapshot::Updater::MakeSlot(const EvaluationRecord& record, std::uint32_t config,
                                         const std::string& field) {
  const Schema& schema = *next_->schema_;
  if (record.context.bins.size() > schema.state.size()) {
    return Unprocessable("the context has more features than the schema", field + "/context");
  }
  if (record.stats.features.size() > schema.performance.size()) {
    return Unprocessable("the statistics have more features than the schema", field + "/stats");
  }
  if (record.stats.n < 0 || record.stats.failures < 0 || record.stats.failures > record.stats.n) {
    return Unprocessable("counts must satisfy 0 <= failures <= n", field + "/n");
  }
  if (record.setup.empty()) return Unprocessable("an evaluation needs a setup", field + "/setup");
  Slot slot;
  slot.config = config;
  slot.bins.assign(schema.state.size(), Context::kMissing);
  for (std::size_t f = 0; f < record.context.bins.size(); ++f) {
    int bin = record.context.bins[f];
    if (bin < Context::kMissing || bin > schema.state[f].MaxBin()) {
      return Unprocessable("bin out of range", field + "/context/" + schema.state[f].name);
    }
    slot.bins[f] = bin;
  }
  slot.stats = record.stats.features;
  slot.stats.resize(schema.performance.size());
  for (std::size_t j = 0; j < slot.stats.size(); ++j) {
    const FeatureStats& s = slot.stats[j];
    if (!std::isfinite(s.mean) || !std::isfinite(s.m2) || !std::isfinite(s.cycle_mean) ||
        s.count < 0) {
      return Unprocessable("statistics must be finite",
                           field + "/stats/" + schema.performance[j].name);
    }
  }
  slot.n = record.stats.n;
  slot.failures = record.stats.failures;

  // The setup's id, interning a new one (the table is copied once per update).
  const auto& table = *next_->setups_;
  auto it = std::find(table.begin(), table.end(), record.setup);
  if (it != table.end()) {
    slot.setup = static_cast<std::uint16_t>(it - table.begin());
  } else {
    if (table.size() >= 0xffff) return Unprocessable("too many setups", field + "/setup");
    if (!setups_copy_) {
      setups_copy_ = std::make_shared<std::vector<std::string>>(table);
      next_->setups_ = setups_copy_;
    }
    slot.setup = static_cast<std::uint16_t>(setups_copy_->size());
    setups_copy_->push_back(record.setup);
  }
  return slot;
}

bool Snapshot::Updater::UpsertIntoBlocks(Slot& slot) {
  // The evaluation or its twins (same configuration and context) in one of the configuration's
  // blocks; twins stay adjacent, ordered by setup id as SortSlots orders them.
  for (std::uint32_t b : next_->config_blocks_[slot.config]) {
    auto at = touched_.find(b);
    const std::vector<Slot>& slots = at != touched_.end() ? at->second : next_->blocks_[b]->slots;
    std::size_t j = 0;
    while (j < slots.size() && !SameContextRun(slots[j], slot)) ++j;
    if (j == slots.size()) continue;
    if (at == touched_.end()) at = touched_.emplace(b, slots).first;
    std::vector<Slot>& copy = at->second;
    while (j < copy.size() && SameContextRun(copy[j], slot) && copy[j].setup < slot.setup) ++j;
    if (j < copy.size() && SameEvaluation(copy[j], slot)) {
      if (slot.n == 0) {
        copy.erase(copy.begin() + static_cast<std::ptrdiff_t>(j));
        --next_->evaluation_count_;
      } else {
        copy[j] = std::move(slot);
      }
    } else if (slot.n > 0) {
      copy.insert(copy.begin() + static_cast<std::ptrdiff_t>(j), std::move(slot));
      ++next_->evaluation_count_;
    }
    return true;
  }
  return false;
}

Status Snapshot::Updater::AddEvaluations(const std::vector<EvaluationRecord>& evaluations) {
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const EvaluationRecord& record = evaluations[i];
    std::string field = "/evaluations/" + std::to_string(i);
    auto id = next_->config_ids_->find(record.configuration);
    if (id == next_->config_ids_->end()) {
      return Unprocessable("evaluation names unknown configuration '" + record.configuration + "'",
                           field + "/configuration");
    }
    BBLIB_ASSIGN_OR_RETURN(Slot slot, MakeSlot(record, id->second, field));
    WidenTaskBox(slot);
    if (!UpsertIntoBlocks(slot)) pending_.push_back(std::move(slot));
  }
  return Status::Ok();
}

void Snapshot::Updater::WidenTaskBox(const Slot& slot) {
  const auto& performance = next_->schema_->performance;
  const std::size_t count = performance.size();
  const std::size_t base = std::size_t{slot.config} * 3 * count;
  const std::uint64_t bit = std::uint64_t{1} << std::min<std::uint16_t>(slot.setup, 63);
  if (!(next_->config_setup_bits_[slot.config] & bit)) {
    next_->config_setup_bits_.Set(slot.config, next_->config_setup_bits_[slot.config] | bit);
  }
  for (std::size_t j = 0; j < count; ++j) {
    if (slot.stats[j].empty()) {
      if (next_->task_boxes_[base + 2 * count + j] == 0.0f) {
        next_->task_boxes_.Set(base + 2 * count + j, 1.0f);
      }
      continue;
    }
    // Rounded outward, so that the float box contains the double mean the exact phase uses.
    const double mean = performance[j].Normalize(slot.stats[j].mean);
    float lo = static_cast<float>(mean), hi = lo;
    if (static_cast<double>(lo) > mean) lo = std::nextafter(lo, -3.0f);
    if (static_cast<double>(hi) < mean) hi = std::nextafter(hi, 3.0f);
    if (lo < next_->task_boxes_[base + j]) next_->task_boxes_.Set(base + j, lo);
    if (hi > next_->task_boxes_[base + count + j]) next_->task_boxes_.Set(base + count + j, hi);
  }
}

std::uint64_t Snapshot::Updater::MortonKey(const std::vector<int>& bins) const {
  // Interleaves the bits of the normalized bin centers (missing: 0.5).
  const auto& normalized = *next_->normalized_;
  const std::size_t features = normalized.size();
  if (features == 0) return 0;
  const int bits = static_cast<int>(std::min<std::size_t>(16, 64 / features));
  std::uint64_t q[64];
  for (std::size_t f = 0; f < features; ++f) {
    const double value =
        bins[f] >= 0 ? normalized[f][static_cast<std::size_t>(bins[f])] : 0.5;
    q[f] = static_cast<std::uint64_t>(value * static_cast<double>((1u << bits) - 1) + 0.5);
  }
  std::uint64_t key = 0;
  for (int b = bits - 1; b >= 0; --b) {
    for (std::size_t f = 0; f < features; ++f) key = (key << 1) | ((q[f] >> b) & 1u);
  }
  return key;
}

void Snapshot::Updater::SortSlots(std::vector<Slot>& slots) const {
  // Slot order: the Morton key of the slot's context, then bins, configuration and setup id;
  // equal evaluations keep their order (stable), so the last of a key can be found after it.
  std::vector<std::pair<std::uint64_t, std::size_t>> order(slots.size());
  for (std::size_t j = 0; j < slots.size(); ++j) order[j] = {MortonKey(slots[j].bins), j};
  std::stable_sort(order.begin(), order.end(), [&](const auto& x, const auto& y) {
    if (x.first != y.first) return x.first < y.first;
    const Slot& a = slots[x.second];
    const Slot& b = slots[y.second];
    return std::tie(a.bins, a.config, a.setup) < std::tie(b.bins, b.config, b.setup);
  });
  std::vector<Slot> sorted;
  sorted.reserve(slots.size());
  for (const auto& [key, j] : order) sorted.push_back(std::move(slots[j]));
  slots.swap(sorted);
}

void Snapshot::Updater::Publish(std::uint32_t index, std::vector<Slot> slots) {
  // The configurations that join or leave the block (most updates change neither).
  std::vector<std::uint32_t> now, before;
  for (const Slot& slot : slots) now.push_back(slot.config);
  if (index < next_->blocks_.size() && next_->blocks_[index]) before = next_->blocks_[index]->configs;
  for (auto* set : {&now, &before}) {
    std::sort(set->begin(), set->end());
    set->erase(std::unique(set->begin(), set->end()), set->end());
  }
  std::vector<std::uint32_t> changed;
  std::set_symmetric_difference(now.begin(), now.end(), before.begin(), before.end(),
                                std::back_inserter(changed));
  for (std::uint32_t config : changed) {
    BlockList list = next_->config_blocks_[config];
    if (std::binary_search(now.begin(), now.end(), config)) {
      list.push_back(index);
    } else {
      list.Erase(index);
    }
    next_->config_blocks_.Set(config, std::move(list));
  }
  auto block = Block::Make(std::move(slots), *next_->normalized_f_, next_->schema_->performance);
  if (index == next_->blocks_.size()) next_->blocks_.push_back(nullptr);  // filled by PackFresh
  fresh_.emplace_back(index, std::move(block));
}

namespace {

// Memory for a packed arena. A large one (a snapshot build) is mapped page-aligned and asked
// for transparent huge pages before it is touched (Linux, THP in "madvise" mode), so that the
// pruned scan's scattered blocks do not each cost a TLB miss. A small one (an incremental
// update packs the few blocks it rebuilt: tens of KiB per group commit) is heap memory: a
// mapping of its own cost the writer an mmap, a page fault per 4 KiB page on the first write,
// and an munmap when the last of its blocks was freed, about 10 us per operation of a group
// commit (docs/performance.md "Session 8: the writer's snapshot update"), and a huge page
// cannot back less than 2 MiB anyway. Owns the memory; not copyable. The bytes start
// uninitialized: PackFresh writes every one of them.
class ArenaBuffer {
 public:
  // The smallest arena that is mapped (one transparent huge page).
  static constexpr std::size_t kMapFrom = std::size_t{2} << 20;
  // Heap arenas are aligned like the cache lines the scan loads (and like a mapping would be
  // for its vector loads).
  static constexpr std::align_val_t kHeapAlignment{64};

  explicit ArenaBuffer(std::size_t bytes) : bytes_(std::max<std::size_t>(bytes, 1)) {
#ifdef __linux__
    if (bytes_ >= kMapFrom) {
      void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p != MAP_FAILED) {
        madvise(p, bytes_, MADV_HUGEPAGE);  // advice only: refused, it stays 4 KiB pages
        data_ = static_cast<std::uint8_t*>(p);
        mapped_ = true;
        return;
      }
    }
#endif
    data_ = static_cast<std::uint8_t*>(::operator new(bytes_, kHeapAlignment));
  }
  ~ArenaBuffer() {
#ifdef __linux__
    if (mapped_) {
      munmap(data_, bytes_);
      return;
    }
#endif
    ::operator delete(data_, bytes_, kHeapAlignment);
  }
  ArenaBuffer(const ArenaBuffer&) = delete;
  ArenaBuffer& operator=(const ArenaBuffer&) = delete;
  std::uint8_t* data() const { return data_; }

 private:
  std::size_t bytes_;
  std::uint8_t* data_ = nullptr;
  bool mapped_ = false;
};

}  // namespace

void Snapshot::Updater::PackFresh() {
  struct Arena {
    Arena(std::size_t floats, std::size_t bytes) : state(floats * sizeof(float)), codes(bytes) {}
    ArenaBuffer state;
    std::vector<std::uint32_t> offsets;
    ArenaBuffer codes;
  };
  std::sort(fresh_.begin(), fresh_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (fresh_.size() > 1) {
    std::size_t floats = 0, offsets = 0, codes = 0;
    for (const auto& [index, block] : fresh_) {
      floats += block->state.size();
      offsets += block->offsets.size();
      codes += block->codes.size();
    }
    auto arena = std::make_shared<Arena>(floats, codes);
    arena->offsets.reserve(offsets);
    auto* state = reinterpret_cast<float*>(arena->state.data());
    std::uint8_t* code = arena->codes.data();
    for (auto& [index, block] : fresh_) {
      block->hot_state = state;
      state = std::copy(block->state.begin(), block->state.end(), state);
      block->hot_offsets = arena->offsets.data() + arena->offsets.size();
      arena->offsets.insert(arena->offsets.end(), block->offsets.begin(), block->offsets.end());
      block->hot_codes = code;
      code = std::copy(block->codes.begin(), block->codes.end(), code);
      block->codes = {};
      block->state = {};
      block->arena = arena;
    }
  }
  next_->refs_.resize(next_->blocks_.size());
  const std::size_t features = next_->schema_->state.size();
  const std::size_t groups = (next_->blocks_.size() + kBoxGroup - 1) / kBoxGroup;
  next_->boxes_.resize(groups * kBoxGroup * 3 * features);
  std::vector<std::size_t> touched_groups;
  for (auto& [index, block] : fresh_) {
    for (std::size_t f = 0; f < features; ++f) {
      next_->boxes_[BoxAt(index, 0, f, features)] = BoxLo(block->lo[f], block->hi[f]);
      next_->boxes_[BoxAt(index, 1, f, features)] = BoxHi(block->lo[f], block->hi[f]);
      next_->boxes_[BoxAt(index, 2, f, features)] = block->has_missing[f] ? 1 : 0;
    }
    touched_groups.push_back(index / kBoxGroup);
    next_->refs_[index] = {block->hot_state,        block->hot_offsets,
                           block->capacity,         static_cast<std::uint32_t>(block->configs.size()),
                           block->setup_bits,       block->task.data(),
                           block->lane_boxes.data(), block->lane_groups(),
                           block->hot_codes,        block->size};
    next_->blocks_[index] = std::move(block);
  }
  fresh_.clear();
  // The group boxes of the groups whose blocks changed: unions of their blocks' boxes.
  const std::size_t count = next_->blocks_.size();
  const std::size_t super_groups = (groups + kBoxGroup - 1) / kBoxGroup;
  const std::size_t old_size = next_->group_boxes_.size();
  next_->group_boxes_.resize(super_groups * kBoxGroup * 3 * features);
  for (std::size_t g = features == 0 ? 0 : old_size / (3 * features);
       features > 0 && g < super_groups * kBoxGroup; ++g) {
    for (std::size_t f = 0; f < features; ++f) {  // new groups start empty
      next_->group_boxes_[BoxAt(g, 0, f, features)] = 65535;
      next_->group_boxes_[BoxAt(g, 1, f, features)] = 0;
      next_->group_boxes_[BoxAt(g, 2, f, features)] = 0;
    }
  }
  std::sort(touched_groups.begin(), touched_groups.end());
  touched_groups.erase(std::unique(touched_groups.begin(), touched_groups.end()),
                       touched_groups.end());
  for (std::size_t g : touched_groups) {
    for (std::size_t f = 0; f < features; ++f) {
      std::uint16_t lo = 65535, hi = 0, missing = 0;
      for (std::size_t b = g * kBoxGroup; b < std::min(count, (g + 1) * kBoxGroup); ++b) {
        lo = std::min(lo, next_->boxes_[BoxAt(b, 0, f, features)]);
        hi = std::max(hi, next_->boxes_[BoxAt(b, 1, f, features)]);
        missing = std::max(missing, next_->boxes_[BoxAt(b, 2, f, features)]);
      }
      next_->group_boxes_[BoxAt(g, 0, f, features)] = lo;
      next_->group_boxes_[BoxAt(g, 1, f, features)] = hi;
      next_->group_boxes_[BoxAt(g, 2, f, features)] = missing;
    }
  }
}

std::shared_ptr<const Snapshot> Snapshot::Updater::Finish() {
  // Cuts `slots` (in slot order) into parts of at least kBlockSlots once it holds more than
  // `limit`, only between context runs of a configuration, so that twins share a block.
  auto cut = [](std::vector<Slot> slots, std::size_t limit) {
    std::vector<std::vector<Slot>> parts(1);
    const bool split = slots.size() > limit;
    for (std::size_t j = 0; j < slots.size(); ++j) {
      bool boundary = j > 0 && !SameContextRun(slots[j], slots[j - 1]);
      if (boundary && split && parts.back().size() >= kBlockSlots) parts.emplace_back();
      parts.back().push_back(std::move(slots[j]));
    }
    return parts;
  };
  // Touched blocks: an overfull one is split, its tail parts appended.
  for (auto& [index, slots] : touched_) {
    auto parts = cut(std::move(slots), kMaxBlockSlots);
    Publish(index, std::move(parts[0]));
    for (std::size_t p = 1; p < parts.size(); ++p) {
      Publish(static_cast<std::uint32_t>(next_->blocks_.size()), std::move(parts[p]));
    }
  }

  // Evaluations new to the blocks: the last record of a key wins, n == 0 removes; then along
  // the Morton curve into the open tail block and new blocks.
  SortSlots(pending_);
  std::vector<Slot> current;
  for (std::size_t j = 0; j < pending_.size(); ++j) {
    if (j + 1 < pending_.size() && SameEvaluation(pending_[j], pending_[j + 1])) continue;
    if (pending_[j].n > 0) current.push_back(std::move(pending_[j]));
  }
  next_->evaluation_count_ += current.size();
  auto target = static_cast<std::uint32_t>(next_->blocks_.size());
  // (The last block may be one this update just split off, published by PackFresh: null.)
  if (!current.empty() && !next_->blocks_.empty() && next_->blocks_.back() != nullptr &&
      next_->blocks_.back()->size < kBlockSlots && !touched_.count(target - 1)) {
    --target;
    const auto& tail = next_->blocks_.back()->slots;
    current.insert(current.end(), tail.begin(), tail.end());
    SortSlots(current);
  }
  if (!current.empty()) {
    auto parts = cut(std::move(current), kBlockSlots);
    Publish(target, std::move(parts[0]));
    for (std::size_t p = 1; p < parts.size(); ++p) {
      Publish(static_cast<std::uint32_t>(next_->blocks_.size()), std::move(parts[p]));
    }
  }

  PackFresh();
  next_->configs_.Seal();
  next_->config_blocks_.Seal();
  next_->task_boxes_.Seal();
  next_->config_setup_bits_.Seal();
  return next_;
}

}  // namespace bblib::query
