// pkm::atlas_report as a library (what `pkm atlas` writes, without the command line): the
// default actuations for a redundant mechanism, and a report of one actuation and one working
// mode on a coarse grid: atlas.json says what it wrote, every file it names exists, its special
// points are those of sing::buildAtlas for the same request, and a directory it cannot write
// is an error naming it.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "atlas_report.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "test_rig.hpp"

namespace pkm::atlas {
namespace {

std::vector<int> actuatedOf(const kin::Geometry& g) {
  return std::vector<int>(g.actuated.begin(), g.actuated.begin() + g.num_actuated);
}

TEST(AtlasReport, DefaultActuationsAreEverySubsetWithOneDriveLostThenTheFullSet) {
  const kin::Geometry rig = test::rigGeometry();
  const std::vector<kin::Geometry> a = defaultActuations(rig);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(actuatedOf(a[0]), (std::vector<int>{0, 1}));  // the paper's Example 2 first
  EXPECT_EQ(actuatedOf(a[1]), (std::vector<int>{0, 2}));
  EXPECT_EQ(actuatedOf(a[2]), (std::vector<int>{1, 2}));
  EXPECT_EQ(actuatedOf(a[3]), (std::vector<int>{0, 1, 2}));
  const kin::Geometry pair = rig.withActuated(std::vector<int>{0, 1});
  const std::vector<kin::Geometry> b = defaultActuations(pair);
  ASSERT_EQ(b.size(), 1u) << "two actuators: nothing to lose";
  EXPECT_EQ(actuatedOf(b[0]), (std::vector<int>{0, 1}));
}

TEST(AtlasReport, WritesWhatItsJsonNames) {
  const kin::Geometry rig = test::rigGeometry();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pkm-atlas-report-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  ReportRequest r;
  r.config = "rig (test)";
  r.actuations = {rig.withActuated(std::vector<int>{0, 1})};
  r.actuated_given = true;
  r.branches = {rig.branch};
  r.grid = 61;
  r.dir = dir;
  int progress_calls = 0;
  double last = -1.0;
  r.progress = [&](double f, const std::string&) {
    EXPECT_GE(f, last);
    last = f;
    ++progress_calls;
  };
  const Report report = writeReport(r);
  EXPECT_GT(progress_calls, 1);
  EXPECT_EQ(last, 1.0);
  EXPECT_EQ(report.json_path, dir / "atlas.json");
  std::ifstream in(report.json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["config"], "rig (test)");
  ASSERT_EQ(j["analyses"].size(), 1u);
  EXPECT_EQ(j["special_points"].size(), report.special_points);
  EXPECT_EQ(j["files"].size(), report.files.size());
  EXPECT_FALSE(report.files.empty());
  for (const auto& f : report.files) {
    EXPECT_TRUE(std::filesystem::exists(dir / f) || std::filesystem::exists(f)) << f;
  }
  // The same request through the singularity library gives the same special points.
  sing::AtlasOptions opt;
  opt.grid_points = r.grid;
  opt.branches = r.branches;
  const sing::Atlas atlas = sing::buildAtlas(r.actuations[0], opt);
  EXPECT_EQ(report.special_points, atlas.special_points.size());
  std::filesystem::remove_all(dir);
}

TEST(AtlasReport, ADirectoryItCannotWriteIsAnErrorNamingIt) {
  ReportRequest r;
  r.actuations = {test::rigGeometry()};
  r.dir = "/proc/pkm-no-such-dir";
  try {
    writeReport(r);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/pkm-no-such-dir"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pkm::atlas
