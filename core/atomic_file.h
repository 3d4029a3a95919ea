// Atomic output files: write to a temporary file beside the target, then rename over it.
// A failed or interrupted write never leaves a partial file at the target path.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace qc {

/// Owns a temporary path "<dir>/.<name>.tmp-<pid>-<n>". commit() renames it onto the target;
/// the destructor removes it if commit() was not called. Register live temporaries so a signal
/// handler can remove them (remove_all_pending_temporaries()).
class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path target);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Renames the temporary onto the target. Throws std::runtime_error on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
  int slot_ = -1;
};

/// How write_file_atomic opens its stream: Binary writes the bytes as given; Text lets the
/// platform translate line ends (the same on POSIX).
enum class FileMode { Binary, Text };

/// Opens a temporary file, calls write(stream), checks the stream, renames onto path.
/// Throws qc::UsageError when the output directory does not exist or is not writable.
void write_file_atomic(const std::filesystem::path& path,
                       const std::function<void(std::ostream&)>& write, FileMode mode = FileMode::Binary);

/// Checks that `path` can be written (its directory exists and is writable) before long work
/// starts; throws qc::UsageError with a one-line message otherwise.
void check_output_path(const std::filesystem::path& path);

/// Async-signal-safe best effort: unlink every temporary still pending (for SIGINT handlers).
void remove_all_pending_temporaries() noexcept;

}  // namespace qc
