#include "core/atomic_file.h"

#include "core/errors.h"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>
#include <fstream>
#include <mutex>

namespace qc {
namespace {

// Fixed table of pending temporaries so the signal handler needs no allocation.
constexpr int kMaxPending = 64;
std::array<std::array<char, 4096>, kMaxPending> g_pending{};
std::array<std::atomic<bool>, kMaxPending> g_used{};
std::mutex g_mutex;
std::atomic<unsigned> g_counter{0};

int register_pending(const std::string& p) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kMaxPending; ++i) {
    if (!g_used[i].load()) {
      std::strncpy(g_pending[i].data(), p.c_str(), g_pending[i].size() - 1);
      g_pending[i][g_pending[i].size() - 1] = '\0';
      g_used[i].store(true);
      return i;
    }
  }
  return -1;
}

void unregister_pending(int slot) {
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_used[slot].store(false);
}

}  // namespace

AtomicOutput::AtomicOutput(std::filesystem::path target) : target_(std::move(target)) {
  check_output_path(target_);
  auto dir = target_.parent_path();
  std::string name(".");
  name.append(target_.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  name.append("-").append(std::to_string(g_counter.fetch_add(1)));
  temp_ = dir.empty() ? std::filesystem::path(name) : dir / name;
  slot_ = register_pending(temp_.string());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
  unregister_pending(slot_);
}

void AtomicOutput::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) throw std::runtime_error("cannot rename " + temp_.string() + " to " + target_.string() + ": " + ec.message());
  committed_ = true;
}

void write_file_atomic(const std::filesystem::path& path,
                       const std::function<void(std::ostream&)>& write, FileMode mode) {
  AtomicOutput out(path);
  {
    std::ofstream os(out.temp_path(), mode == FileMode::Binary ? std::ios::binary | std::ios::out : std::ios::out);
    if (!os) throw UsageError("cannot write " + path.string() + ": " + std::strerror(errno));
    write(os);
    os.flush();
    if (!os) throw std::runtime_error("write failed for " + path.string() + " (disk full?)");
  }
  out.commit();
}

void check_output_path(const std::filesystem::path& path) {
  if (path.empty()) throw UsageError("empty output path");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw UsageError("output path " + path.string() + " is a directory");
  auto dir = path.parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir, ec))
    throw UsageError("output directory " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError("output directory " + dir.string() + " is not writable");
}

void remove_all_pending_temporaries() noexcept {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_used[i].load()) ::unlink(g_pending[i].data());
}

}  // namespace qc
