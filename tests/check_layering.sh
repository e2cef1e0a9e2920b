#!/usr/bin/env bash
# Checks the layering of docs/architecture.md on every #include line of each component folder.
set -u
root=${1:-.}
cd "$root" || exit 2
fail=0

# forbid FOLDER REGEX WHY: no file under FOLDER may include a header matching REGEX.
forbid() {
  local folder=$1 regex=$2 why=$3
  [ -d "$folder" ] || return 0
  local hits
  hits=$(grep -rnE "^[[:space:]]*#[[:space:]]*include[[:space:]]*[<\"]($regex)" "$folder" \
           --include='*.h' --include='*.cc' --include='*.hpp' --include='*.cpp' || true)
  if [ -n "$hits" ]; then
    echo "layering: $folder must not include $why:"
    echo "$hits"
    fail=1
  fi
}

sqlite='sqlite3\.h|storage/'
http='httplib\.h|server/'
json='nlohmann/|protocol/'
yaml='yaml-cpp/'

forbid core "$sqlite|$http|$json|$yaml|query/|clients/|sim_runner/|Eigen/|ode/" "SQLite, HTTP, JSON, YAML or other components (std only)"
forbid storage "$http|$json|$yaml|query/|clients/|sim_runner/" "HTTP, JSON or YAML headers"
forbid query "$sqlite|$http|$json|$yaml|clients/|sim_runner/" "SQLite, HTTP or JSON headers"
forbid protocol "$sqlite|$http|query/|clients/|sim_runner/" "SQLite, HTTP, storage or query headers"
forbid report "$sqlite|$http|$json|$yaml|query/|clients/|sim_runner/|storage/" "anything but core (std only)"
forbid sim_runner "$sqlite" "storage (it is a client of the server)"
forbid clients/cpp "$sqlite" "storage"
forbid evolution "$sqlite|$json|$yaml|server/|query/|sim_runner/" "storage, server, JSON/YAML or sim_runner (a client of the server)"

# nlohmann-json only in protocol/ (STYLE.md: the only nlohmann user), plus tests and tools.
for folder in core storage query server clients sim_runner evolution; do
  forbid "$folder" "nlohmann/" "nlohmann-json (protocol/ is its only user)"
done

if [ $fail -eq 0 ]; then echo "layering ok"; fi
exit $fail
