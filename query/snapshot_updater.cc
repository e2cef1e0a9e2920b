#include "query/snapshot_updater.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace bblib::query {
namespace {

bool SlotLess(const Slot& a, const Slot& b) {
  return std::tie(a.config, a.bins, a.setup) < std::tie(b.config, b.bins, b.setup);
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
      next_->config_block_.PushBack(kNoBlock);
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

void Snapshot::Updater::Upsert(std::vector<Slot>& slots, Slot slot) {
  // The configuration's run of slots (blocks keep configurations in Morton order, not by id),
  // then the position by (bins, setup) within it.
  auto same = [&](const Slot& s) { return s.config == slot.config; };
  auto run_begin = std::find_if(slots.begin(), slots.end(), same);
  auto run_end = std::find_if_not(run_begin, slots.end(), same);
  auto it = std::lower_bound(run_begin, run_end, slot, SlotLess);
  bool found = it != run_end && !SlotLess(slot, *it);
  if (found) {
    if (slot.n == 0) {
      slots.erase(it);
      --next_->evaluation_count_;
    } else {
      *it = std::move(slot);
    }
  } else if (slot.n > 0) {
    slots.insert(it, std::move(slot));
    ++next_->evaluation_count_;
  }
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
    std::uint32_t block = next_->config_block_[id->second];
    if (block != kNoBlock) {
      auto [it, inserted] = touched_.try_emplace(block);
      if (inserted) it->second = next_->blocks_[block]->slots;
      Upsert(it->second, std::move(slot));
    } else {
      Upsert(pending_[id->second], std::move(slot));
    }
  }
  return Status::Ok();
}

std::uint64_t Snapshot::Updater::MortonKey(const std::vector<Slot>& slots) const {
  // Interleaves the bits of the configuration's mean normalized context (missing: 0.5).
  const auto& normalized = *next_->normalized_;
  const std::size_t features = normalized.size();
  if (features == 0) return 0;
  const int bits = static_cast<int>(std::min<std::size_t>(16, 64 / features));
  std::vector<std::uint64_t> q(features);
  for (std::size_t f = 0; f < features; ++f) {
    double sum = 0;
    for (const Slot& slot : slots) {
      sum += slot.bins[f] >= 0 ? normalized[f][static_cast<std::size_t>(slot.bins[f])] : 0.5;
    }
    double mean = sum / static_cast<double>(slots.size());
    q[f] = static_cast<std::uint64_t>(mean * static_cast<double>((1u << bits) - 1) + 0.5);
  }
  std::uint64_t key = 0;
  for (int b = bits - 1; b >= 0; --b) {
    for (std::size_t f = 0; f < features; ++f) key = (key << 1) | ((q[f] >> b) & 1u);
  }
  return key;
}

void Snapshot::Updater::Publish(std::uint32_t index, std::vector<Slot> slots) {
  for (std::size_t j = 0; j < slots.size(); ++j) {
    if (j == 0 || slots[j].config != slots[j - 1].config) {
      next_->config_block_.Set(slots[j].config, index);
    }
  }
  auto block = Block::Make(std::move(slots), *next_->normalized_f_, next_->schema_->performance);
  if (index == next_->blocks_.size()) next_->blocks_.push_back(nullptr);  // filled by PackFresh
  fresh_.emplace_back(index, std::move(block));
}

void Snapshot::Updater::PackFresh() {
  struct Arena {
    std::vector<float> state;
    std::vector<std::uint32_t> offsets;
  };
  std::sort(fresh_.begin(), fresh_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (fresh_.size() > 1) {
    auto arena = std::make_shared<Arena>();
    std::size_t floats = 0, offsets = 0;
    for (const auto& [index, block] : fresh_) {
      floats += block->state.size();
      offsets += block->offsets.size();
    }
    arena->state.reserve(floats);
    arena->offsets.reserve(offsets);
    for (auto& [index, block] : fresh_) {
      block->hot_state = arena->state.data() + arena->state.size();
      arena->state.insert(arena->state.end(), block->state.begin(), block->state.end());
      block->hot_offsets = arena->offsets.data() + arena->offsets.size();
      arena->offsets.insert(arena->offsets.end(), block->offsets.begin(), block->offsets.end());
      block->state = {};
      block->arena = arena;
    }
  }
  next_->refs_.resize(next_->blocks_.size());
  const std::size_t features = next_->schema_->state.size();
  const std::size_t groups = (next_->blocks_.size() + kBoxGroup - 1) / kBoxGroup;
  next_->boxes_.resize(groups * kBoxGroup * 3 * features);
  for (auto& [index, block] : fresh_) {
    for (std::size_t f = 0; f < features; ++f) {
      next_->boxes_[BoxAt(index, 0, f, features)] = block->lo[f];
      next_->boxes_[BoxAt(index, 1, f, features)] = block->hi[f];
      next_->boxes_[BoxAt(index, 2, f, features)] = block->has_missing[f] ? 1.0f : 0.0f;
    }
    next_->refs_[index] = {block->hot_state,        block->hot_offsets,
                           block->capacity,         static_cast<std::uint32_t>(block->configs.size()),
                           block->setup_bits,       block->task.data(),
                           block->lane_boxes.data(), block->lane_groups()};
    next_->blocks_[index] = std::move(block);
  }
  fresh_.clear();
}

std::shared_ptr<const Snapshot> Snapshot::Updater::Finish() {
  // Touched blocks: configurations left without slots lose their block; an overfull block is
  // split at configuration boundaries, the tail parts appended.
  for (auto& [index, slots] : touched_) {
    for (std::uint32_t config : next_->blocks_[index]->configs) {
      next_->config_block_.Set(config, kNoBlock);
    }
    std::vector<std::vector<Slot>> parts(1);
    for (std::size_t j = 0; j < slots.size(); ++j) {
      bool boundary = j > 0 && slots[j].config != slots[j - 1].config;
      if (boundary && slots.size() > kMaxBlockSlots && parts.back().size() >= kBlockSlots) {
        parts.emplace_back();
      }
      parts.back().push_back(std::move(slots[j]));
    }
    Publish(index, std::move(parts[0]));
    for (std::size_t p = 1; p < parts.size(); ++p) {
      Publish(static_cast<std::uint32_t>(next_->blocks_.size()), std::move(parts[p]));
    }
  }

  // New configurations, along the Morton curve, into the open tail block and then new blocks.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
  for (const auto& [config, slots] : pending_) {
    if (!slots.empty()) order.emplace_back(MortonKey(slots), config);
  }
  std::sort(order.begin(), order.end());
  std::vector<Slot> current;
  auto target = static_cast<std::uint32_t>(next_->blocks_.size());
  if (!order.empty() && !next_->blocks_.empty() &&
      next_->blocks_.back()->size < kBlockSlots && !touched_.count(target - 1)) {
    --target;
    current = next_->blocks_.back()->slots;
  }
  for (const auto& [key, config] : order) {
    std::vector<Slot>& slots = pending_[config];
    if (!current.empty() && current.size() + slots.size() > kBlockSlots) {
      Publish(target, std::move(current));
      current.clear();
      target = static_cast<std::uint32_t>(next_->blocks_.size());
    }
    for (Slot& slot : slots) current.push_back(std::move(slot));
  }
  if (!current.empty()) Publish(target, std::move(current));

  PackFresh();
  next_->configs_.Seal();
  next_->config_block_.Seal();
  return next_;
}

}  // namespace bblib::query
