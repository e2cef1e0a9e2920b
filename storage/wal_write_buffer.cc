#include "storage/wal_write_buffer.h"

#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

namespace bblib {
namespace {

// SQLite's WAL format (https://www.sqlite.org/fileformat2.html#walformat): each frame is a
// 24-byte header followed by a page; header bytes 4-7 hold, big-endian, the database size in
// pages after the commit for a commit frame, and 0 for the other frames.
constexpr int kFrameHeaderBytes = 24;
constexpr std::size_t kMaxBuffered = std::size_t{4} << 20;  // written out when exceeded
constexpr std::size_t kKeptCapacity = std::size_t{1} << 20;  // released above this after a flush
// The unix VFS's xWrite masks each write()'s size to 17 bits (os_unix.c, seekAndWriteFd:
// "nBuf &= 0x1ffff"), so the buffer goes out in pieces well below 128 KiB.
constexpr std::size_t kWriteChunk = std::size_t{64} << 10;
// sqlite3OsShmLock's slot of WAL_WRITE_LOCK (wal.c: "#define WAL_WRITE_LOCK 0").
constexpr int kWalWriteLock = 0;

std::atomic<long long> g_file_writes{0};
std::atomic<long long> g_sqlite_writes{0};
std::atomic<long long> g_direct_writes{0};
std::atomic<long long> g_barrier_flushes{0};
std::atomic<long long> g_dropped_bytes{0};

struct Buffer {
  std::vector<char> bytes;
  sqlite3_int64 offset = 0;           // file offset of bytes[0]
  sqlite3_int64 high = 0;             // end of the highest write since the write lock was taken
  sqlite3_int64 commit_page_at = -1;  // where the page of the last commit frame header goes
  bool buffering = true;  // false without SQLITE_IOCAP_POWERSAFE_OVERWRITE: every write direct
  bool failed = false;    // a flush at xShmBarrier failed: every later xWrite and xSync fails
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

// Empties the buffer; above kKeptCapacity its memory goes too (noexcept: swap).
void Clear(Buffer* b) {
  b->bytes.clear();
  if (b->bytes.capacity() > kKeptCapacity) std::vector<char>().swap(b->bytes);
}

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
  Clear(b);
  return rc;
}

// Forgets what is buffered, at the start and the end of a write transaction: every commit went
// out with its commit frame (or at the latest at xShmBarrier, before SQLite published it), so
// what is left belongs to a transaction SQLite rolled back (sqlite3WalUndo does no file I/O).
// Writing it after WAL_WRITE_LOCK is released could overwrite frames another writer committed.
void Drop(ShimFile* wal_file) {
  Buffer* b = wal_file->wal;
  g_dropped_bytes.fetch_add(static_cast<long long>(b->bytes.size()), std::memory_order_relaxed);
  Clear(b);
  b->high = 0;
  b->commit_page_at = -1;
}

int Close(sqlite3_file* file) {
  ShimFile* f = Shim(file);
  int flushed = Flush(f);  // empty unless the WAL is in locking_mode EXCLUSIVE (lock still held)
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

// A WAL write: appended to the buffer when it extends the WAL past every byte written in this
// write transaction, written through otherwise (after the buffer, keeping SQLite's order).
int WalWrite(ShimFile* f, const char* bytes, int amount, sqlite3_int64 offset) {
  Buffer& b = *f->wal;
  if (offset == 0) {  // the WAL header: a new WAL begins (locking_mode EXCLUSIVE takes no locks)
    int rc = Flush(f);
    if (rc != SQLITE_OK) return rc;
    b.high = 0;
  }
  if (!b.buffering || offset < b.high) {
    // Frames SQLite rewrites (a page written again in the same transaction, the checksums of
    // walRewriteChecksums after the commit page, frames after ROLLBACK TO): no xSync follows
    // under synchronous NORMAL, so their error has to come back from this very call.
    int rc = Flush(f);
    if (rc != SQLITE_OK) return rc;
    g_direct_writes.fetch_add(1, std::memory_order_relaxed);
    g_file_writes.fetch_add(1, std::memory_order_relaxed);
    b.high = std::max(b.high, offset + amount);
    return Real(f)->xWrite(f->real, bytes, amount, offset);
  }
  const sqlite3_int64 end = b.offset + static_cast<sqlite3_int64>(b.bytes.size());
  const auto n = static_cast<std::size_t>(amount);
  if (b.bytes.empty() || offset != end || b.bytes.size() + n > kMaxBuffered) {
    int rc = Flush(f);
    if (rc != SQLITE_OK) return rc;
    b.offset = offset;
  }
  b.bytes.insert(b.bytes.end(), bytes, bytes + n);
  b.high = offset + amount;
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

int Write(sqlite3_file* file, const void* data, int amount, sqlite3_int64 offset) {
  ShimFile* f = Shim(file);
  if (f->wal == nullptr || amount <= 0) return Real(f)->xWrite(f->real, data, amount, offset);
  g_sqlite_writes.fetch_add(1, std::memory_order_relaxed);
  if (f->wal->failed) return SQLITE_IOERR_WRITE;
  try {
    return WalWrite(f, static_cast<const char*>(data), amount, offset);
  } catch (...) {  // std::bad_alloc of the buffer: no exception may cross SQLite's C frames
    return SQLITE_IOERR_NOMEM;
  }
}

int Truncate(sqlite3_file* file, sqlite3_int64 size) {
  ShimFile* f = Shim(file);
  int rc = Flush(f);
  if (rc != SQLITE_OK) return rc;
  return Real(f)->xTruncate(f->real, size);
}

int Sync(sqlite3_file* file, int flags) {
  ShimFile* f = Shim(file);
  if (f->wal != nullptr && f->wal->failed) return SQLITE_IOERR_WRITE;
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
  ShimFile* f = Shim(file);
  int rc = Flush(f);  // a WAL's file controls (size hints) may look at the file
  if (rc != SQLITE_OK) return rc;
  return Real(f)->xFileControl(f->real, op, arg);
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
// The database file's wal-index locks. A write transaction holds WAL_WRITE_LOCK (slot 0,
// exclusive) from sqlite3WalBeginWriteTransaction to sqlite3WalEndWriteTransaction; the buffer
// is empty outside it (Drop).
int ShmLock(sqlite3_file* file, int offset, int n, int flags) {
  ShimFile* f = Shim(file);
  if (Real(f)->iVersion < 2 || Real(f)->xShmLock == nullptr) return SQLITE_IOERR_SHMLOCK;
  const bool write_lock = offset == kWalWriteLock && n >= 1 && f->wal_file != nullptr &&
                          f->wal_file->wal != nullptr;
  if (write_lock && flags == (SQLITE_SHM_UNLOCK | SQLITE_SHM_EXCLUSIVE)) Drop(f->wal_file);
  int rc = Real(f)->xShmLock(f->real, offset, n, flags);
  if (write_lock && rc == SQLITE_OK && flags == (SQLITE_SHM_LOCK | SQLITE_SHM_EXCLUSIVE)) {
    Drop(f->wal_file);  // empty already; resets the highest offset for the new transaction
  }
  return rc;
}
void ShmBarrier(sqlite3_file* file) {
  ShimFile* f = Shim(file);
  // SQLite publishes a commit in the wal-index after this barrier: its frames must be in the
  // file. The commit frame already wrote them out (WalWrite); this only covers the unexpected,
  // and its error, which this call cannot return, fails every later write and sync of the WAL
  // (nothing more is acknowledged on a WAL that lacks published frames).
  ShimFile* wal = f->wal_file;
  if (wal != nullptr && wal->wal != nullptr && !wal->wal->bytes.empty()) {
    g_barrier_flushes.fetch_add(1, std::memory_order_relaxed);
    if (Flush(wal) != SQLITE_OK) wal->wal->failed = true;
  }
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
    f->wal = new (std::nothrow) Buffer();
    if (f->wal == nullptr) {
      Real(f)->xClose(f->real);
      f->base.pMethods = nullptr;
      return SQLITE_IOERR_NOMEM;
    }
    sqlite3_file* db = sqlite3_database_file_object(name);
    if (db != nullptr && db->pMethods == &kMethods) {
      f->db_file = Shim(db);
      f->db_file->wal_file = f;
      // Without power-safe overwrite SQLite pads a commit to a sector boundary and syncs in
      // its middle (wal.c, walWriteToLog): too many cases; write everything through.
      int dc = Real(f->db_file)->xDeviceCharacteristics(f->db_file->real);
      f->wal->buffering = (dc & SQLITE_IOCAP_POWERSAFE_OVERWRITE) != 0;
    } else {
      f->wal->buffering = false;  // no database file to watch the locks and barrier of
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
          g_sqlite_writes.load(std::memory_order_relaxed),
          g_direct_writes.load(std::memory_order_relaxed),
          g_barrier_flushes.load(std::memory_order_relaxed),
          g_dropped_bytes.load(std::memory_order_relaxed)};
}

}  // namespace bblib
