#pragma once
/// A run's output directory, made visible as a whole or not at all
/// (docs/validation.md, "Output files"): the files are written into a
/// private staging directory beside the target (mkdtemp, mode 0700, so no
/// one can plant a symlink in it), then moved into place by one rename; an
/// earlier run there is swapped out atomically (renameat2 RENAME_EXCHANGE)
/// and removed only after the new one is in place. An advisory lock
/// (flock) on "<parent>/.<name>.lock" keeps a second run off the same
/// directory.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fivebar::validation {

/// The output directory cannot be used: a file, a symlink, not creatable,
/// in use by another run, or (OutputExistsError) holding a run without
/// --force. Raised before anything integrates; exit 2.
class OutputDirError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown when the output directory already holds a run, without force.
class OutputExistsError : public OutputDirError {
 public:
  using OutputDirError::OutputDirError;
};

/// Writing failed (disk full, file too large, I/O error): the message names
/// the path and the system's reason. Whatever was staged is removed and an
/// earlier run in the directory is left as it was; exit 3.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The files a run writes (linkage.json: a mechanism run's drawing); a
/// directory holding anything else is never replaced.
inline constexpr const char* kRunFileNames[] = {"summary.json", "dae.csv", "ode.csv", "report.html", "linkage.json"};

/// FNV-1a, 64 bits: the digest of a run's files in its record (not a
/// cryptographic hash: it tells files of different runs apart).
class Fnv1a64 {
 public:
  void add(std::string_view text) {
    for (const char c : text) h_ = (h_ ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  /// 16 hex digits
  std::string hex() const;

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

/// A file being written, buffered, with its size and FNV-1a 64-bit digest
/// kept as it goes (summary.json records both; `fivebar report` checks
/// them). Every failure is a WriteError naming the path.
class OutputFile {
 public:
  /// Creates path exclusively (O_EXCL | O_NOFOLLOW: an existing file or a
  /// planted symlink is an error, never followed).
  explicit OutputFile(std::filesystem::path path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view text);
  /// Flushes, fsyncs and closes; throws WriteError on failure.
  void close();

  std::uint64_t bytes() const { return bytes_; }
  /// FNV-1a 64 of everything written, as 16 hex digits.
  std::string digest() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  void flush();
  std::filesystem::path path_;
  int fd_ = -1;
  std::string buffer_;
  std::uint64_t bytes_ = 0;
  Fnv1a64 hash_;
};

/// FNV-1a 64 of text, as 16 hex digits (the digest OutputFile records).
std::string fnv1a64(std::string_view text);

class RunDirectory {
 public:
  /// Checks dir (not a file, a symlink or a device; its parent creatable
  /// and writable; a name the file system takes), takes the lock, removes
  /// what an earlier killed run left staged, and creates the staging
  /// directory. Throws OutputDirError (OutputExistsError when dir holds a
  /// run and not force).
  RunDirectory(std::filesystem::path dir, bool force);
  /// Removes the staging directory unless committed; releases the lock.
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  /// Where the files go until commit().
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return dir_; }
  /// 32 hex digits, random: names this run in summary.json.
  const std::string& run_id() const { return run_id_; }

  /// Moves the staged files into place as one directory. Throws WriteError.
  void commit();

 private:
  /// clears what a killed run left staged and makes the staging directory
  void stage(const std::string& name);
  std::filesystem::path dir_, parent_, staging_, lock_path_;
  std::string run_id_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

/// Writes text to path through a fresh temporary file beside it (mkstemp:
/// never through an existing file or symlink) and a rename. Throws
/// WriteError, leaving no temporary file.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace fivebar::validation
