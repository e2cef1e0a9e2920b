#include "storage/wal_write_buffer.h"

#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <vector>

namespace bblib {
namespace {

// SQLite's WAL format (https://www.sqlite.org/fileformat2.html#walformat): each frame is a
// 24-byte header followed by a page; header bytes 4-7 hold, big-endian, the database size in
// pages after the commit for a commit frame, and 0 for the other frames.
constexpr int kFrameHeaderBytes = 24;
constexpr std::size_t kMaxBuffered = std::size_t{4} << 20;  // written out when exceeded
// The unix VFS's xWrite masks each write()'s size to 17 bits (os_unix.c, seekAndWriteFd:
// "nBuf &= 0x1ffff"), so the buffer goes out in pieces well below 128 KiB.
constexpr std::size_t kWriteChunk = std::size_t{64} << 10;

std::atomic<long long> g_file_writes{0};
std::atomic<long long> g_sqlite_writes{0};

struct Buffer {
  std::vector<char> bytes;
  sqlite3_int64 offset = 0;          // file offset of bytes[0]
  sqlite3_int64 commit_page_at = -1;  // where the page of the last commit frame header goes
};

// The sqlite3_file SQLite allocates for the shim (szOsFile bytes); the wrapped file follows it.
struct ShimFile {
  sqlite3_file base;
  sqlite3_file* real;
  Buffer* wal;          // WAL files: the write buffer (owned); null for every other file
  ShimFile* wal_file;   // main database files: their open WAL file, or null
  ShimFile* db_file;    // WAL files: the database file that links to them, or null
};
constexpr std::size_t kShimBytes = (sizeof(ShimFile) + 15) / 16 * 16;

sqlite3_vfs* g_real = nullptr;
sqlite3_vfs g_vfs;

ShimFile* Shim(sqlite3_file* file) { return reinterpret_cast<ShimFile*>(file); }
const sqlite3_io_methods* Real(ShimFile* f) { return f->real->pMethods; }

// Writes the buffer out (one call per kWriteChunk bytes); the buffer is empty afterwards, also
// on failure (SQLite then fails the transaction, and frames past the last commit are never
// read).
int Flush(ShimFile* f) {
  Buffer* b = f->wal;
  if (b == nullptr || b->bytes.empty()) return SQLITE_OK;
  int rc = SQLITE_OK;
  for (std::size_t done = 0; done < b->bytes.size() && rc == SQLITE_OK; done += kWriteChunk) {
    std::size_t n = std::min(kWriteChunk, b->bytes.size() - done);
    rc = Real(f)->xWrite(f->real, b->bytes.data() + done, static_cast<int>(n),
                         b->offset + static_cast<sqlite3_int64>(done));
    g_file_writes.fetch_add(1, std::memory_order_relaxed);
  }
  b->bytes.clear();
  return rc;
}

int Close(sqlite3_file* file) {
  ShimFile* f = Shim(file);
  int flushed = Flush(f);
  if (f->db_file != nullptr) f->db_file->wal_file = nullptr;
  if (f->wal_file != nullptr) f->wal_file->db_file = nullptr;
  delete f->wal;
  f->wal = nullptr;
  int rc = Real(f)->xClose(f->real);
  return flushed != SQLITE_OK ? flushed : rc;
}

int Read(sqlite3_file* file, void* out, int amount, sqlite3_int64 offset) {
  ShimFile* f = Shim(file);
  int rc = Flush(f);
  if (rc != SQLITE_OK) return rc;
  return Real(f)->xRead(f->real, out, amount, offset);
}

int Write(sqlite3_file* file, const void* data, int amount, sqlite3_int64 offset) {
  ShimFile* f = Shim(file);
  if (f->wal == nullptr || amount <= 0) return Real(f)->xWrite(f->real, data, amount, offset);
  g_sqlite_writes.fetch_add(1, std::memory_order_relaxed);
  Buffer& b = *f->wal;
  const auto n = static_cast<std::size_t>(amount);
  const char* bytes = static_cast<const char*>(data);
  const sqlite3_int64 end = b.offset + static_cast<sqlite3_int64>(b.bytes.size());
  if (!b.bytes.empty() && offset >= b.offset && offset + amount <= end) {
    std::memcpy(b.bytes.data() + (offset - b.offset), bytes, n);  // rewrites buffered bytes
  } else {
    if (b.bytes.empty() || offset != end || b.bytes.size() + n > kMaxBuffered) {
      int rc = Flush(f);
      if (rc != SQLITE_OK) return rc;
      b.offset = offset;
    }
    b.bytes.insert(b.bytes.end(), bytes, bytes + n);
  }
  if (amount == kFrameHeaderBytes) {
    const auto* h = reinterpret_cast<const unsigned char*>(bytes);
    std::uint32_t commit_size = (std::uint32_t{h[4]} << 24) | (std::uint32_t{h[5]} << 16) |
                                (std::uint32_t{h[6]} << 8) | std::uint32_t{h[7]};
    if (commit_size != 0) b.commit_page_at = offset + kFrameHeaderBytes;
  } else if (offset == b.commit_page_at) {
    b.commit_page_at = -1;
    return Flush(f);  // the commit frame is complete: its transaction goes to the file now
  }
  return SQLITE_OK;
}

int Truncate(sqlite3_file* file, sqlite3_int64 size) {
  ShimFile* f = Shim(file);
  int rc = Flush(f);
  if (rc != SQLITE_OK) return rc;
  return Real(f)->xTruncate(f->real, size);
}

int Sync(sqlite3_file* file, int flags) {
  ShimFile* f = Shim(file);
  int rc = Flush(f);
  if (rc != SQLITE_OK) return rc;
  return Real(f)->xSync(f->real, flags);
}

int FileSize(sqlite3_file* file, sqlite3_int64* size) {
  ShimFile* f = Shim(file);
  int rc = Flush(f);
  if (rc != SQLITE_OK) return rc;
  return Real(f)->xFileSize(f->real, size);
}

int Lock(sqlite3_file* file, int level) { return Real(Shim(file))->xLock(Shim(file)->real, level); }
int Unlock(sqlite3_file* file, int level) {
  return Real(Shim(file))->xUnlock(Shim(file)->real, level);
}
int CheckReservedLock(sqlite3_file* file, int* out) {
  return Real(Shim(file))->xCheckReservedLock(Shim(file)->real, out);
}
int FileControl(sqlite3_file* file, int op, void* arg) {
  return Real(Shim(file))->xFileControl(Shim(file)->real, op, arg);
}
int SectorSize(sqlite3_file* file) { return Real(Shim(file))->xSectorSize(Shim(file)->real); }
int DeviceCharacteristics(sqlite3_file* file) {
  return Real(Shim(file))->xDeviceCharacteristics(Shim(file)->real);
}
int ShmMap(sqlite3_file* file, int page, int size, int extend, void volatile** out) {
  ShimFile* f = Shim(file);
  if (Real(f)->iVersion < 2 || Real(f)->xShmMap == nullptr) return SQLITE_IOERR_SHMMAP;
  return Real(f)->xShmMap(f->real, page, size, extend, out);
}
int ShmLock(sqlite3_file* file, int offset, int n, int flags) {
  ShimFile* f = Shim(file);
  if (Real(f)->iVersion < 2 || Real(f)->xShmLock == nullptr) return SQLITE_IOERR_SHMLOCK;
  return Real(f)->xShmLock(f->real, offset, n, flags);
}
void ShmBarrier(sqlite3_file* file) {
  ShimFile* f = Shim(file);
  // SQLite publishes a commit in the wal-index after this barrier: its frames must be in the
  // file. The commit frame already wrote them out (Write); this only covers the unexpected.
  if (f->wal_file != nullptr) (void)Flush(f->wal_file);
  if (Real(f)->iVersion >= 2 && Real(f)->xShmBarrier != nullptr) Real(f)->xShmBarrier(f->real);
}
int ShmUnmap(sqlite3_file* file, int delete_flag) {
  ShimFile* f = Shim(file);
  if (Real(f)->iVersion < 2 || Real(f)->xShmUnmap == nullptr) return SQLITE_OK;
  return Real(f)->xShmUnmap(f->real, delete_flag);
}
int Fetch(sqlite3_file* file, sqlite3_int64 offset, int amount, void** out) {
  ShimFile* f = Shim(file);
  if (f->wal != nullptr || Real(f)->iVersion < 3 || Real(f)->xFetch == nullptr) {
    *out = nullptr;  // no memory map: SQLite reads with xRead instead
    return SQLITE_OK;
  }
  return Real(f)->xFetch(f->real, offset, amount, out);
}
int Unfetch(sqlite3_file* file, sqlite3_int64 offset, void* page) {
  ShimFile* f = Shim(file);
  if (Real(f)->iVersion < 3 || Real(f)->xUnfetch == nullptr) return SQLITE_OK;
  return Real(f)->xUnfetch(f->real, offset, page);
}

const sqlite3_io_methods kMethods = {
    3,         Close,        Read,     Write,   Truncate,    Sync,
    FileSize,  Lock,         Unlock,   CheckReservedLock,    FileControl,
    SectorSize, DeviceCharacteristics, ShmMap,  ShmLock,     ShmBarrier,
    ShmUnmap,  Fetch,        Unfetch};

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  ShimFile* f = Shim(file);
  f->base.pMethods = nullptr;
  f->real = reinterpret_cast<sqlite3_file*>(reinterpret_cast<char*>(file) + kShimBytes);
  f->wal = nullptr;
  f->wal_file = nullptr;
  f->db_file = nullptr;
  int rc = g_real->xOpen(g_real, name, f->real, flags, out_flags);
  if (f->real->pMethods == nullptr) return rc;  // nothing to close
  f->base.pMethods = &kMethods;
  if (rc != SQLITE_OK) return rc;
  if ((flags & SQLITE_OPEN_WAL) != 0 && name != nullptr) {
    f->wal = new Buffer();
    sqlite3_file* db = sqlite3_database_file_object(name);
    if (db != nullptr && db->pMethods == &kMethods) {
      f->db_file = Shim(db);
      f->db_file->wal_file = f;
    }
  }
  return SQLITE_OK;
}

// The other VFS methods call the wrapped VFS with itself (its xOpen reads its own pAppData).
int Delete(sqlite3_vfs*, const char* name, int sync_dir) {
  return g_real->xDelete(g_real, name, sync_dir);
}
int Access(sqlite3_vfs*, const char* name, int flags, int* out) {
  return g_real->xAccess(g_real, name, flags, out);
}
int FullPathname(sqlite3_vfs*, const char* name, int size, char* out) {
  return g_real->xFullPathname(g_real, name, size, out);
}
void* DlOpen(sqlite3_vfs*, const char* name) { return g_real->xDlOpen(g_real, name); }
void DlError(sqlite3_vfs*, int size, char* out) { g_real->xDlError(g_real, size, out); }
void (*DlSym(sqlite3_vfs*, void* handle, const char* symbol))(void) {
  return g_real->xDlSym(g_real, handle, symbol);
}
void DlClose(sqlite3_vfs*, void* handle) { g_real->xDlClose(g_real, handle); }
int Randomness(sqlite3_vfs*, int size, char* out) { return g_real->xRandomness(g_real, size, out); }
int Sleep(sqlite3_vfs*, int microseconds) { return g_real->xSleep(g_real, microseconds); }
int CurrentTime(sqlite3_vfs*, double* out) { return g_real->xCurrentTime(g_real, out); }
int GetLastError(sqlite3_vfs*, int size, char* out) {
  return g_real->xGetLastError != nullptr ? g_real->xGetLastError(g_real, size, out) : 0;
}
int CurrentTimeInt64(sqlite3_vfs*, sqlite3_int64* out) {
  return g_real->xCurrentTimeInt64(g_real, out);
}

}  // namespace

const char* WalWriteBufferVfs() {
  static std::once_flag once;
  static const char* name = nullptr;
  std::call_once(once, [] {
    g_real = sqlite3_vfs_find(nullptr);
    if (g_real == nullptr || g_real->iVersion < 2 || g_real->xCurrentTimeInt64 == nullptr) return;
    g_vfs = sqlite3_vfs{};
    g_vfs.iVersion = 2;
    g_vfs.szOsFile = static_cast<int>(kShimBytes) + g_real->szOsFile;
    g_vfs.mxPathname = g_real->mxPathname;
    g_vfs.zName = "bblib-wal-write-buffer";
    g_vfs.xOpen = Open;
    g_vfs.xDelete = Delete;
    g_vfs.xAccess = Access;
    g_vfs.xFullPathname = FullPathname;
    g_vfs.xDlOpen = DlOpen;
    g_vfs.xDlError = DlError;
    g_vfs.xDlSym = DlSym;
    g_vfs.xDlClose = DlClose;
    g_vfs.xRandomness = Randomness;
    g_vfs.xSleep = Sleep;
    g_vfs.xCurrentTime = CurrentTime;
    g_vfs.xGetLastError = GetLastError;
    g_vfs.xCurrentTimeInt64 = CurrentTimeInt64;
    if (sqlite3_vfs_register(&g_vfs, /*makeDflt=*/0) == SQLITE_OK) name = g_vfs.zName;
  });
  return name;
}

WalWriteBufferCounters WalWriteBufferStats() {
  return {g_file_writes.load(std::memory_order_relaxed),
          g_sqlite_writes.load(std::memory_order_relaxed)};
}

}  // namespace bblib
