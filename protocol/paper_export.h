// Export in the paper's YAML form (SPEC section 7, `bblib export --format paper`): one document
// per parameter behavior (`type: parameter behavior`) and one per configuration with its context
// evaluations (`state:` an inline map of bin centers, performance `[mean, std, unit]` with
// std = sqrt(m2/n), and a fourth element, the mean cycle std, where it is not 0). Graph
// behaviors are not written (a configuration names its topology). Deterministic: behaviors and
// configurations by name, evaluations by setup then context. Thread-safe (pure function).
#pragma once

#include <string>
#include <vector>

#include "core/evaluation.h"
#include "core/library.h"

namespace bblib {

std::string EncodePaperYaml(const CaseBaseContent& content,
                            const std::vector<EvaluationRecord>& evaluations);

}  // namespace bblib
