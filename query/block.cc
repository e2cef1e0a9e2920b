#include "query/block.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/check.h"
#include "query/cell_codes.h"

namespace bblib::query {

std::shared_ptr<Block> Block::Make(std::vector<Slot> slots,
                                         const std::vector<std::vector<float>>& normalized,
                                         const std::vector<PerformanceFeature>& performance) {
  auto block = std::make_shared<Block>();
  const std::size_t features = normalized.size();
  const auto size = static_cast<std::uint32_t>(slots.size());
  block->size = size;
  block->capacity = std::max<std::uint32_t>(kLane, (size + kLane - 1) / kLane * kLane);
  block->state_features = features;
  block->state.assign(features * block->capacity, 0.0f);
  block->lo.assign(features, 2.0f);
  block->hi.assign(features, -1.0f);
  block->has_missing.assign(features, 0);
  block->setup.assign(block->capacity, 0);
  block->task.assign(performance.size() * block->capacity, kMissingValue);

  // Hot arrays: normalized bin centers feature-major, the bounding box, setup ids.
  for (std::uint32_t j = 0; j < size; ++j) {
    const Slot& slot = slots[j];
    BBLIB_CHECK(slot.bins.size() == features);
    for (std::size_t f = 0; f < features; ++f) {
      float value = kMissingValue;
      if (slot.bins[f] >= 0) {
        BBLIB_CHECK(static_cast<std::size_t>(slot.bins[f]) < normalized[f].size());
        value = normalized[f][static_cast<std::size_t>(slot.bins[f])];
        block->lo[f] = std::min(block->lo[f], value);
        block->hi[f] = std::max(block->hi[f], value);
      } else {
        block->has_missing[f] = 1;
      }
      block->state[f * block->capacity + j] = value;
    }
    BBLIB_CHECK(slot.stats.size() == performance.size());
    for (std::size_t p = 0; p < performance.size(); ++p) {
      if (!slot.stats[p].empty()) {
        block->task[p * block->capacity + j] =
            static_cast<float>(performance[p].Normalize(slot.stats[p].mean));
      }
    }
    block->setup[j] = slot.setup;
    block->setup_bits |= std::uint64_t{1} << std::min<std::uint16_t>(slot.setup, 63);
  }

  // Padding repeats the last slot's state and means, so that a maximum over the whole
  // capacity (the scan's block bounds) equals the maximum over the used slots.
  for (std::size_t f = 0; size > 0 && f < features; ++f) {
    float* column = block->state.data() + f * block->capacity;
    std::fill(column + size, column + block->capacity, column[size - 1]);
  }
  for (std::size_t p = 0; size > 0 && p < performance.size(); ++p) {
    float* column = block->task.data() + p * block->capacity;
    std::fill(column + size, column + block->capacity, column[size - 1]);
  }

  // Lane boxes over the used slots of each lane (padding repeats the last slot), quantized
  // outward with a margin larger than the fp32 rounding of the scan's dequantization.
  block->lane_boxes.assign(std::size_t{block->lane_groups()} * features, LaneBoxLine{});
  for (std::uint32_t lane = 0; lane < block->lane_groups() * kLane; ++lane) {
    for (std::size_t f = 0; f < features; ++f) {
      double lo = 2.0, hi = -1.0;
      bool missing = false;
      for (std::uint32_t j = lane * kLane; j < std::min(size, (lane + 1) * kLane); ++j) {
        const float value = block->state[f * block->capacity + j];
        if (value == kMissingValue) {
          missing = true;
        } else {
          lo = std::min(lo, static_cast<double>(value));
          hi = std::max(hi, static_cast<double>(value));
        }
      }
      LaneBoxLine& line = block->lane_boxes[lane / kLane * features + f];
      const std::uint32_t at = lane % kLane;
      line.lo[at] = lo > hi ? 255 : static_cast<std::uint8_t>(std::clamp(std::floor(lo * 255.0 - 1e-3), 0.0, 255.0));
      line.hi[at] = lo > hi ? 0 : static_cast<std::uint8_t>(std::clamp(std::ceil(hi * 255.0 + 1e-3), 0.0, 255.0));
      line.missing[at] = missing ? 1 : 0;
    }
  }

  // Configuration runs: slots of one configuration are adjacent.
  for (std::uint32_t j = 0; j < size; ++j) {
    if (j == 0 || slots[j].config != slots[j - 1].config) {
      block->configs.push_back(slots[j].config);
      block->offsets.push_back(j);
    }
  }
  block->offsets.push_back(size);
  block->slot_configs.resize(size);
  for (std::uint32_t j = 0; j < size; ++j) block->slot_configs[j] = slots[j].config;
  block->runs_by_config.resize(block->configs.size());
  for (std::uint32_t r = 0; r < block->configs.size(); ++r) block->runs_by_config[r] = r;
  std::sort(block->runs_by_config.begin(), block->runs_by_config.end(),
            [&](std::uint32_t a, std::uint32_t b) {
              return std::tie(block->configs[a], a) < std::tie(block->configs[b], b);
            });
  block->run_keys.resize(block->runs_by_config.size());
  for (std::size_t i = 0; i < block->run_keys.size(); ++i) {
    block->run_keys[i] = block->configs[block->runs_by_config[i]];
  }
  block->slot_bins.resize(std::size_t{size} * features);
  for (std::uint32_t j = 0; j < size; ++j) {
    std::copy(slots[j].bins.begin(), slots[j].bins.end(),
              block->slot_bins.begin() + static_cast<std::ptrdiff_t>(j * features));
  }
  block->same_context.assign(size, 0);
  for (std::uint32_t j = 1; j < size; ++j) {
    block->same_context[j] =
        slots[j].config == slots[j - 1].config && slots[j].bins == slots[j - 1].bins;
  }
  block->context_setups.assign(size, 0);
  for (std::uint32_t run = 0; run < size;) {
    std::uint32_t run_end = run + 1;
    while (run_end < size && block->same_context[run_end]) ++run_end;
    std::uint64_t bits = 0;
    for (std::uint32_t t = run; t < run_end; ++t) {
      bits |= std::uint64_t{1} << std::min<std::uint16_t>(slots[t].setup, 63);
    }
    std::fill(block->context_setups.begin() + run, block->context_setups.begin() + run_end, bits);
    run = run_end;
  }
  EncodeCells(slots, performance, *block);
  block->slots = std::move(slots);
  block->hot_state = block->state.data();
  block->hot_offsets = block->offsets.data();
  block->hot_codes = block->codes.data();
  return block;
}

std::pair<const std::uint32_t*, const std::uint32_t*> Block::Runs(std::uint32_t config) const {
  const std::uint32_t* keys = run_keys.data();
  const std::uint32_t* first = std::lower_bound(keys, keys + run_keys.size(), config);
  const std::uint32_t* last = first;
  while (last != keys + run_keys.size() && *last == config) ++last;
  return {runs_by_config.data() + (first - keys), runs_by_config.data() + (last - keys)};
}

}  // namespace bblib::query
