// The CLI contract: every run ends in one of two ways — exit 0 with a valid manifold output, or a one-line
// `error:` and a non-zero exit with nothing at the output path. Runs `quadcage remesh` on every
// shared mesh (small target), on tiny and oddly scaled generated meshes, and on a bad-input corpus
// generated here; checks determinism and that SIGINT leaves no output.
#include "core/io.h"
#include "core/metrics.h"
#include "support/test_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <fstream>
#include <random>
#include <set>
#include <thread>

using namespace qc::test;
namespace fs = std::filesystem;

namespace {

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// The two-outcome rule for one run writing `out`.
void expect_two_outcomes(const CliResult& r, const fs::path& out, const std::string& what) {
  ASSERT_LT(r.exit_code, 128) << what << ": crashed (signal " << r.exit_code - 128 << ")\n" << r.err;
  if (r.exit_code == 0) {
    ASSERT_TRUE(fs::exists(out)) << what << ": exit 0 without output";
    qc::RawMesh m = qc::read_raw_mesh(out);
    qc::QualityReport q = qc::compute_quality(m);
    EXPECT_GT(q.faces, 0) << what;
    EXPECT_EQ(q.nonmanifold_edges, 0) << what << ": non-manifold output";
  } else {
    EXPECT_FALSE(fs::exists(out)) << what << ": failed run left an output file";
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << what << ": " << r.err;
  }
  // No temporary files left beside the output.
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << what << ": " << e.path();
}

std::string tetra_obj(double scale, double offset) {
  std::ostringstream os;
  os.precision(17);
  const double p[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (auto& v : p) os << "v " << v[0] * scale + offset << " " << v[1] * scale + offset << " " << v[2] * scale + offset << "\n";
  os << "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  return os.str();
}

// A closed UV sphere, scaled and shifted (scale and far-from-origin robustness).
std::string sphere_obj(double scale, double offset, int nu = 24, int nv = 12) {
  std::ostringstream os;
  os.precision(17);
  os << "v " << offset << " " << offset << " " << scale + offset << "\n";
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      os << "v " << scale * std::sin(th) * std::cos(ph) + offset << " " << scale * std::sin(th) * std::sin(ph) + offset
         << " " << scale * std::cos(th) + offset << "\n";
    }
  os << "v " << offset << " " << offset << " " << -scale + offset << "\n";
  auto id = [&](int j, int i) { return 2 + (j - 1) * nu + (i % nu); };
  for (int i = 0; i < nu; ++i) os << "f 1 " << id(1, i) << " " << id(1, i + 1) << "\n";
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i)
      os << "f " << id(j, i) << " " << id(j + 1, i) << " " << id(j + 1, i + 1) << " " << id(j, i + 1) << "\n";
  const int last = 2 + (nv - 1) * nu;
  for (int i = 0; i < nu; ++i) os << "f " << last << " " << id(nv - 1, i + 1) << " " << id(nv - 1, i) << "\n";
  return os.str();
}

}  // namespace

TEST(Robustness, EverySharedMeshRemeshesOrFailsClearly) {
  QC_REQUIRE_SHARED(dir, "meshes");
  TempDir tmp;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    auto ext = e.path().extension().string();
    if (ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 20u);
  // Every shared mesh is expected to succeed: none is truly unusable (broken.off has 87 pieces,
  // kitten_messy/crank/cow are repaired, the polygon cages are triangulated).
  int ok = 0;
  for (const auto& f : files) {
    fs::path out = tmp / (f.stem().string() + ".obj");
    auto r = run_cli({"remesh", f.string(), "-o", out.string(), "--target-faces", "300", "--quiet"});
    expect_two_outcomes(r, out, f.filename().string());
    EXPECT_EQ(r.exit_code, 0) << f.filename() << ": " << r.err;
    ok += r.exit_code == 0;
  }
  RecordProperty("succeeded", ok);
}

TEST(Robustness, TinyAndScaledInputs) {
  TempDir tmp;
  struct Case { std::string name, text; };
  std::vector<Case> cases = {
      {"tetra.obj", tetra_obj(1, 0)},
      {"triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"square.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n"},
      {"coincident.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 5 4\n"},
      {"sliver.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 1 1 0\nf 1 2 4\nf 2 3 4\nf 1 3 2\n"},
      {"tiny.obj", sphere_obj(1e-6, 0)},
      {"huge.obj", sphere_obj(1e6, 0)},
      {"far.obj", sphere_obj(1, 1e7)},
  };
  for (const auto& c : cases) {
    write_text(tmp / c.name, c.text);
    fs::path out = tmp / ("out_" + c.name);
    auto r = run_cli({"remesh", (tmp / c.name).string(), "-o", out.string(), "--target-faces", "200", "--quiet"});
    expect_two_outcomes(r, out, c.name);
  }
  // Scale invariance: the sphere at 1e-6, 1 and 1e6 gives the same face count.
  std::set<int> faces;
  for (double s : {1e-6, 1.0, 1e6}) {
    write_text(tmp / "s.obj", sphere_obj(s, 0));
    auto r = run_cli({"remesh", (tmp / "s.obj").string(), "-o", (tmp / "s_out.obj").string(), "--target-faces",
                      "200", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << "scale " << s << ": " << r.err;
    faces.insert(qc::compute_quality(qc::read_raw_mesh(tmp / "s_out.obj")).faces);
  }
  EXPECT_LE(*faces.rbegin() - *faces.begin(), 20) << "face count depends on scale";
}

TEST(Robustness, BadInputCorpus) {
  TempDir tmp;
  std::mt19937 rng(7);
  std::string garbage(4096, '\0');
  for (auto& c : garbage) c = static_cast<char>(rng() & 0xff);
  std::string big_face = "";
  for (int i = 0; i < 10000; ++i) big_face += "v " + std::to_string(std::cos(i * 1e-3)) + " " + std::to_string(std::sin(i * 1e-3)) + " 0\n";
  big_face += "f";
  for (int i = 1; i <= 10000; ++i) big_face.append(" ").append(std::to_string(i));
  big_face += "\n";
  std::string ply_bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  ply_bin += std::string(20, '\0');  // truncated: 36 bytes of vertices expected
  std::string stl_bin(80, ' ');
  stl_bin += std::string("\x02\x00\x00\x00", 4) + std::string(50, '\0');  // claims 2 triangles, holds 1
  struct Case { std::string name, text; };
  std::vector<Case> cases = {
      {"empty.obj", ""},
      {"garbage.off", garbage},
      {"truncated.ply", ply_bin},
      {"truncated.stl", stl_bin},
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"inf.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"},
      {"negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -7\n"},
      {"claims.off", "OFF\n1000000000 1 0\n0 0 0\n"},
      {"bigface.obj", big_face},
  };
  for (const auto& c : cases) {
    write_text(tmp / c.name, c.text);
    fs::path out = tmp / ("out_" + c.name + ".obj");
    auto r = run_cli({"remesh", (tmp / c.name).string(), "-o", out.string(), "--target-faces", "100", "--quiet"});
    expect_two_outcomes(r, out, c.name);
    if (c.name != "bigface.obj") {
      EXPECT_EQ(r.exit_code, 3) << c.name << ": " << r.err;
      EXPECT_EQ(count_lines(r.err), 1) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(c.name), std::string::npos) << c.name << ": error must name the file: " << r.err;
    }
  }
  // A directory as input, a missing file, an unwritable output path.
  fs::create_directories(tmp / "adir");
  auto r = run_cli({"remesh", (tmp / "adir").string(), "-o", (tmp / "o.obj").string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = run_cli({"remesh", (tmp / "missing.obj").string(), "-o", (tmp / "o.obj").string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  write_text(tmp / "t.obj", tetra_obj(1, 0));
  r = run_cli({"remesh", (tmp / "t.obj").string(), "-o", (tmp / "no_such_dir" / "o.obj").string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "o.obj"));
}

TEST(Robustness, DeterministicWithThreads) {
  TempDir tmp;
  write_text(tmp / "s.obj", sphere_obj(1, 0, 40, 20));
  std::vector<std::string> outs;
  for (const char* threads : {"1", "2", "2"}) {
    std::string name("o");
    name.append(threads).append(std::to_string(outs.size())).append(".obj");
    fs::path out = tmp / name;
    auto r = run_cli({"remesh", (tmp / "s.obj").string(), "-o", out.string(), "--target-faces", "400", "--threads",
                      threads, "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    outs.push_back(read_text(out));
  }
  EXPECT_EQ(outs[0], outs[1]);
  EXPECT_EQ(outs[1], outs[2]);
}

TEST(Robustness, InterruptLeavesNoOutput) {
  QC_REQUIRE_SHARED(big, "meshes/igea.ply");
  TempDir tmp;
  fs::path out = tmp / "igea.obj";
  pid_t pid = ::fork();
  if (pid == 0) {
    int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    ::execl(QC_CLI_PATH, QC_CLI_PATH, "remesh", big.c_str(), "-o", out.c_str(), "--target-faces", "20000", "--quiet",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal instead of exiting";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(tmp.path())) ADD_FAILURE() << "left behind: " << e.path();
}
