// The command line as a user meets it: exit codes, messages, and what happens to the output file when
// the input is bad or a run goes wrong.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Result {
  int exitCode;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `environment`: VAR=VALUE words put before the command.
Result silodem(const std::string& args, const fs::path& dir, const std::string& environment = "") {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command = "cd '" + dir.string() + "' && " + environment + " '" SILODEM_BINARY "' " + args +
                              " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

std::string replacedFirst(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("silodem-cli-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  fs::path dir_;
};

const std::string header = R"([simulation]
dt = 1.0e-5
gravity = [0.0, 0.0, -9.81]
domain = { min = [-0.1, -0.1, -0.1], max = [0.1, 0.1, 0.1] }

[output]
file = "out/run.h5"
series_every = 1.0e-4

[[material]]
name = "glass"
density = 2500.0
youngs_modulus = 1.0e7
poisson_ratio = 0.25

[[contact]]
between = ["glass", "glass"]
normal = "hertz"
)";

const std::string goodStages = R"(
[[stage]]
create = { particles = [ { position = [0.0, 0.0, 0.0], radius = 0.005, material = "glass" },
                         { position = [0.02, 0.0, 0.0], radius = 0.005, material = "glass" } ] }

[[stage]]
run = 1.0e-3
)";

TEST_F(Cli, GoodSceneRunsWritesItsFileAndChecks) {
  write("scene.toml", header + goodStages);
  const auto run = silodem("run scene.toml", dir_);
  EXPECT_EQ(run.exitCode, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/run.h5")) << "output goes where the scene says, relative to the current directory";
  EXPECT_NE(run.out.find("step"), std::string::npos) << "progress lines";
  const auto quiet = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(quiet.exitCode, 0);
  EXPECT_EQ(quiet.out, "") << "--quiet silences progress";
  const auto check = silodem("check scene.toml", dir_);
  EXPECT_EQ(check.exitCode, 0) << check.err;
  EXPECT_NE(check.out.find("particles        2"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("contact time"), std::string::npos);
  EXPECT_NE(check.out.find("Rayleigh step"), std::string::npos);
  EXPECT_NE(check.out.find("memory"), std::string::npos);
}

// check's time prediction comes from the cost model it finds (here SILODEM_COST_MODEL): on 1 rank
// and on --ranks P; a bad model or rank count is bad input.
TEST_F(Cli, CheckPredictsTheTimeFromTheCostModel) {
  write("scene.toml", header + goodStages);
  const std::string stepping = "base_us = 1.0\nper_contact_us = 0.5\ndense_contacts = 4.0\nrebuild_us = 1.0\n";
  std::string model = "measured = \"for the test\"\n";
  for (const char* kind : {"frictionless", "friction", "friction_rolling", "friction_epsd"})
    model += std::string("[stepping.") + kind + "]\n" + stepping;
  model += "[ranks]\ntwo_rank_speedup = 2.0\n[fixed]\n";
  write("model.toml", model);
  const auto check = silodem("check scene.toml --ranks 4", dir_);  // the shipped or the user's model
  EXPECT_EQ(check.exitCode, 0) << check.err;
  const auto mine = silodem("check scene.toml --ranks 4", dir_, "SILODEM_COST_MODEL=model.toml");
  ASSERT_EQ(mine.exitCode, 0) << mine.err;
  // 2 particles x 100 steps at (1 + 0.5 x 4) µs = 600 µs on one rank, 150 µs on 4 (2 x 2 / 2 a rank).
  EXPECT_NE(mine.out.find("work             100 steps, 200 particle-steps at 4.00 contacts"), std::string::npos)
      << mine.out;
  EXPECT_NE(mine.out.find("about 0.0006 s on 1 rank (stepping 0.0006 s"), std::string::npos) << mine.out;
  EXPECT_NE(mine.out.find("about 0.00015 s on 4 ranks (stepping 0.00015 s"), std::string::npos) << mine.out;
  EXPECT_NE(mine.out.find("cost model       model.toml (for the test)"), std::string::npos) << mine.out;

  write("model.toml", replacedFirst(model, "two_rank_speedup = 2.0", "two_rank_speedup = \"fast\""));
  const auto bad = silodem("check scene.toml", dir_, "SILODEM_COST_MODEL=model.toml");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("model.toml:23:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("ranks.two_rank_speedup"), std::string::npos) << bad.err;
  for (const char* ranks : {"0", "two", ""}) {
    const auto wrong = silodem(std::string("check scene.toml --ranks ") + ranks, dir_);
    EXPECT_EQ(wrong.exitCode, 2) << ranks;
    EXPECT_NE(wrong.err.find("--ranks takes a whole number of ranks >= 1"), std::string::npos) << wrong.err;
  }
}

// Bad input: FILE:LINE:COL: message on stderr, exit code 2, and the output file is neither created nor
// overwritten.
TEST_F(Cli, BadInputExitsTwoAndTouchesNoOutput) {
  write("scene.toml", header + "\n[[stage]]\nrun = -1.0\n");
  auto r = silodem("run scene.toml", dir_);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.err.rfind("scene.toml:", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out/run.h5")) << "no file may be created";

  fs::create_directories(dir_ / "out");
  write("out/run.h5", "previous results");
  write("scene.toml", header + goodStages + "\n[[stage]]\nrun = 0.001\nfoo = 1\n");
  r = silodem("run scene.toml", dir_);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("scene.toml:"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "out/run.h5"), "previous results") << "an existing output must not be overwritten";

  write("scene.toml", header + "this is not toml = = \n");
  r = silodem("check scene.toml", dir_);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("scene.toml:19:"), std::string::npos) << r.err;
}

TEST_F(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(silodem("", dir_).exitCode, 2);
  EXPECT_EQ(silodem("fly scene.toml", dir_).exitCode, 2);
  write("scene.toml", header + goodStages);
  const auto r = silodem("run scene.toml --fast", dir_);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--fast"), std::string::npos);
  const auto missing = silodem("run nowhere.toml", dir_);
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_NE(missing.err.find("nowhere.toml"), std::string::npos) << missing.err;
}

// Numerical trouble stops the run with a message naming the particle, where and when, and the likely
// cause; the file written up to then stays readable.
TEST_F(Cli, TroubleStopsTheRunAndKeepsTheFileReadable) {
  write("scene.toml", header + R"(
[[stage]]
create = { particles = [ { position = [0.0, 0.0, 0.0], radius = 0.005, material = "glass" } ] }

[[stage]]
run = 1.0e-3

[[stage]]
create = { particles = [ { position = [0.05, 0.0, 0.0], velocity = [-2000.0, 0.0, 0.0], radius = 0.005, material = "glass" } ] }

[[stage]]
run = 1.0e-3
)");
  const auto r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("particle 1 at ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t = 0.00101 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than a link cell"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reduce dt"), std::string::npos) << r.err;

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen((dir_ / "out/run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0) << "the output must stay a valid HDF5 file";
  const hid_t time = H5Dopen2(file, "/series/time", H5P_DEFAULT);
  ASSERT_GE(time, 0);
  const hid_t space = H5Dget_space(time);
  hsize_t rows = 0;
  H5Sget_simple_extent_dims(space, &rows, nullptr);
  EXPECT_GE(rows, 10u) << "the series written before the failure is kept";
  EXPECT_GT(H5Lexists(file, "/snapshots/000000", H5P_DEFAULT), 0);
  H5Sclose(space);
  H5Dclose(time);
  H5Fclose(file);
}

// A particle thrown out of the domain by an instability: exit 3, not a silent removal. Three spheres
// in a chain between a floor and a ceiling at 0.9 of the one-contact limit (accepted with the dense-
// packing warning; tests/stability/lost_particles_test.cpp).
TEST_F(Cli, AnEjectedParticleStopsTheRun) {
  write("scene.toml", R"([simulation]
dt = 0.0041188
domain = { min = [-0.03, -0.03, -0.01], max = [0.03, 0.03, 0.07] }
[[material]]
name = "ball"
density = 2500
youngs_modulus = 1e7
poisson_ratio = 0.3
[[contact]]
between = ["ball", "ball"]
normal = "linear"
normal_stiffness = 1000
[[wall]]
name = "floor"
material = "ball"
vertices = [[-0.03, -0.03, 0], [0.03, -0.03, 0], [0.03, 0.03, 0], [-0.03, 0.03, 0]]
[[wall]]
name = "ceiling"
material = "ball"
vertices = [[-0.03, -0.03, 0.06], [-0.03, 0.03, 0.06], [0.03, 0.03, 0.06], [0.03, -0.03, 0.06]]
[[stage]]
create = { particles = [ { position = [0, 0, 0.01], velocity = [0.0001, 0, 0.01], radius = 0.01, material = "ball" },
  { position = [0, 0, 0.03], radius = 0.01, material = "ball" }, { position = [0, 0, 0.05], radius = 0.01, material = "ball" } ] }
[[stage]]
run = 1.0
)");
  const auto r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("warning: dt = 0.0041188 s is within the stability limit of one contact"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("left the domain through its"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a numerical instability threw it out"), std::string::npos) << r.err;
}

// A floor raised at 5 mm/s squeezes a sphere against a fixed ceiling: the contacts cannot give way, the
// overlap grows to a radius, and the run stops (exit 3) saying that the wall moves and what to change.
TEST_F(Cli, AWallPressingAParticleThroughStopsTheRun) {
  write("scene.toml", R"([simulation]
dt = 1e-5
domain = { min = [-0.03, -0.03, -0.01], max = [0.03, 0.03, 0.04] }
[[material]]
name = "ball"
density = 2500
youngs_modulus = 1e5
poisson_ratio = 0.3
[[material]]
name = "rigid"
density = 7800
youngs_modulus = 1e11
poisson_ratio = 0.3
[[contact]]
between = ["ball", "ball"]
normal = "hertz"
[[contact]]
between = ["ball", "rigid"]
normal = "hertz"
[[wall]]
name = "floor"
material = "ball"
vertices = [[-0.03, -0.03, 0], [0.03, -0.03, 0], [0.03, 0.03, 0], [-0.03, 0.03, 0]]
[[wall]]
name = "ceiling"        # stiff: the soft floor's contact takes the overlap
material = "rigid"
vertices = [[-0.03, -0.03, 0.02], [-0.03, 0.03, 0.02], [0.03, 0.03, 0.02], [0.03, -0.03, 0.02]]
[[motion]]
walls = "floor"
velocity = [0, 0, 0.005]
[[stage]]
create = { particles = [ { position = [0, 0, 0.01], radius = 0.01, material = "ball" } ] }
[[stage]]
run = 4.0
)");
  const auto r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("overlaps wall 'floor'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("The wall moves"), std::string::npos) << r.err;
}

// A move stage that starts a motion of a wall another motion still moves: an input error found at the
// stage (exit 2), naming both motions' lines and the wall.
TEST_F(Cli, AMoveStageOnAWallStillMovingIsAnInputError) {
  write("scene.toml", header + R"(
[[wall]]
name = "floor"
material = "glass"
vertices = [[-0.05, -0.05, -0.05], [0.05, -0.05, -0.05], [0.05, 0.05, -0.05], [-0.05, 0.05, -0.05]]
[[motion]]
walls = "floor"
velocity = [0.001, 0.0, 0.0]
[[motion]]
name = "lift"
walls = "floor"
velocity = [0.0, 0.0, 0.001]
[[stage]]
run = 1e-4
[[stage]]
move = ["lift"]
)");
  const auto r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("while the [[motion]] at line "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("still moves its wall \"floor\""), std::string::npos) << r.err;
}

TEST_F(Cli, DeepOverlapStopsTheRun) {
  write("scene.toml", header + R"(
[[stage]]
create = { particles = [ { position = [0.0, 0.0, 0.0], velocity = [50.0, 0.0, 0.0], radius = 0.005, material = "glass" },
                         { position = [0.0105, 0.0, 0.0], velocity = [-50.0, 0.0, 0.0], radius = 0.005, material = "glass" } ] }

[[stage]]
run = 1.0e-2
)");
  // 100 m/s against E = 10 MPa: Hertz would need an overlap of 2.8 radii to stop the spheres.
  const auto r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("overlaps particle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("of its radius"), std::string::npos) << r.err;
}

// Particles created overlapping: a list or lattice overlapping itself is bad input before anything
// runs; one overlapping the particles a run left behind stops the run at its create stage (exit code 2,
// FILE:LINE:COL of the stage), and the file written up to then stays readable.
TEST_F(Cli, CreatingOverlappingParticlesIsBadInput) {
  write("scene.toml", header + R"(
[[stage]]
create = { particles = [ { position = [0.0, 0.0, 0.0], radius = 0.005, material = "glass" },
                         { position = [0.008, 0.0, 0.0], radius = 0.005, material = "glass" } ] }
)");
  auto r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(r.err.rfind("scene.toml:22:39: particles[1] overlaps particles[0] (line 21)", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out/run.h5"));

  write("scene.toml", header + R"(
[[stage]]
create = { particles = [ { position = [0.0, 0.0, 0.0], radius = 0.005, material = "glass" } ] }

[[stage]]
run = 1.0e-3

[[stage]]
create = { particles = [ { position = [0.0, 0.0, 0.008], radius = 0.005, material = "glass" } ] }

[[stage]]
run = 1.0e-3
)");
  r = silodem("run scene.toml --quiet", dir_);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(r.err.rfind("scene.toml:27:10: create stage at t = 0.001 s: the new particle particles[0] (id 1) at "
                        "[0, 0, 0.008] m, radius 0.005 m, overlaps the existing particle id 0 at [0, 0, -4.9",
                        0),
            0u)
      << r.err;
  EXPECT_NE(r.err.find("particles may touch but not overlap"), std::string::npos) << r.err;

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen((dir_ / "out/run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0) << "the output must stay a valid HDF5 file";
  const hid_t time = H5Dopen2(file, "/series/time", H5P_DEFAULT);
  ASSERT_GE(time, 0);
  const hid_t space = H5Dget_space(time);
  hsize_t rows = 0;
  H5Sget_simple_extent_dims(space, &rows, nullptr);
  EXPECT_GE(rows, 10u) << "the series of the first run stage is kept";
  H5Sclose(space);
  H5Dclose(time);
  H5Fclose(file);
}

}  // namespace

// A checkpoint that is cut short, not a checkpoint, or from another scene is refused with a message
// naming it, before the output file is touched; a scene with stages appended may continue.
TEST_F(Cli, RestartRefusesBadCheckpointsAndAcceptsAppendedStages) {
  write("scene.toml", header + goodStages);
  ASSERT_EQ(silodem("run scene.toml --quiet", dir_).exitCode, 0);
  const fs::path checkpoint = dir_ / "out/run.checkpoint.h5";
  ASSERT_TRUE(fs::exists(checkpoint)) << "a checkpoint at the end of the timeline";
  EXPECT_FALSE(fs::exists(dir_ / "out/run.checkpoint.h5.tmp")) << "the temporary file is renamed";
  EXPECT_NE(slurp(dir_ / "out/run.xdmf").find("/snapshots/000000/position"), std::string::npos)
      << "the XDMF file for ParaView lies beside the output";
  const std::string output = slurp(dir_ / "out/run.h5");

  fs::copy_file(checkpoint, dir_ / "half.h5");
  fs::resize_file(dir_ / "half.h5", fs::file_size(checkpoint) / 2);
  const auto truncated = silodem("run scene.toml --restart half.h5", dir_);
  EXPECT_NE(truncated.exitCode, 0);
  EXPECT_NE(truncated.err.find("checkpoint 'half.h5'"), std::string::npos) << truncated.err;
  EXPECT_NE(truncated.err.find("damaged, truncated or not a silodem checkpoint"), std::string::npos) << truncated.err;

  const auto foreign = silodem("run scene.toml --restart out/run.h5", dir_);
  EXPECT_NE(foreign.exitCode, 0);
  EXPECT_NE(foreign.err.find("not a silodem checkpoint"), std::string::npos) << foreign.err;

  const auto missing = silodem("run scene.toml --restart nothing.h5", dir_);
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.err.find("checkpoint 'nothing.h5': no such file"), std::string::npos) << missing.err;

  write("other.toml", replacedFirst(header, "dt = 1.0e-5", "dt = 2.0e-5") + goodStages);
  const auto other = silodem("run other.toml --restart out/run.checkpoint.h5", dir_);
  EXPECT_EQ(other.exitCode, 2);
  EXPECT_NE(other.err.find("does not belong to this scene"), std::string::npos) << other.err;
  EXPECT_EQ(slurp(dir_ / "out/run.h5"), output) << "a refused restart leaves the output file alone";

  write("scene.toml", header + goodStages + "\n[[stage]]\nrun = 1.0e-3\n");
  const auto longer = silodem("run scene.toml --quiet --restart out/run.checkpoint.h5", dir_);
  EXPECT_EQ(longer.exitCode, 0) << longer.err;
}

namespace {

// `silodem render` on the two-sphere run: spheres of radius 5 mm at x = 0 and x = 0.02 m.
class CliRender : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    write("scene.toml", header + goodStages);
    ASSERT_EQ(silodem("run scene.toml --quiet", dir_).exitCode, 0);
  }
};

TEST_F(CliRender, DrawsAPictureFromTheFile) {
  const auto r = silodem("render out/run.h5 --snapshot -1 --size 64x48 --color radius -o pictures/a.png", dir_);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "pictures/a.png")) << "the picture's folder is created";
  EXPECT_NE(r.out.find("2 particles"), std::string::npos) << r.out;
  const auto byTime = silodem("render out/run.h5 --time 0 --size 64x48 -o b.png", dir_);
  EXPECT_EQ(byTime.exitCode, 0) << byTime.err;
  EXPECT_NE(byTime.out.find("snapshot 0"), std::string::npos) << byTime.out;
}

// Bad view options: exit 2, a message naming the option, what was wrong and what is allowed, no picture.
TEST_F(CliRender, BadViewOptionsSayWhatIsWrong) {
  struct Case {
    std::string args, fragment;
  };
  const Case cases[] = {
      {"--color velocity",
       "--color must be \"speed\", \"radius\", \"material\", \"id\", \"rank\", \"contacts\" or \"grey\""},
      {"--colour speed", "unknown view option '--colour' (did you mean 'color'?)"},
      {"--clip 0,0,0,0.1,0.1,0", "--clip is an empty box"},
      {"--clip 0.05,0.05,0.05,0.06,0.06,0.06", "nothing to draw"},
      {"--snapshot 0 --projection perspective --position 0.001,0,0 --target 0.02,0,0",
       "the camera at (0.001, 0, 0) is inside the particle at (0, 0, 0) of radius 0.005"},
      {"--snapshot 7", "--snapshot 7 is not in the file: it has snapshots 0 to 1"},
      {"--forces", "has no contacts, which --forces draws: set [output] contacts = true"},
      {"--size 10x10", "--size must be width and height in pixels, 16 to 16384 each"},
      {"--color-walls pressure", "walls coloured by pressure need the run's load maps: add map = { rows = R, columns = C }"},
      {"--color-walls hot", "--color-walls must be \"plain\" or \"pressure\""},
  };
  for (const auto& c : cases) {
    const auto r = silodem("render out/run.h5 " + c.args + " -o bad.png", dir_);
    EXPECT_EQ(r.exitCode, 2) << c.args;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.args << "\n  got: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad.png")) << c.args;
  }
  const auto missing = silodem("render nowhere.h5 -o bad.png", dir_);
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_NE(missing.err.find("nowhere.h5: no such file"), std::string::npos) << missing.err;
  const auto noPicture = silodem("render out/run.h5 --color speed", dir_);
  EXPECT_EQ(noPicture.exitCode, 2);
  EXPECT_NE(noPicture.err.find("give -o PICTURE.png"), std::string::npos) << noPicture.err;
}

}  // namespace

namespace {

// --set changes one scene value before validation; its errors name the option.
TEST_F(Cli, SetOverridesSceneValues) {
  write("scene.toml", header + goodStages);
  const auto check = silodem("check scene.toml --set simulation.dt=2e-5 --set 'material[glass].density=5000'", dir_);
  EXPECT_EQ(check.exitCode, 0) << check.err;
  EXPECT_NE(check.out.find("dt = 2e-05 s is inside both"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("restitution      expected error about"), std::string::npos) << check.out;
  const auto run = silodem("run scene.toml --quiet --set output.file=other.h5 --set stage[1].run=2e-4", dir_);
  EXPECT_EQ(run.exitCode, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir_ / "other.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "out/run.h5"));
  struct Case {
    std::string set, fragment;
  };
  const Case cases[] = {
      {"simulation.dt=-1", "--set simulation.dt=-1: dt must be > 0 s, got -1"},
      {"'material[sand].density=1'",
       "--set material[sand].density=1: no [[material]] is named 'sand' (the names: glass)"},
      {"stage[5].run=1", "--set stage[5].run=1: [[stage]] has 2 tables (0 to 1), not 5"},
      {"contact[0].normal=banana", "--set contact[0].normal=banana: normal must be \"hkk\", \"hertz\" or \"linear\""},
      {"simulation", "--set simulation: expected KEY=VALUE"},
  };
  for (const auto& c : cases) {
    const auto r = silodem("check scene.toml --set " + c.set, dir_);
    EXPECT_EQ(r.exitCode, 2) << c.set;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.set << "\n  got: " << r.err;
  }
}

}  // namespace
