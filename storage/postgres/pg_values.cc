#include "storage/postgres/pg_values.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

namespace bblib::pg {

std::string Num(double value) {
  char buffer[64];
  auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error != std::errc()) return "NaN";
  return std::string(buffer, end);
}

std::string IntArray(const std::vector<std::int64_t>& values) {
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out.push_back(',');
    out += std::to_string(values[i]);
  }
  return out + "}";
}

std::string DoubleArray(const std::vector<double>& values) {
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out.push_back(',');
    out += std::isnan(values[i]) ? std::string("NULL") : Num(values[i]);
  }
  return out + "}";
}

std::string TextArray(const std::vector<std::string>& values) {
  // Array element quoting (PostgreSQL manual, 8.15.6): double quotes, with \ and " escaped.
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out.push_back(',');
    out.push_back('"');
    for (char c : values[i]) {
      if (c == '"' || c == '\\') out.push_back('\\');
      out.push_back(c);
    }
    out.push_back('"');
  }
  return out + "}";
}

std::int64_t Int(const pqxx::field& field) {
  if (field.is_null()) return 0;
  return std::strtoll(field.c_str(), nullptr, 10);
}

double Double(const pqxx::field& field) {
  if (field.is_null()) return 0;
  return std::strtod(field.c_str(), nullptr);
}

std::string Text(const pqxx::field& field) {
  if (field.is_null()) return "";
  return std::string(field.c_str(), field.size());
}

std::string RedactLocation(const std::string& location) {
  std::string out = location;
  std::size_t scheme = out.find("://");
  if (scheme != std::string::npos) {
    std::size_t start = scheme + 3;
    std::size_t end = out.find_first_of("/?", start);
    std::size_t at = out.rfind('@', end == std::string::npos ? out.size() : end);
    if (at != std::string::npos && at >= start) {
      std::size_t colon = out.find(':', start);
      if (colon != std::string::npos && colon < at) out.replace(colon, at - colon, ":***");
    }
  }
  std::size_t password = out.find("password=");
  if (password != std::string::npos) {
    std::size_t value = password + 9;
    std::size_t end = out.find_first_of("& ", value);
    out.replace(value, (end == std::string::npos ? out.size() : end) - value, "***");
  }
  return out;
}

bool IsPostgresLocation(const std::string& location) {
  return location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0;
}

}  // namespace bblib::pg
