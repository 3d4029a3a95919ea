// `quadcage batch DIR_OR_LIST -o OUTDIR [--jobs N] [remesh options]`: remeshes many files.
// Each input runs in its own `quadcage remesh` child process (a crash or out-of-memory kill of one
// input cannot take the batch down; the two-outcome rule holds per file), up to --jobs at a time.
// One JSON line per input goes to the report (OUTDIR/batch_report.jsonl by default): input,
// outcome (ok | failed | skipped), exit code, error, output, counts and metrics, seconds. Inputs whose
// output exists and is newer than the input are skipped, so a re-run resumes where one stopped.
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/progress.h"
#include "tools/cli.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace qc::cli {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> collect_inputs(const fs::path& src) {
  std::vector<fs::path> inputs;
  std::error_code ec;
  if (fs::is_directory(src, ec)) {
    for (const auto& e : fs::directory_iterator(src, ec)) {
      if (!e.is_regular_file()) continue;
      MeshFormat f = format_from_extension(e.path());
      if (f == MeshFormat::Obj || f == MeshFormat::Off || f == MeshFormat::Ply || f == MeshFormat::Stl)
        inputs.push_back(e.path());
    }
    std::sort(inputs.begin(), inputs.end());
    return inputs;
  }
  std::ifstream is(src);
  if (!is) throw InputError(src.string(), 0, "cannot open input directory or list file");
  std::string line;
  long n = 0;
  while (std::getline(is, line)) {
    ++n;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#') continue;
    fs::path p = line.substr(b);
    if (p.is_relative()) p = src.parent_path() / p;
    if (!fs::is_regular_file(p, ec)) throw InputError(src.string(), n, "no such input file '" + line.substr(b) + "'");
    inputs.push_back(p);
  }
  return inputs;
}

std::string self_exe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("quadcage") : p.string();
}

struct Child {
  pid_t pid = -1;
  size_t index = 0;
  fs::path out, report, err;
  std::chrono::steady_clock::time_point start;
};

pid_t spawn(const std::vector<std::string>& argv, const fs::path& err_file) {
  pid_t pid = ::fork();
  if (pid == 0) {
    int fd = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 2);
      ::dup2(fd, 1);
    }
    std::vector<char*> a;
    std::vector<std::string> copy = argv;
    for (auto& s : copy) a.push_back(s.data());
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  return pid;
}

std::string first_error_line(const fs::path& p) {
  std::ifstream is(p);
  std::string line, last;
  while (std::getline(is, line)) {
    if (line.rfind("error:", 0) == 0) return line;
    if (!line.empty()) last = line;
  }
  return last;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream is(p);
  if (!is) return nullptr;
  try {
    return nlohmann::json::parse(is);
  } catch (...) {
    return nullptr;
  }
}

int run(const Args& args) {
  if (!args.value("output")) throw UsageError("missing -o OUTDIR");
  const fs::path outdir = *args.value("output");
  const int jobs = static_cast<int>(args.get_int("jobs", 1, 1, 256));
  const std::string ext = args.get("format", "obj");
  if (ext != "obj" && ext != "off" && ext != "ply") throw UsageError("--format: expected obj, off or ply");
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (!fs::is_directory(outdir)) throw UsageError("cannot create output directory " + outdir.string());
  const fs::path report = args.get("report", (outdir / "batch_report.jsonl").string());
  check_output_path(report);
  std::vector<fs::path> inputs = collect_inputs(args.positional()[0]);
  if (inputs.empty()) throw InputError(args.positional()[0], 0, "no mesh files (.obj .off .ply .stl) found");

  // Options handed to every `remesh` child unchanged.
  std::vector<std::string> pass;
  for (const char* name : {"target-faces", "omega", "iterations", "feature-angle", "feature-scale", "crease-spacing",
                           "corner-spacing", "threads", "guide"})
    if (auto v = args.value(name)) pass.insert(pass.end(), {std::string("--") + name, *v});
  if (args.flag("no-post")) pass.push_back("--no-post");
  if (args.flag("pure-quad")) pass.push_back("--pure-quad");
  if (args.flag("on-surface")) pass.push_back("--on-surface");
  if (args.flag("no-denoise")) pass.push_back("--no-denoise");
  // remesh uses all cores by default; batch already runs --jobs children side by side.
  if (!args.value("threads")) pass.insert(pass.end(), {"--threads", "1"});

  const std::string exe = self_exe();
  const bool quiet = args.flag("quiet");
  std::ofstream rep(report, std::ios::app);
  if (!rep) throw UsageError("cannot write report " + report.string());
  std::map<std::string, int> counts;
  std::deque<size_t> queue;
  for (size_t i = 0; i < inputs.size(); ++i) {
    fs::path out = outdir / (inputs[i].stem().string() + "." + ext);
    if (fs::exists(out, ec) && fs::last_write_time(out, ec) > fs::last_write_time(inputs[i], ec)) {
      nlohmann::json line = {{"input", inputs[i].string()}, {"outcome", "skipped"}, {"output", out.string()},
                             {"reason", "output exists and is newer than the input"}};
      rep << line.dump() << "\n";
      counts["skipped"]++;
      continue;
    }
    queue.push_back(i);
  }
  std::vector<Child> running;
  const size_t total = queue.size();
  const fs::path tmp = outdir / (".batch-" + std::to_string(::getpid()));
  fs::create_directories(tmp, ec);
  auto finish = [&](Child& c, int status) {
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
    int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    nlohmann::json line = {{"input", inputs[c.index].string()}, {"exit_code", code}, {"seconds", secs}};
    if (code == 0 && fs::exists(c.out, ec)) {
      line["outcome"] = "ok";
      line["output"] = c.out.string();
      nlohmann::json r = read_json(c.report);
      if (!r.is_null()) line["remesh"] = r;
      // Output metrics: `quadcage stats OUT --json` in a child as well.
      fs::path sj = tmp / (std::to_string(c.index) + ".stats.json");
      pid_t p = spawn({exe, "stats", c.out.string(), "--json"}, sj);
      int st = 0;
      ::waitpid(p, &st, 0);
      nlohmann::json s = read_json(sj);
      if (!s.is_null()) line["metrics"] = s;
      counts["ok"]++;
    } else {
      line["outcome"] = "failed";
      line["error"] = first_error_line(c.err);
      fs::remove(c.out, ec);  // the child writes atomically; nothing partial can be there
      counts["failed"]++;
    }
    rep << line.dump() << "\n";
    rep.flush();
    if (!quiet)
      std::cerr << "batch: [" << (counts["ok"] + counts["failed"]) << "/" << total
                << "] " << inputs[c.index].filename().string() << ": " << line["outcome"].get<std::string>() << "\n";
  };
  while (!queue.empty() || !running.empty()) {
    if (interrupt_flag().load()) {
      for (auto& c : running) ::kill(c.pid, SIGTERM);
    }
    while (!interrupt_flag().load() && !queue.empty() && static_cast<int>(running.size()) < jobs) {
      Child c;
      c.index = queue.front();
      queue.pop_front();
      c.out = outdir / (inputs[c.index].stem().string() + "." + ext);
      c.report = tmp / (std::to_string(c.index) + ".json");
      c.err = tmp / (std::to_string(c.index) + ".log");
      std::vector<std::string> argv = {exe, "remesh", inputs[c.index].string(), "-o", c.out.string(),
                                       "--report", c.report.string(), "--quiet"};
      argv.insert(argv.end(), pass.begin(), pass.end());
      c.start = std::chrono::steady_clock::now();
      c.pid = spawn(argv, c.err);
      running.push_back(c);
    }
    if (running.empty()) break;
    int status = 0;
    pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = std::find_if(running.begin(), running.end(), [&](const Child& c) { return c.pid == pid; });
    if (it == running.end()) continue;
    Child c = *it;
    running.erase(it);
    finish(c, status);
  }
  fs::remove_all(tmp, ec);
  if (!quiet)
    std::cerr << "batch: " << total << " run, " << counts["ok"] << " ok, " << counts["failed"] << " failed, "
              << counts["skipped"] << " skipped; report " << report.string() << "\n";
  check_interrupt();
  return counts["failed"] > 0 ? 1 : 0;
}

CommandRegistrar reg(
    {"batch", "remesh many files (a directory or a list file), resumable, one JSON line per file",
     "batch DIR_OR_LIST -o OUTDIR [--jobs N] [--format obj|off|ply] [--report R.jsonl] [remesh options]",
     "Runs `quadcage remesh` on every .obj/.off/.ply/.stl file of a directory (sorted) or on the paths of a\n"
     "list file (one per line, '#' comments, relative to the list), each in its own process, --jobs at a time.\n"
     "Inputs whose output exists and is newer are skipped (resume). Exit 0 when every file succeeded or\n"
     "was skipped, 1 when some failed (see the report). To scale beyond one machine, hand the per-file\n"
     "command `quadcage remesh IN -o OUT` to a job runner (GNU parallel, a Slurm array, Kubernetes Jobs).",
     {{"output", "OUTDIR", "output directory (created)", ""},
      {"jobs", "N", "parallel remesh processes", "1"},
      {"format", "EXT", "output format: obj, off or ply", "obj"},
      {"report", "R.jsonl", "report file (appended)", "OUTDIR/batch_report.jsonl"},
      {"target-faces", "N", "as in remesh", ""},
      {"omega", "W", "as in remesh", ""},
      {"iterations", "K", "as in remesh", ""},
      {"feature-angle", "DEG", "as in remesh", ""},
      {"feature-scale", "K", "as in remesh", ""},
      {"crease-spacing", "K", "as in remesh", ""},
      {"corner-spacing", "K", "as in remesh", ""},
      {"threads", "T", "threads per remesh child (default 1: the children already run side by side)", ""},
      {"pure-quad", "", "as in remesh", ""},
      {"guide", "FILE", "as in remesh", ""},
      {"no-post", "", "as in remesh", ""},
      {"on-surface", "", "as in remesh", ""},
      {"no-denoise", "", "as in remesh", ""},
      {"quiet", "", "no progress lines", ""}},
     1, 1, run});

}  // namespace
}  // namespace qc::cli
