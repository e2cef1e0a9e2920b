#include "storage/file_check.h"

#include <sys/stat.h>

#include <array>
#include <cstring>
#include <fstream>

namespace bblib {

namespace {

std::uint32_t BigEndian(const unsigned char* bytes, int size) {
  std::uint32_t value = 0;
  for (int i = 0; i < size; ++i) value = (value << 8) | bytes[i];
  return value;
}

}  // namespace

Status CheckSqliteHeader(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return NotFound(path + " does not exist");
  if (!S_ISREG(info.st_mode)) return DataLoss(path + " is not a regular file");
  auto size = static_cast<std::uint64_t>(info.st_size);
  if (size == 0) return Status::Ok();
  std::array<unsigned char, 100> header{};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(header.data()), header.size());
  // SQLite file format, section 1.3: the 16-byte magic string "SQLite format 3\0".
  if (in.gcount() < 100 || std::memcmp(header.data(), "SQLite format 3", 16) != 0) {
    return DataLoss(path + " is corrupt or not a bblib library: not an SQLite database");
  }
  // Page size at offset 16 (1 means 65536); in-header page count at 28, valid when the
  // version-valid-for number (92) equals the change counter (24).
  std::uint32_t page_size = BigEndian(header.data() + 16, 2);
  if (page_size == 1) page_size = 65536;
  if (page_size < 512 || (page_size & (page_size - 1)) != 0) {
    return DataLoss(path + " is corrupt: bad page size in its header");
  }
  std::uint32_t pages = BigEndian(header.data() + 28, 4);
  bool count_valid = BigEndian(header.data() + 92, 4) == BigEndian(header.data() + 24, 4);
  // A -wal file may hold pages beyond the main file; only a lone main file is checked.
  struct stat wal {};
  bool has_wal = ::stat((path + "-wal").c_str(), &wal) == 0 && wal.st_size > 0;
  if (count_valid && !has_wal &&
      static_cast<std::uint64_t>(pages) * page_size > size) {
    return DataLoss(path + " is truncated: its header counts " + std::to_string(pages) +
                    " pages of " + std::to_string(page_size) + " bytes, the file has " +
                    std::to_string(size) + " bytes");
  }
  return Status::Ok();
}

Status CheckApplicationId(Connection* connection, bool* is_new) {
  BBLIB_ASSIGN_OR_RETURN(std::int64_t app_id, connection->QueryInt("PRAGMA application_id"));
  BBLIB_ASSIGN_OR_RETURN(std::int64_t tables,
                         connection->QueryInt("SELECT count(*) FROM sqlite_schema"));
  BBLIB_ASSIGN_OR_RETURN(std::int64_t version, connection->QueryInt("PRAGMA user_version"));
  *is_new = app_id == 0 && tables == 0 && version == 0;
  if (*is_new || app_id == kApplicationId) return Status::Ok();
  return DataLoss(connection->display() + " is not a bblib library");
}

}  // namespace bblib
