// A readable text rendering of a query Answer (`bblib query --table`): the choice, the ranked
// candidates with their similarities and e_max, the rejected ones, the predicted performance
// and the explanation. Deterministic (fixed precision); pure function, thread-safe.
#pragma once

#include <string>

#include "core/query_request.h"
#include "core/schema.h"

namespace bblib::query {

std::string RenderAnswerTable(const Answer& answer, const Schema& schema);

}  // namespace bblib::query
