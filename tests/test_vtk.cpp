// ParaView frames read back by VTK's own readers (Debian's python3-vtk9) and held to the run's
// arrays; the .pvd lists every frame.
#include <gtest/gtest.h>

#include "tests/cli_util.hpp"

namespace {

TEST(Vtk, FramesReadBackByVtkMatchTheRun) {
  const fs::path d = scratch("vtk");
  const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  const result r = run(
      torus +
          " --set grid=32 --set torus.amplitude=0 --steps 4 --frames 2 --planes 4 --save-velocity "
          "--quiet --out " +
          (d / "o").string(),
      d);
  ASSERT_EQ(r.status, 0) << r.err;
  for (int s : {0, 2, 4}) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.vti", s);
    EXPECT_TRUE(fs::exists(d / "o" / "frames" / name)) << name;
  }
  std::ifstream pvd(d / "o" / "frames" / "frames.pvd");
  const std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
  for (const char* f : {"frame_000000.vti", "fibers_000002.vtp", "frame_000004.vti"})
    EXPECT_NE(text.find(f), std::string::npos) << f;
  const std::string cmd = "/usr/bin/python3 " + std::string(FF_SOURCE_DIR) + "/tests/read_vtk.py " +
                          (d / "o").string() + " 4 3400 0.93 >" + (d / "py").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream py(d / "py");
  const std::string out((std::istreambuf_iterator<char>(py)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("ok"), std::string::npos) << out;
}

}  // namespace
