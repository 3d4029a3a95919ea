// tools/progress_bar: `quadcage remesh --progress` draws a bar (stage, iteration, percent) on a
// terminal and prints nothing when stderr is piped. The terminal is a pseudo-terminal made with
// forkpty(3).
#include "support/test_support.h"

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

namespace {

using qc::test::run_cli;
using qc::test::TempDir;

struct PtyRun {
  int exit_code = -1;
  std::string text;  // stdout and stderr as the terminal saw them
};

PtyRun run_on_pty(const std::vector<std::string>& args) {
  std::vector<std::string> argv_s = {QC_CLI_PATH};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return {};
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  PtyRun r;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(master, buf, sizeof buf);
    if (n > 0) r.text.append(buf, static_cast<size_t>(n));
    else if (n < 0 && errno == EINTR) continue;
    else break;  // EIO once the child has closed the terminal
  }
  close(master);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kExample = std::string(QC_SOURCE_DIR) + "/examples/rounded_box.off";

TEST(ProgressBar, DrawsStagesAndPercentOnATerminal) {
  TempDir tmp;
  const std::string out = (tmp.path() / "cage.obj").string();
  PtyRun r = run_on_pty({"remesh", kExample, "-o", out, "--target-faces", "300", "--progress"});
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find('\r'), std::string::npos) << "the bar redraws in place";
  for (const char* stage : {"cross field", "isotropic", "align"})
    EXPECT_NE(r.text.find(stage), std::string::npos) << "stage name '" << stage << "' missing:\n" << r.text;
  EXPECT_NE(r.text.find("%"), std::string::npos);
  EXPECT_NE(r.text.find("iter "), std::string::npos) << "alignment iterations are shown";
  // --quiet silences it even on a terminal.
  PtyRun q = run_on_pty({"remesh", kExample, "-o", out, "--target-faces", "300", "--quiet"});
  ASSERT_EQ(q.exit_code, 0) << q.text;
  EXPECT_EQ(q.text.find('\r'), std::string::npos) << q.text;
}

TEST(ProgressBar, NothingWhenPiped) {
  TempDir tmp;
  auto r = run_cli({"remesh", kExample, "-o", (tmp.path() / "cage.obj").string(), "--target-faces", "300",
                    "--progress"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("["), std::string::npos) << "no bar: " << r.err;
}

}  // namespace
