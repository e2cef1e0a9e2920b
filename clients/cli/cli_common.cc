#include "clients/cli/cli_common.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace bblib::cli {

int Fail(const Status& status) {
  std::fprintf(stderr, "bblib: error: %s\n", status.ToString().c_str());
  return 1;
}

bool IsDatabaseUrl(const std::string& location) {
  return location.find("://") != std::string::npos;
}

Result<std::unique_ptr<Store>> OpenForWrite(const DbOptions& db, bool create) {
  OpenOptions options;
  options.create = create;
  options.sync = db.sync == "normal" ? SyncMode::kNormal : SyncMode::kFull;
  options.hold_writer_lock = true;
  if (!create && !IsDatabaseUrl(db.db) && !std::filesystem::exists(db.db)) {
    return NotFound(db.db + " does not exist (create it with: bblib init --db " + db.db + ")");
  }
  return OpenStore(db.db, options);
}

Result<std::unique_ptr<Store>> OpenForRead(const std::string& path) {
  if (!IsDatabaseUrl(path) && !std::filesystem::exists(path)) {
    return NotFound(path + " does not exist");
  }
  OpenOptions options;
  options.read_only = true;
  options.create = false;
  return OpenStore(path, options);
}

// Writes next to the target and renames, so a failed write leaves no half file; "" is stdout.
Status WriteOutput(const std::string& path, const std::string& text) {
  if (path.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return Status::Ok();
  }
  // Write next to the target and rename, so a failed export leaves no half file.
  std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.good()) return InvalidArgument("cannot write " + path);
  }
  std::error_code error;
  std::filesystem::rename(tmp, path, error);
  if (error) return InvalidArgument("cannot write " + path + ": " + error.message());
  return Status::Ok();
}

Result<std::string> ReadInput(const std::string& path) {
  std::ostringstream text;
  if (path == "-") {
    text << std::cin.rdbuf();
    return text.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.good()) return NotFound("cannot read " + path);
  text << in.rdbuf();
  return text.str();
}

static bool LooksNumeric(const std::string& cell) {
  if (cell.empty()) return false;
  return std::all_of(cell.begin(), cell.end(), [](char c) {
    return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '%' || c == 'e' || c == '+';
  });
}

std::string RenderTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  std::string out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::string pad(widths[i] - row[i].size(), ' ');
      if (i > 0) line += "  ";
      line += (r > 0 && i > 0 && LooksNumeric(row[i])) ? pad + row[i] : row[i] + pad;
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
    if (r == 0) {
      std::size_t total = 0;
      for (std::size_t i = 0; i < widths.size(); ++i) total += widths[i] + (i > 0 ? 2 : 0);
      out += std::string(total, '-') + "\n";
    }
  }
  return out;
}

std::vector<std::string> CountCells(const Counts& c) {
  return {std::to_string(c.behaviors),   std::to_string(c.configurations),
          std::to_string(c.contexts),    std::to_string(c.evaluations),
          std::to_string(c.experiences), std::to_string(c.aggregates)};
}

}  // namespace bblib::cli
