#include "sim_runner/configuration_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bblib::sim {
namespace {

// Flattens nested maps of numbers into dotted paths; returns false with `bad` at a non-number.
bool Flatten(const YAML::Node& node, const std::string& prefix, ParameterMap* out,
             YAML::Node* bad, std::string* bad_path) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (kv.second.IsMap()) {
      if (!Flatten(kv.second, path, out, bad, bad_path)) return false;
      continue;
    }
    double v = 0;
    if (!kv.second.IsScalar() || !YAML::convert<double>::decode(kv.second, v) ||
        !std::isfinite(v)) {
      *bad = kv.second;
      *bad_path = path;
      return false;
    }
    (*out)[path] = v;
  }
  return true;
}

}  // namespace

Result<NamedGait> ParseConfiguration(const std::string& text, const std::string& file) {
  NamedGait out;
  ParameterMap parameters;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["name"] || !root["parameters"] || !root["parameters"].IsMap())
      return InvalidArgument(file + ": a configuration needs 'name' and a 'parameters' map")
          .With("file", file);
    out.name = root["name"].as<std::string>();
    YAML::Node bad;
    std::string bad_path;
    if (!Flatten(root["parameters"], "", &parameters, &bad, &bad_path)) {
      const std::string line = std::to_string(bad.Mark().line + 1);
      return InvalidArgument(file + ":" + line + ": parameter " + bad_path +
                                 " must be a finite number",
                             "/parameters/" + bad_path)
          .With("file", file)
          .With("line", line);
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgument(file + ": " + e.what())
        .With("file", file)
        .With("line", std::to_string(e.mark.line + 1));
  }
  BBLIB_RETURN_IF_ERROR(ValidateName(out.name, "/name"));
  Result<GaitParams> params = GaitParamsFromParameters(parameters, &out.ignored);
  if (!params.ok()) return params.status().Prefixed(file).With("file", file);
  out.params = *params;
  return out;
}

std::string DataDir() {
  if (const char* env = std::getenv("BBLIB_DATA_DIR"); env != nullptr && *env != 0) return env;
  return BBLIB_DATA_DIR;
}

std::vector<std::string> ListDataFiles(const std::string& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(DataDir() + "/" + folder, ec))
    if (entry.path().extension() == ".yml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Result<std::string> ResolveDataFile(const std::string& name_or_path, const std::string& folder) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(name_or_path, ec)) return name_or_path;
  const std::string shipped = DataDir() + "/" + folder + "/" + name_or_path + ".yml";
  if (std::filesystem::is_regular_file(shipped, ec)) return shipped;
  std::string known;
  for (const std::string& n : ListDataFiles(folder)) known += (known.empty() ? "" : ", ") + n;
  return NotFound("no file or shipped " + folder + " named '" + name_or_path + "' (shipped: " +
                  known + ")");
}

Result<NamedGait> LoadConfiguration(const std::string& name_or_path) {
  BBLIB_ASSIGN_OR_RETURN(const std::string path, ResolveDataFile(name_or_path, "configurations"));
  std::ifstream in(path);
  if (!in) return NotFound("cannot read " + path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseConfiguration(buffer.str(), path);
}

}  // namespace bblib::sim
