// Stores an evolved controller in the library through the server (the C++ client): the CTRNN
// as a graph behavior `ctrnn_<label>_s<seed>_<hash8>` (weights, biases and time constants baked
// into the edges and ports), its genome as the parameter behavior `<that>.genome` (the 120-288
// values by name), a configuration of the same name (topology: the graph, behavior: the genome)
// and one experience on it: setup `sim:evolution`, source `evolve_<label>`, state (regime,
// sensor set, start distance), performance (adaptation rate, distance gained, specialization,
// generations). The `evolution` case base is created with EvolutionSchema() when missing.
// Thread-compatible (one writer per thread or calls serialized by the caller). Errors are the
// client's Status, prefixed with what was being stored.
#pragma once

#include <cstdint>
#include <string>

#include "clients/cpp/client.h"
#include "core/schema.h"
#include "core/status.h"
#include "evolution/shaping.h"
#include "evolution/task.h"

namespace bblib::evolution {

inline constexpr const char* kEvolutionCaseBase = "evolution";
inline constexpr const char* kEvolutionSetup = "sim:evolution";

// State: regime [1, 4], sensor_set [0, 9] (0: the regime's own, 1..9: a..i), start_distance
// [0, 10] m. Performance (action): adaptation_rate [0, 10] m, distance_gained [0, 10] m,
// specialization [0, 1], generations [0, 1e7].
Schema EvolutionSchema();

struct StoredRun {
  std::string configuration;
  std::string graph_hash;
};

// Creates the case base when the server lacks it (kConflict from a concurrent creator is fine).
Status EnsureEvolutionCaseBase(client::Client* client);
Result<StoredRun> StoreRun(client::Client* client, const TaskSetup& task, std::uint64_t seed,
                           const ShapingResult& run);

}  // namespace bblib::evolution
