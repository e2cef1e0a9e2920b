// JSON form of the maturity statistics (SPEC section 6): {"counts": {...}, "histograms": [...],
// "boxplots": [...], "coverage": {...}}. Deterministic; thread-safe.
#pragma once

#include <string>

#include "core/maturity.h"
#include "core/schema.h"
#include "core/counts.h"

namespace bblib {

std::string EncodeMaturityJson(const Schema& schema, const Counts& counts,
                               const Maturity& maturity);

}  // namespace bblib
