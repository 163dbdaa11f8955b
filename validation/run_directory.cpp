#include "validation/run_directory.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fivebar::validation {
namespace fs = std::filesystem;
namespace {

std::string errno_text(int e) { return std::strerror(e); }

/// fsync of a directory, so that a rename in it survives a crash.
void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::string random_hex(std::size_t bytes) {
  unsigned char raw[32] = {};
  std::size_t got = 0;
  while (got < bytes) {
    const ssize_t n = ::getrandom(raw + got, bytes - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      // no entropy source: time and pid still tell runs apart
      const auto now = static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
      for (std::size_t i = got; i < bytes; ++i) raw[i] = static_cast<unsigned char>((now >> (8 * (i % 8))) ^ static_cast<unsigned>(::getpid()));
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  std::string out;
  char two[3];
  for (std::size_t i = 0; i < bytes; ++i) {
    std::snprintf(two, sizeof two, "%02x", raw[i]);
    out += two;
  }
  return out;
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

}  // namespace

std::string Fnv1a64::hex() const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h_));
  return hex;
}

std::string fnv1a64(std::string_view text) {
  Fnv1a64 h;
  h.add(text);
  return h.hex();
}

OutputFile::OutputFile(fs::path path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0) throw WriteError("cannot create " + path_.string() + ": " + errno_text(errno));
  buffer_.reserve(1 << 16);
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void OutputFile::write(std::string_view text) {
  hash_.add(text);
  bytes_ += text.size();
  buffer_.append(text);
  if (buffer_.size() >= (1 << 16)) flush();
}

void OutputFile::flush() {
  if (fd_ < 0) throw WriteError("write to " + path_.string() + " after it was closed");
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw WriteError("cannot write " + path_.string() + ": " + errno_text(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void OutputFile::close() {
  flush();
  if (::fsync(fd_) != 0 && errno != EINVAL) throw WriteError("cannot write " + path_.string() + ": " + errno_text(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw WriteError("cannot write " + path_.string() + ": " + errno_text(errno));
}

std::string OutputFile::digest() const { return hash_.hex(); }

RunDirectory::RunDirectory(fs::path dir, bool force) : dir_(std::move(dir)) {
  if (dir_.empty()) throw OutputDirError("the output directory is empty; give --out DIR");
  dir_ = dir_.lexically_normal();
  if (dir_.filename().empty()) dir_ = dir_.parent_path();  // "runs/x/" names runs/x
  const std::string name = dir_.filename().string();
  if (name.empty() || name == "." || name == "..") {
    throw OutputDirError("output directory " + dir_.string() + ": give a directory by name (not '.', '..' or '/')");
  }
  // the staging name adds 24 characters to the name: keep within NAME_MAX
  if (name.size() + 24 > 255) {
    throw OutputDirError("output directory " + dir_.string() + ": its name is " + std::to_string(name.size()) +
                         " bytes long; at most 231 are allowed");
  }
  parent_ = dir_.has_parent_path() ? dir_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent_, ec);
  if (ec) throw OutputDirError("cannot create the directory " + parent_.string() + " for --out: " + ec.message());
  if (!fs::is_directory(parent_, ec)) throw OutputDirError(parent_.string() + " is not a directory; --out " + dir_.string() + " cannot be made in it");

  auto check_target = [&] {
    struct stat st {};
    if (::lstat(dir_.c_str(), &st) != 0) {
      if (errno == ENOENT) return;
      throw OutputDirError("output directory " + dir_.string() + ": " + errno_text(errno));
    }
    if (S_ISLNK(st.st_mode)) {
      throw OutputDirError("output directory " + dir_.string() + " is a symbolic link; give the directory it should be, by its own path");
    }
    if (!S_ISDIR(st.st_mode)) {
      throw OutputDirError("output directory " + dir_.string() + " exists and is not a directory (a file or a device); give another --out");
    }
    bool holds_run = false;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_, ec)) {
      const std::string f = e.path().filename().string();
      bool ours = false;
      for (const char* n : kRunFileNames) ours = ours || f == n;
      if (!ours) {
        throw OutputDirError("output directory " + dir_.string() + " holds '" + f +
                             "', which is not a fivebar run's file: it is never replaced; give an empty or a new directory");
      }
      holds_run = true;
    }
    if (ec) throw OutputDirError("output directory " + dir_.string() + ": cannot be read: " + ec.message());
    if (holds_run && !force) {
      throw OutputExistsError("output directory " + dir_.string() +
                              " already holds a run (use --force to overwrite, or --out for another directory)");
    }
  };
  check_target();

  // The lock: a file beside the target (the target itself is replaced by
  // rename, so a lock on it would guard the old inode). A lock file removed
  // by its holder between our open and our flock is detected by comparing
  // inodes, and opened again.
  lock_path_ = parent_ / ("." + name + ".lock");
  for (int attempt = 0; attempt < 10 && lock_fd_ < 0; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw OutputDirError("cannot write in " + parent_.string() + " (for --out " + dir_.string() + "): cannot create the lock file " +
                           lock_path_.filename().string() + ": " + errno_text(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      char holder[200] = {};
      const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
      ::close(fd);
      if (e != EWOULDBLOCK) throw OutputDirError("cannot lock " + lock_path_.string() + ": " + errno_text(e));
      std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : std::string("unknown");
      while (!who.empty() && (who.back() == '\n' || who.back() == '\r')) who.pop_back();
      throw OutputDirError("output directory " + dir_.string() + " is in use by another fivebar run (" + who +
                           "); wait for it to finish or give another --out");
    }
    struct stat by_fd {}, by_path {};
    if (::fstat(fd, &by_fd) == 0 && ::stat(lock_path_.c_str(), &by_path) == 0 && by_fd.st_ino == by_path.st_ino &&
        by_fd.st_dev == by_path.st_dev) {
      lock_fd_ = fd;
    } else {
      ::close(fd);
    }
  }
  if (lock_fd_ < 0) throw OutputDirError("cannot lock " + lock_path_.string() + ": it keeps being replaced");
  char holder[128];
  const std::time_t now = std::time(nullptr);
  char when[32] = {};
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  const int len = std::snprintf(holder, sizeof holder, "pid %ld, started %s\n", static_cast<long>(::getpid()), when);
  if (::ftruncate(lock_fd_, 0) == 0 && len > 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(lock_fd_, holder, static_cast<std::size_t>(len), 0);
  }
  try {
    // another run may have finished between the first check and the lock
    check_target();
    stage(name);
  } catch (...) {
    ::unlink(lock_path_.c_str());
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw;
  }
  run_id_ = random_hex(16);
}

void RunDirectory::stage(const std::string& name) {
  std::error_code ec;

  // what a killed run left staged (only runs holding this lock make them)
  const std::string staged_prefix = "." + name + ".staging-";
  for (const fs::directory_entry& e : fs::directory_iterator(parent_, ec)) {
    if (e.path().filename().string().rfind(staged_prefix, 0) == 0) remove_quietly(e.path());
  }
  std::string pattern = (parent_ / (staged_prefix + "XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) {
    throw OutputDirError("cannot write in " + parent_.string() + " (for --out " + dir_.string() + "): " + errno_text(errno));
  }
  staging_ = pattern;
  ::chmod(staging_.c_str(), 0755);
}

RunDirectory::~RunDirectory() {
  if (!committed_ && !staging_.empty()) remove_quietly(staging_);
  if (lock_fd_ >= 0) {
    // removed while held: a waiting run sees the inode change and retries
    ::unlink(lock_path_.c_str());
    ::close(lock_fd_);
  }
}

void RunDirectory::commit() {
  sync_directory(staging_);
  if (::rename(staging_.c_str(), dir_.c_str()) == 0) {
    committed_ = true;
    sync_directory(parent_);
    return;
  }
  if (errno != EEXIST && errno != ENOTEMPTY && errno != EISDIR) {
    throw WriteError("cannot move the run into " + dir_.string() + ": " + errno_text(errno));
  }
  // an earlier run is there: swap the two in one step; the staging path then
  // holds the earlier run, removed once the new one is in place
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
    committed_ = true;
    sync_directory(parent_);
    remove_quietly(staging_);
    return;
  }
  if (errno != EINVAL && errno != ENOSYS) throw WriteError("cannot replace " + dir_.string() + ": " + errno_text(errno));
  // a file system without RENAME_EXCHANGE: move the old run aside first
  const fs::path old = staging_.string() + ".old";
  if (::rename(dir_.c_str(), old.c_str()) != 0) throw WriteError("cannot move the earlier run out of " + dir_.string() + ": " + errno_text(errno));
  if (::rename(staging_.c_str(), dir_.c_str()) != 0) {
    const int e = errno;
    ::rename(old.c_str(), dir_.c_str());
    throw WriteError("cannot move the run into " + dir_.string() + ": " + errno_text(e));
  }
  committed_ = true;
  sync_directory(parent_);
  remove_quietly(old);
}

void write_file_atomically(const fs::path& path, const std::string& text) {
  std::string tmp = path.string() + ".tmp-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw WriteError("cannot create a temporary file beside " + path.string() + ": " + errno_text(errno));
  ::close(fd);
  try {
    ::unlink(tmp.c_str());  // OutputFile creates it anew, exclusively
    OutputFile out(tmp);
    out.write(text);
    out.close();
    ::fchmodat(AT_FDCWD, tmp.c_str(), 0644, 0);
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw WriteError("cannot rename " + tmp + " to " + path.string() + ": " + errno_text(errno));
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
}

}  // namespace fivebar::validation
