// The weights of the autonomous mode's query (issue 7, after the paper): task features turn rate
// 1.0, velocity x 0.8, velocity y 0.2, body height and body width 0, meta features 0.1 except ssm
// and power 0; state features keep the schema's weights unless named. A file (YAML or JSON)
// overrides any of them:
//   state: {step_hazard: 1.0, roughness: 0.5}
//   task: {velocity_x: 1.0, epd: 0.3}
// Names are checked against the case base's schema when the query is built (ServerChooser);
// the file's own errors (not a map, a weight that is not a finite number >= 0) name the file,
// line and field (/task/epd). Plain value, thread-compatible.
#pragma once

#include <map>
#include <string>

#include "core/schema.h"
#include "core/status.h"

namespace bblib::sim {

struct QueryWeights {
  std::map<std::string, double> state;  // overrides of the schema's state weights
  std::map<std::string, double> task = {
      {"turn_rate", 1.0},  {"velocity_x", 0.8},    {"velocity_y", 0.2}, {"body_height", 0.0},
      {"body_width", 0.0}, {"ssm", 0.0},           {"dsa", 0.1},        {"epd", 0.1},
      {"power", 0.0},      {"body_vibration", 0.1}};

  // Every name known to `schema` (field "/state/NAME" or "/task/NAME" otherwise).
  Status CheckAgainst(const Schema& schema) const;
};

// The paper's weights with the file's entries put over them.
Result<QueryWeights> ParseQueryWeights(const std::string& text, const std::string& file);
Result<QueryWeights> LoadQueryWeights(const std::string& path);

}  // namespace bblib::sim
