// WalWriteBufferVfs: an SQLite VFS shim over the default VFS that writes a transaction's WAL
// frames with one pwrite per 64 KiB instead of two per frame.
//
// Why: SQLite appends each WAL frame with two writes (the 24-byte frame header, then the page),
// so a group commit of 32 experiences (about 90 frames) costs about 180 pwrite calls before its
// fsync. On this machine's ext4 that was 0.64-0.84 ms of CPU per commit with its fdatasync (and
// more wall time), against 0.21-0.35 ms for the same bytes in 64 KiB writes (a probe of 90
// frames per commit; docs/perf-s5-ingest.md).
//
// What it does, for files SQLite opens as a WAL (SQLITE_OPEN_WAL) and nothing else:
// - Sequential writes are appended to a memory buffer (capped; a full buffer is written out).
// - The buffer is written out (a pwrite per 64 KiB: the unix VFS takes less than 128 KiB per
//   call) as soon as it holds a commit frame: the frame whose
//   header has a non-zero "database size after commit" field, completed by its page. So every
//   committed transaction is in the file before SQLite syncs it (synchronous FULL) or publishes
//   it in the wal-index (NORMAL, no sync), and a failing write is reported by the very xWrite
//   that completes the commit, which fails that commit as before.
// - It is also written out before anything that could observe the file: xRead, xSync,
//   xTruncate, xFileSize, xClose, a write that is not contiguous with the buffer (unless it
//   overwrites bytes inside it), and the database file's xShmBarrier (a safety net: nothing is
//   pending there in practice).
// So the bytes in the file and their order are exactly SQLite's; only the number of system
// calls changes (about 16 frames per call instead of half a frame). Durability is unchanged: a commit is acknowledged after its xSync, and the
// frames are in the file before it. A process killed before that loses only frames of a
// commit that was never acknowledged, as without the shim.
//
// Thread-safety: registration is thread-safe (once per process). A file's buffer is used by
// the one connection that opened it (SQLite serializes a connection's file calls).
#pragma once

namespace bblib {

// Registers the shim (once) and returns its VFS name for sqlite3_open_v2, or nullptr when SQLite
// has no default VFS to wrap (the caller then opens with the default).
const char* WalWriteBufferVfs();

// Process-wide counters of the shim (tests): pwrite calls it made to WAL files, and the xWrite
// calls SQLite made to them.
struct WalWriteBufferCounters {
  long long file_writes = 0;
  long long sqlite_writes = 0;
};
WalWriteBufferCounters WalWriteBufferStats();

}  // namespace bblib
