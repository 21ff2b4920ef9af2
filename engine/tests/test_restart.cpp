// Checkpoint/restart and determinism (issue 8): a run killed at a random step and continued
// from its restart files ends with the same snapshots, bit for bit, as one never interrupted;
// SIGTERM writes a restart file and exits 3; two identical runs write identical files.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "cli_helpers.hpp"

using namespace arena;
using namespace arena::test;
namespace fs = std::filesystem;

namespace {

struct Scene {
  std::string name, yaml;
  InitialConditions ic;
};

// A lattice with a hot spot at its centre: many bins, wake-ups and tree rebuilds.
InitialConditions hot_spot() {
  auto ic = lattice(10, 1.0, 1e-5, 0.01, 4);
  for (std::size_t i = 0; i < ic.x.size(); ++i)
    if (norm2(ic.x[i] - Vec3{0.5, 0.5, 0.5}) < 0.015) ic.u[i] = 20.0;
  return ic;
}

// PU with the limiter on the hot spot.
Scene blast() {
  return {"blast",
          "Scheme: {name: pu, kernel: wendland-c2}\n"
          "TimeIntegration: {time_end: 0.04, dt_max: 0.01}\n"
          "InitialConditions: {file_name: ic.hdf5, periodic: true}\n"
          "Snapshots: {basename: snap, output_dir: out, output_list: [0.01, 0.02, 0.03]}\n"
          "Statistics: {delta_time: 0.001}\n",
          hot_spot()};
}

// GIZMO-MFV (masses change) collapsing under gravity in an open box: the gravity tree's
// refit-or-rebuild state must survive the restart too.
Scene collapse() {
  return {"collapse",
          "Scheme: {name: gizmo-mfv, kernel: cubic-spline}\n"
          "TimeIntegration: {time_end: 0.3, dt_max: 0.01, timestep_limiter: false}\n"
          "InitialConditions: {file_name: ic.hdf5, periodic: false}\n"
          "Snapshots: {basename: snap, output_dir: out, output_list: [0.1, 0.2]}\n"
          "Statistics: {delta_time: 0.01}\n"
          "Gravity: {enabled: true, softening: 0.02}\n",
          lattice_ball(12, 0.45, 0.05)};
}

// GIZMO-MFM on a hot spot without gravity: its lazy drift (docs/physics.md 3.7) keeps stale
// leaves and the tick of the last drift (P's interval, 2.5) across the restart.
Scene gizmo_blast() {
  return {"gizmo_blast",
          "Scheme: {name: gizmo-mfm, kernel: wendland-c2}\n"
          "TimeIntegration: {time_end: 0.02, dt_max: 0.01}\n"
          "InitialConditions: {file_name: ic.hdf5, periodic: true}\n"
          "Snapshots: {basename: snap, output_dir: out, output_list: [0.005, 0.01, 0.015]}\n"
          "Statistics: {delta_time: 0.001}\n",
          hot_spot()};
}

std::string prepare(const Scene& scene) {
  const auto dir = temporary_directory("restart-" + scene.name);
  write_ic(dir + "/ic.hdf5", {}, scene.ic);
  std::ofstream(dir + "/params.yml") << scene.yaml;
  return dir;
}

// Starts `arena run` in the background (stdout and stderr to DIR/log.txt).
pid_t spawn(const std::string& dir, const std::vector<std::string>& extra) {
  std::vector<std::string> args{ARENA_BINARY, "run", dir + "/params.yml", "--threads", "2", "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string log = dir + "/log.txt";
    if (!std::freopen(log.c_str(), "a", stdout) || !std::freopen(log.c_str(), "a", stderr)) _exit(127);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Exit code, or -signal if killed; -1000 if still running.
int poll(pid_t pid, bool block) {
  int status = 0;
  if (waitpid(pid, &status, block ? 0 : WNOHANG) == 0) return -1000;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

void expect_same_outputs(const std::string& reference, const std::string& other) {
  for (const auto& entry : fs::directory_iterator(reference)) {
    const auto name = entry.path().filename().string();
    if (entry.path().extension() != ".hdf5") continue;
    SCOPED_TRACE(name);
    const auto a = snapshot_bytes(entry.path().string()), b = snapshot_bytes(other + "/" + name);
    EXPECT_FALSE(a.datasets.empty());
    EXPECT_TRUE(a == b) << "snapshot differs from the uninterrupted run";
  }
  EXPECT_EQ(read_text(reference + "/statistics.txt"), read_text(other + "/statistics.txt"));
}

class Restart : public ::testing::TestWithParam<Scene (*)()> {};

TEST_P(Restart, KilledAtARandomStepAndContinuedIsBitIdentical) {
  const Scene scene = GetParam()();
  const auto dir = prepare(scene);
  ASSERT_EQ(run_arena("run " + dir + "/params.yml --threads 2 --set Snapshots.output_dir=ref").exit_code, 0);
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  int killed_after_ms = -1;
  for (int attempt = 0, window_ms = 400; attempt < 6 && killed_after_ms < 0; ++attempt, window_ms /= 2) {
    fs::remove_all(dir + "/out");
    const pid_t pid = spawn(dir, {"--set", "Restarts.delta_wall_seconds=0"});
    while (!fs::exists(dir + "/out/restart/restart.bin") && poll(pid, false) == -1000)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const int delay = std::uniform_int_distribution<int>(0, window_ms)(rng);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    kill(pid, SIGKILL);
    if (poll(pid, true) == -SIGKILL) killed_after_ms = delay;  // else it finished first: try sooner
  }
  ASSERT_GE(killed_after_ms, 0) << "the run always finished before the kill";
  EXPECT_FALSE(fs::exists(dir + "/out/statistics.txt")) << "killed run looks finished";
  const auto resumed = run_arena("run --restart " + dir + "/out/restart --threads 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.stderr_text;
  expect_same_outputs(dir + "/ref", dir + "/out");
  EXPECT_FALSE(fs::exists(dir + "/out/restart")) << "a finished run keeps no restart files by default";
  EXPECT_NE(read_text(dir + "/out/run_summary.json").find("\"status\": \"ok\""), std::string::npos);
}

TEST_P(Restart, SigtermWritesARestartFileAndExitsThree) {
  const Scene scene = GetParam()();
  const auto dir = prepare(scene);
  ASSERT_EQ(run_arena("run " + dir + "/params.yml --threads 2 --set Snapshots.output_dir=ref").exit_code, 0);
  const pid_t pid = spawn(dir, {});
  // Wait for a few statistics rows, so the run is under way.
  while (count_lines(read_text(dir + "/out/statistics.txt.tmp")) < 4 && poll(pid, false) == -1000)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  kill(pid, SIGTERM);
  const int code = poll(pid, true);
  ASSERT_EQ(code, 3) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("arena run --restart"), std::string::npos);
  EXPECT_NE(read_text(dir + "/out/run_summary.json").find("\"status\": \"interrupted\""), std::string::npos);
  ASSERT_TRUE(fs::exists(dir + "/out/restart/restart.bin"));
  const auto resumed = run_arena("run --restart " + dir + "/out/restart --threads 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.stderr_text;
  expect_same_outputs(dir + "/ref", dir + "/out");
}

TEST_P(Restart, TwoIdenticalRunsWriteIdenticalFiles) {
  const Scene scene = GetParam()();
  const auto dir = prepare(scene);
  ASSERT_EQ(run_arena("run " + dir + "/params.yml --threads 2").exit_code, 0);
  fs::rename(dir + "/out", dir + "/first");
  ASSERT_EQ(run_arena("run " + dir + "/params.yml --threads 2").exit_code, 0);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/first")) {
    if (entry.path().filename() == "run_summary.json") continue;  // wall times
    SCOPED_TRACE(entry.path().filename().string());
    EXPECT_EQ(read_text(entry.path().string()), read_text(dir + "/out/" + entry.path().filename().string()));
    ++files;
  }
  EXPECT_GE(files, 4);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Restart, ::testing::Values(&blast, &collapse, &gizmo_blast), [](const auto& info) {
  return std::string(info.index == 0 ? "blast" : info.index == 1 ? "collapse" : "gizmo_blast");
});

TEST(Restart, FallsBackToThePreviousFileAndRejectsAMissingOne) {
  const auto dir = prepare(blast());
  ASSERT_EQ(run_arena("run " + dir + "/params.yml --threads 2 --set Snapshots.output_dir=ref").exit_code, 0);
  // Keep the files of a finished run: restart.bin then holds the state before the last step.
  ASSERT_EQ(run_arena("run " + dir +
                      "/params.yml --threads 2 --set Restarts.delta_wall_seconds=0 "
                      "--set Restarts.keep_at_end=true")
                .exit_code,
            0);
  ASSERT_TRUE(fs::exists(dir + "/out/restart/restart.prev.bin"));
  fs::resize_file(dir + "/out/restart/restart.bin", fs::file_size(dir + "/out/restart/restart.bin") / 2);  // torn
  const auto resumed = run_arena("run --restart " + dir + "/out/restart --threads 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.stderr_text;
  expect_same_outputs(dir + "/ref", dir + "/out");
  fs::create_directories(dir + "/empty");
  const auto missing = run_arena("run --restart " + dir + "/empty");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(count_lines(missing.stderr_text), 1) << missing.stderr_text;
  EXPECT_NE(missing.stderr_text.find("no complete restart file"), std::string::npos) << missing.stderr_text;
}

}  // namespace
