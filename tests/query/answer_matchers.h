// Compares an engine Answer with the oracle's (similarities within 1e-5, everything else
// exactly, ties the SPEC cannot separate allowed in either order).
#pragma once

#include <string>

#include "core/query_request.h"
#include "oracle.h"

namespace bblib::testing {

// Adds GoogleTest failures naming `label`; returns false when the answers differ.
bool ExpectSameAnswer(const Answer& engine, const OracleResult& oracle, const std::string& label);

}  // namespace bblib::testing
