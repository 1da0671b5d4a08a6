#pragma once
// A SQLite VFS that forwards everything to the default one and counts the xSync calls (the
// fsyncs) on the files it opens: the durability test uses it through StoreOptions::vfs.

#include <sqlite3.h>

#include <atomic>
#include <cstring>

namespace hitch::db::testing {

class CountingVfs {
 public:
  static constexpr const char* kName = "hitch-counting";

  /// Registers the VFS once (not as the default) and returns the counter of xSync calls.
  static std::atomic<int>& syncs() {
    static const bool registered = [] {
      real_ = sqlite3_vfs_find(nullptr);
      vfs_ = *real_;
      vfs_.iVersion = 2;
      vfs_.szOsFile = static_cast<int>(sizeof(File)) + real_->szOsFile;
      vfs_.zName = kName;
      vfs_.pNext = nullptr;
      vfs_.xOpen = open;
      vfs_.xDelete = [](sqlite3_vfs*, const char* z, int d) { return real_->xDelete(real_, z, d); };
      vfs_.xAccess = [](sqlite3_vfs*, const char* z, int f, int* r) {
        return real_->xAccess(real_, z, f, r);
      };
      vfs_.xFullPathname = [](sqlite3_vfs*, const char* z, int n, char* out) {
        return real_->xFullPathname(real_, z, n, out);
      };
      vfs_.xDlOpen = nullptr;
      vfs_.xDlError = nullptr;
      vfs_.xDlSym = nullptr;
      vfs_.xDlClose = nullptr;
      vfs_.xRandomness = [](sqlite3_vfs*, int n, char* out) {
        return real_->xRandomness(real_, n, out);
      };
      vfs_.xSleep = [](sqlite3_vfs*, int us) { return real_->xSleep(real_, us); };
      vfs_.xCurrentTime = [](sqlite3_vfs*, double* t) { return real_->xCurrentTime(real_, t); };
      vfs_.xGetLastError = [](sqlite3_vfs*, int n, char* z) {
        return real_->xGetLastError(real_, n, z);
      };
      vfs_.xCurrentTimeInt64 = [](sqlite3_vfs*, sqlite3_int64* t) {
        return real_->xCurrentTimeInt64(real_, t);
      };
      return sqlite3_vfs_register(&vfs_, 0) == SQLITE_OK;
    }();
    (void)registered;
    return counter_;
  }

 private:
  struct File {
    sqlite3_file base;
    sqlite3_file* real;  // allocated right after this struct (szOsFile)
  };
  static sqlite3_file* real(sqlite3_file* f) { return reinterpret_cast<File*>(f)->real; }

  static int open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* f, int flags, int* out) {
    File* file = reinterpret_cast<File*>(f);
    file->real = reinterpret_cast<sqlite3_file*>(file + 1);
    std::memset(file->real, 0, static_cast<std::size_t>(real_->szOsFile));
    const int rc = real_->xOpen(real_, name, file->real, flags, out);
    file->base.pMethods = file->real->pMethods != nullptr ? methods() : nullptr;
    return rc;
  }

  static const sqlite3_io_methods* methods() {
    static const sqlite3_io_methods m = {
        3,
        [](sqlite3_file* f) {
          const int rc = real(f)->pMethods->xClose(real(f));
          return rc;
        },
        [](sqlite3_file* f, void* p, int n, sqlite3_int64 o) {
          return real(f)->pMethods->xRead(real(f), p, n, o);
        },
        [](sqlite3_file* f, const void* p, int n, sqlite3_int64 o) {
          return real(f)->pMethods->xWrite(real(f), p, n, o);
        },
        [](sqlite3_file* f, sqlite3_int64 n) { return real(f)->pMethods->xTruncate(real(f), n); },
        [](sqlite3_file* f, int flags) {
          counter_.fetch_add(1);
          return real(f)->pMethods->xSync(real(f), flags);
        },
        [](sqlite3_file* f, sqlite3_int64* n) { return real(f)->pMethods->xFileSize(real(f), n); },
        [](sqlite3_file* f, int l) { return real(f)->pMethods->xLock(real(f), l); },
        [](sqlite3_file* f, int l) { return real(f)->pMethods->xUnlock(real(f), l); },
        [](sqlite3_file* f, int* r) { return real(f)->pMethods->xCheckReservedLock(real(f), r); },
        [](sqlite3_file* f, int op, void* a) {
          return real(f)->pMethods->xFileControl(real(f), op, a);
        },
        [](sqlite3_file* f) { return real(f)->pMethods->xSectorSize(real(f)); },
        [](sqlite3_file* f) { return real(f)->pMethods->xDeviceCharacteristics(real(f)); },
        [](sqlite3_file* f, int i, int n, int w, void volatile** p) {
          return real(f)->pMethods->xShmMap(real(f), i, n, w, p);
        },
        [](sqlite3_file* f, int o, int n, int flags) {
          return real(f)->pMethods->xShmLock(real(f), o, n, flags);
        },
        [](sqlite3_file* f) { real(f)->pMethods->xShmBarrier(real(f)); },
        [](sqlite3_file* f, int d) { return real(f)->pMethods->xShmUnmap(real(f), d); },
        [](sqlite3_file* f, sqlite3_int64 o, int n, void** p) {
          return real(f)->pMethods->xFetch(real(f), o, n, p);
        },
        [](sqlite3_file* f, sqlite3_int64 o, void* p) {
          return real(f)->pMethods->xUnfetch(real(f), o, p);
        },
    };
    return &m;
  }

  static inline sqlite3_vfs* real_ = nullptr;
  static inline sqlite3_vfs vfs_{};
  static inline std::atomic<int> counter_{0};
};

}  // namespace hitch::db::testing
