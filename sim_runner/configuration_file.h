// Walking-pattern configurations as files (data/configurations/*.yml), in the paper's YAML form
// of a parameter behavior:
//   name: handcrafted
//   type: parameter behavior
//   parameters:
//     walking_speed: {SpeedX: 50, LengthFactor: 0.5, LiftTime: 200, ...}
//     posture: {BodyHeight: 0.25, ...}
// and the lookup of shipped courses and configurations by name. A configuration of the runner
// is one such behavior with weight 1 (merge type wta), named like the behavior. Plain values;
// failures are Status values naming the file, line and parameter.
#pragma once

#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/status.h"
#include "sim_runner/gait_params.h"

namespace bblib::sim {

struct NamedGait {
  std::string name;
  GaitParams params;
  std::vector<std::string> ignored;  // parameters the generator does not know
};

Result<NamedGait> ParseConfiguration(const std::string& text, const std::string& file);

// The data folder: $BBLIB_DATA_DIR if set, else the source tree's data/.
std::string DataDir();
// `name_or_path` if it is a readable file, else DataDir()/<folder>/<name>.yml; NotFound lists
// what is there.
Result<std::string> ResolveDataFile(const std::string& name_or_path, const std::string& folder);
// Names (file stems) of the .yml files in DataDir()/<folder>, sorted.
std::vector<std::string> ListDataFiles(const std::string& folder);

Result<NamedGait> LoadConfiguration(const std::string& name_or_path);

}  // namespace bblib::sim
