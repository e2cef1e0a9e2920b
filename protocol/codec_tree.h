// Internal to protocol/: the tree-level codecs of SPEC section 5's bodies, shared by the text
// codecs of json_codec.h (HTTP bodies) and by the library document (JSON and YAML). Decoders
// never throw: wrong types are kInvalidArgument, schema breaches and unknown names
// kUnprocessable, each naming the field as a JSON pointer below `base`. Thread-safe.
#pragma once

#include <string>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/evaluation.h"
#include "core/experience.h"
#include "core/schema.h"
#include "protocol/json_codec.h"
#include "protocol/json_tree.h"

namespace bblib::protocol {

Result<Schema> DecodeSchema(const Json& body, const std::string& base, const ReadOptions& options);
// One feature object of a schema body (not validated against the rest of the schema).
Status DecodeStateFeature(const Json& body, const std::string& base, const ReadOptions& options,
                          StateFeature* out);
Status DecodePerformanceFeature(const Json& body, const std::string& base,
                                const ReadOptions& options, PerformanceFeature* out);
Json EncodeSchema(const Schema& schema);

// `label` names the source for errors inside a graph (passed to ParseBagelGraph).
Result<Behavior> DecodeBehavior(const Json& body, const std::string& base,
                                const ReadOptions& options, const std::string& label);
Json EncodeBehavior(const Behavior& behavior);
// A nested parameter object into a flat dotted-path map.
Status DecodeParameters(const Json& body, const std::string& base, ParameterMap* out);
Json EncodeParameters(const ParameterMap& parameters);

// With `allow_definitions`, an inline configuration's "definitions" (behavior bodies) are read
// into `definitions`.
Result<ConfigurationSpec> DecodeConfiguration(const Json& body, const std::string& base,
                                              const ReadOptions& options,
                                              std::vector<Behavior>* definitions);
Json EncodeConfiguration(const ConfigurationSpec& configuration);

// Which fields an experience may carry: the HTTP body, or the library document's log entry
// (with origin and commit time, and possibly lacking features added after it was recorded).
enum class ExperienceForm { kRequest, kLibrary };
Result<ExperienceBody> DecodeExperience(const Json& body, const std::string& base,
                                        const Schema& schema, ExperienceForm form,
                                        const ReadOptions& options);
Json EncodeExperience(const Experience& experience, const Schema& schema, ExperienceForm form);

// A library document's aggregate: digest, configuration, setup, source, committed_at_ms, context
// (bin centers, re-discretized when read), n, failures, per feature count/mean/m2/cycle_*.
Json EncodeAggregate(const Aggregate& aggregate, const Schema& schema);
Result<Aggregate> DecodeAggregate(const Json& body, const std::string& base, const Schema& schema,
                                  const ReadOptions& options);

// {"feature": bin center, ...} for the features the context has.
Json EncodeContext(const Context& context, const Schema& schema);
Json EncodeEvaluation(const EvaluationRecord& record, const Schema& schema);
Json EncodeCounts(const Counts& counts);

}  // namespace bblib::protocol
