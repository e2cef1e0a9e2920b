// Values between bblib and PostgreSQL: exact text forms of numbers and arrays for statement
// parameters, exact reads of result fields, and the redaction of passwords from a location.
// Doubles travel as their shortest round-trip text (std::to_chars) and come back through
// strtod, so a value stored and read is the same double, bit for bit (PostgreSQL 12+ prints
// float8 shortest-exact as well). Pure functions; thread-safe.
#pragma once

#include <pqxx/pqxx>

#include <cstdint>
#include <string>
#include <vector>

namespace bblib::pg {

using Tx = pqxx::dbtransaction;

// The shortest text that parses back to `value` (finite values only).
std::string Num(double value);
// A PostgreSQL array literal: "{1,2,3}"; NaN doubles become NULL elements.
std::string IntArray(const std::vector<std::int64_t>& values);
std::string DoubleArray(const std::vector<double>& values);
std::string TextArray(const std::vector<std::string>& values);

// Field readers: NULL reads as 0 (numbers) or "" (text).
std::int64_t Int(const pqxx::field& field);
double Double(const pqxx::field& field);
std::string Text(const pqxx::field& field);

// `location` without a password (URL userinfo "user:secret@" and a "password=" parameter).
std::string RedactLocation(const std::string& location);

// True when `location` names a PostgreSQL library (postgresql:// or postgres://).
bool IsPostgresLocation(const std::string& location);

}  // namespace bblib::pg
