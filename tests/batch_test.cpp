// `quadcage batch`: one JSON line per input (ok / failed with its error), the two-outcome rule per
// file, and resuming: a second run skips the inputs whose outputs are newer.
#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace qc::test;
namespace fs = std::filesystem;

namespace {

std::string sphere_obj(int nu, int nv) {
  std::ostringstream os;
  os.precision(17);
  os << "v 0 0 1\n";
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      os << "v " << std::sin(th) * std::cos(ph) << " " << std::sin(th) * std::sin(ph) << " " << std::cos(th) << "\n";
    }
  os << "v 0 0 -1\n";
  auto id = [&](int j, int i) { return 2 + (j - 1) * nu + (i % nu); };
  for (int i = 0; i < nu; ++i) os << "f 1 " << id(1, i) << " " << id(1, i + 1) << "\n";
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i)
      os << "f " << id(j, i) << " " << id(j + 1, i) << " " << id(j + 1, i + 1) << "\n"
         << "f " << id(j, i) << " " << id(j + 1, i + 1) << " " << id(j, i + 1) << "\n";
  const int last = 2 + (nv - 1) * nu;
  for (int i = 0; i < nu; ++i) os << "f " << last << " " << id(nv - 1, i + 1) << " " << id(nv - 1, i) << "\n";
  return os.str();
}

std::vector<nlohmann::json> read_lines(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream is(p);
  std::string line;
  while (std::getline(is, line))
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

}  // namespace

TEST(Batch, ReportsEveryFileAndResumes) {
  TempDir dir;
  fs::create_directories(dir / "in");
  write_text(dir / "in" / "a.obj", sphere_obj(24, 12));
  write_text(dir / "in" / "b.obj", sphere_obj(30, 15));
  write_text(dir / "in" / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");  // index out of range
  write_text(dir / "in" / "notes.txt", "not a mesh");                // ignored: not a mesh extension
  const fs::path out = dir / "out";
  auto r = run_cli({"batch", (dir / "in").string(), "-o", out.string(), "--target-faces", "200", "--jobs", "2", "--quiet"});
  EXPECT_EQ(r.exit_code, 1) << r.err;  // one input failed
  auto lines = read_lines(out / "batch_report.jsonl");
  ASSERT_EQ(lines.size(), 3u);
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& l : lines) by_name[fs::path(l["input"].get<std::string>()).filename().string()] = l;
  ASSERT_EQ(by_name.size(), 3u);
  for (const char* good : {"a.obj", "b.obj"}) {
    const auto& l = by_name[good];
    EXPECT_EQ(l["outcome"], "ok") << l.dump();
    EXPECT_TRUE(fs::exists(l["output"].get<std::string>()));
    ASSERT_TRUE(l.contains("metrics")) << l.dump();
    EXPECT_GT(l["metrics"]["faces"].get<int>(), 100);
    EXPECT_LT(l["metrics"]["faces"].get<int>(), 300);
    EXPECT_EQ(l["metrics"]["nonmanifold_edges"].get<int>(), 0);
    EXPECT_GT(l["seconds"].get<double>(), 0.0);
  }
  EXPECT_EQ(by_name["bad.obj"]["outcome"], "failed");
  EXPECT_EQ(by_name["bad.obj"]["exit_code"], 3);
  EXPECT_NE(by_name["bad.obj"]["error"].get<std::string>().find("bad.obj"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "bad.obj"));

  // Second run: the two good inputs are skipped (no work), the bad one is tried again.
  auto r2 = run_cli({"batch", (dir / "in").string(), "-o", out.string(), "--target-faces", "200", "--quiet"});
  EXPECT_EQ(r2.exit_code, 1);
  lines = read_lines(out / "batch_report.jsonl");
  ASSERT_EQ(lines.size(), 6u);
  int skipped = 0, failed = 0;
  for (size_t i = 3; i < 6; ++i) {
    skipped += lines[i]["outcome"] == "skipped";
    failed += lines[i]["outcome"] == "failed";
  }
  EXPECT_EQ(skipped, 2);
  EXPECT_EQ(failed, 1);
}

TEST(Batch, ListFileAndBadUsage) {
  TempDir dir;
  write_text(dir / "a.obj", sphere_obj(24, 12));
  write_text(dir / "list.txt", "# inputs\na.obj\n\n");
  auto r = run_cli({"batch", (dir / "list.txt").string(), "-o", (dir / "out").string(), "--target-faces", "150", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "a.obj"));
  write_text(dir / "list2.txt", "missing.obj\n");
  r = run_cli({"batch", (dir / "list2.txt").string(), "-o", (dir / "out2").string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("list2.txt:1:"), std::string::npos) << r.err;
  r = run_cli({"batch", (dir / "list.txt").string(), "-o", (dir / "out3").string(), "--jobs", "0"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli({"batch", (dir / "list.txt").string()});
  EXPECT_EQ(r.exit_code, 2);
  // The feature spacings go to every remesh child: a value out of range fails each file there.
  for (const std::string flag : {"--crease-spacing", "--corner-spacing"}) {
    r = run_cli({"batch", (dir / "list.txt").string(), "-o", (dir / "out4").string(), flag, "-1", "--report",
                 (dir / "r.jsonl").string(), "--quiet"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(read_text(dir / "r.jsonl").find(flag + ": -1 is out of range"), std::string::npos);
  }
}
