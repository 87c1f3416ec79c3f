// A user's own structure: a restart needs neither its CSV nor its scene file, and a format-1
// checkpoint still restarts. (The runs for physics are in test_own_structure_run.cpp.)
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "tests/cli_util.hpp"

namespace {

const std::string rings_scene =
    "scene = \"fibers\"\ngrid = 16\nsteps = 12\n[[fibers]]\nfile = \"ring.csv\"\nlaw = \"slack\"\n"
    "stiffness = 50.0\nspacing = 0.03\nrest_length = 0.9\n";
const fs::path v1_dir = fs::path(FF_SOURCE_DIR) / "tests/data/checkpoint_v1";

void drop_last_row(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  in.close();
  std::ofstream out(csv, std::ios::trunc);
  for (std::size_t i = 0; i + 1 < rows.size(); ++i) out << rows[i] << "\n";
}

// A restart needs neither its CSV nor its scene file: with the CSV edited and the scene moved
// away, it gives the uninterrupted run's checksum.
TEST(OwnStructure, ARestartNeedsNeitherItsCsvNorItsScene) {
  const fs::path d = scratch("own_restart");
  fs::copy_file(v1_dir / "ring.csv", d / "ring.csv");
  write(d / "s.toml", rings_scene);
  ASSERT_EQ(run((d / "s.toml").string() + " --quiet --out " + (d / "whole").string(), d).status, 0);
  ASSERT_EQ(run((d / "s.toml").string() + " --steps 6 --checkpoint-every 6 --quiet --out " +
                    (d / "a").string(),
                d)
                .status,
            0);
  drop_last_row(d / "ring.csv");  // a valid ring still, of 39 points
  fs::rename(d / "s.toml", d / "moved.toml");
  const result r = run("--restart " + (d / "a" / "checkpoint_6.ck").string() + " --quiet", d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "a" / "restart_6" / "summary.json"));  // beside the checkpoint
  EXPECT_EQ(summary(d / "a" / "restart_6")["state_checksum"],
            summary(d / "whole")["state_checksum"]);
}

// A format-1 checkpoint (tests/data/checkpoint_v1: 4 steps of v1_rings.toml, written by
// eec1fa5) names its scene file: with the file where it was, unchanged, it restarts to the
// uninterrupted run's checksum; with a point of its CSV removed since, it is refused in one line
// (format 1 holds no copy of the CSV).
TEST(OwnStructure, AFormatOneCheckpointStillRestarts) {
  const fs::path d = scratch("own_v1");
  std::ifstream in(v1_dir / "checkpoint_4.ck", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 20u);
  std::uint64_t len = 0;  // magic (8), version (4), header length (8), header
  std::memcpy(&len, bytes.data() + 12, 8);
  const auto header = nlohmann::json::parse(bytes.substr(20, len), nullptr, false);
  ASSERT_FALSE(header.is_discarded());
  ASSERT_EQ(header["format_version"], 1);
  const fs::path scene = header["scene_path"].get<std::string>();
  fs::create_directories(scene.parent_path());
  fs::copy_file(v1_dir / "v1_rings.toml", scene, fs::copy_options::overwrite_existing);
  fs::copy_file(v1_dir / "ring.csv", scene.parent_path() / "ring.csv",
                fs::copy_options::overwrite_existing);
  ASSERT_EQ(run(scene.string() + " --quiet --out " + (d / "whole").string(), d).status, 0);
  const std::string ck = (v1_dir / "checkpoint_4.ck").string();
  result r = run("--restart " + ck + " --quiet --out " + (d / "re").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(d / "re")["state_checksum"], summary(d / "whole")["state_checksum"]);
  drop_last_row(scene.parent_path() / "ring.csv");
  r = run("--restart " + ck + " --quiet --out " + (d / "edited").string(), d);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("were they edited since?"), std::string::npos) << r.err;
}

}  // namespace
