// Shared helpers for tests: locating ../shared data (QC_TEST_DATA), running the CLI, temp dirs.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace qc::test {

/// Root of the shared data: env QC_TEST_DATA, else the configured default (../shared).
std::filesystem::path data_root();
/// data_root()/rel if it exists, else nullopt.
std::optional<std::filesystem::path> shared_file(const std::string& rel);

/// Skips the current test with a message when the shared file is absent.
#define QC_REQUIRE_SHARED(var, rel)                                                      \
  auto var##_opt = ::qc::test::shared_file(rel);                                        \
  if (!var##_opt) GTEST_SKIP() << "shared data not found: " << (rel) << " (set QC_TEST_DATA)"; \
  const std::filesystem::path var = *var##_opt

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};
/// Runs build/bin/quadcage with the given arguments (no shell), capturing stdout and stderr.
CliResult run_cli(const std::vector<std::string>& args);

/// A fresh, empty directory under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Writes text to a file (for crafted inputs).
void write_text(const std::filesystem::path& p, const std::string& text);
std::string read_text(const std::filesystem::path& p);

}  // namespace qc::test
