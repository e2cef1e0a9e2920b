// WalWriteBufferVfs: an SQLite VFS shim over the default VFS that writes a transaction's WAL
// frames with one pwrite per 64 KiB instead of two per frame.
//
// Why: SQLite appends each WAL frame with two writes (the 24-byte frame header, then the page),
// so a group commit of 32 experiences (about 90 frames) costs about 180 pwrite calls before its
// fsync. On this machine's ext4 that was 0.64-0.84 ms of CPU per commit with its fdatasync (and
// more wall time), against 0.21-0.35 ms for the same bytes in 64 KiB writes (a probe of 90
// frames per commit; docs/performance.md "Session 5: ingest pipeline").
//
// What it does, for files SQLite opens as a WAL (SQLITE_OPEN_WAL) and nothing else:
// - Writes that extend the WAL past every byte written since the transaction took
//   WAL_WRITE_LOCK (or since the WAL header) are appended to a memory buffer (capped; a full
//   buffer is written out). Any other write (a page written again in the same transaction,
//   walRewriteChecksums's frame headers after the commit page, frames after ROLLBACK TO) writes
//   the buffer out and then goes straight to the file, so its error comes back from that call.
// - The buffer is written out (a pwrite per 64 KiB: the unix VFS takes less than 128 KiB per
//   call) as soon as it holds a commit frame: the frame whose header has a non-zero "database
//   size after commit" field, completed by its page. So every committed transaction is in the
//   file before SQLite syncs it (synchronous FULL) or publishes it in the wal-index (NORMAL, no
//   sync), and a failing write is reported by the very xWrite that completes the commit,
//   which fails that commit as before.
// - It is also written out before anything that could observe the file: xRead, xSync,
//   xTruncate, xFileSize, xFileControl, xClose, a write that is not contiguous with it, and the
//   database file's xShmBarrier (a safety net: nothing is pending there in practice; if that
//   write fails, every later xWrite and xSync of that WAL file fails with SQLITE_IOERR_WRITE
//   until it is closed: SQLite has published frames that are not in the file).
// - It is dropped when the transaction releases WAL_WRITE_LOCK (the database file's xShmLock):
//   what is left then belongs to a transaction SQLite rolled back without file I/O, which must
//   not land later over frames another writer committed. Outside a write transaction it is
//   empty.
// - Nothing is buffered when the database file lacks SQLITE_IOCAP_POWERSAFE_OVERWRITE (URI
//   psow=0): SQLite then pads commits to a sector and syncs in the middle of a frame.
// So the bytes in the file and their order are exactly SQLite's; only the number of system
// calls changes (about 16 frames per call instead of half a frame). Durability is unchanged: a
// commit is acknowledged after its frames are in the file (and synced, under FULL). A process
// killed before that loses only frames of a commit that was never acknowledged, as without the
// shim. Out of memory in the shim is SQLITE_IOERR_NOMEM (no exception leaves it).
//
// Thread-safety: registration is thread-safe (once per process); the counters are atomic. A
// file's buffer belongs to the connection that opened it, and SQLite does not serialize that
// connection's calls under SQLITE_OPEN_NOMUTEX (Connection::Open): the application must use
// the connection from one thread at a time (bblib's single writer thread does).
#pragma once

namespace bblib {

// Registers the shim (once) and returns its VFS name for sqlite3_open_v2, or nullptr when SQLite
// has no default VFS to wrap (the caller then opens with the default).
const char* WalWriteBufferVfs();

// Process-wide counters of the shim (tests): pwrite calls it made to WAL files, the xWrite calls
// SQLite made to them, those written through (not buffered), the flushes the database file's
// xShmBarrier found to do (0 while commit frames are detected), and the bytes of rolled-back
// transactions dropped at the end of a write transaction.
struct WalWriteBufferCounters {
  long long file_writes = 0;
  long long sqlite_writes = 0;
  long long direct_writes = 0;
  long long barrier_flushes = 0;
  long long dropped_bytes = 0;
};
WalWriteBufferCounters WalWriteBufferStats();

}  // namespace bblib
