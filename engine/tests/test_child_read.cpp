// The IC read in a child process (io/child_read.hpp): what crosses the pipe is exactly what the
// in-process read returns, and a child that throws, crashes or hangs becomes one InputError naming
// the file, while the parent lives on.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "cli_helpers.hpp"
#include "core/errors.hpp"
#include "io/child_read.hpp"

using namespace arena;
using namespace arena::test;

namespace {

std::string message_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ChildRead, ReturnsTheChildsBytesExactly) {
  // Larger than a pipe's buffer and not a multiple of the parent's 1 MB reads.
  std::string bytes(5'000'003, '\0');
  for (std::size_t k = 0; k < bytes.size(); ++k) bytes[k] = static_cast<char>((k * 2654435761u) >> 13);
  const auto write_in_pieces = [&](const ByteSink& write) {
    write(bytes.data(), 1);
    write(bytes.data() + 1, bytes.size() - 1);
  };
  EXPECT_EQ(read_in_child("f.hdf5", write_in_pieces, std::chrono::seconds(60)).view(), bytes);
  EXPECT_EQ(read_in_child(
                "f.hdf5", [](const ByteSink&) {}, std::chrono::seconds(60))
                .view(),
            "");
}

TEST(ChildRead, TheChildsMemoryIsNotTheParents) {
  int touched = 0;
  read_in_child(
      "f.hdf5",
      [&](const ByteSink&) {
        touched = 1;  // what a library corrupting its heap would do: it stays in the child
      },
      std::chrono::seconds(60));
  EXPECT_EQ(touched, 0);
}

TEST(ChildRead, PassesTheChildsExceptionsOn) {
  const auto input_error = [] {
    read_in_child(
        "f.hdf5", [](const ByteSink&) { throw InputError("f.hdf5: missing group /Header"); }, std::chrono::seconds(60));
  };
  EXPECT_THROW(input_error(), InputError);
  EXPECT_EQ(message_of(input_error), "f.hdf5: missing group /Header");
  const auto other = [] {
    read_in_child(
        "f.hdf5", [](const ByteSink&) { throw std::length_error("vector too long"); }, std::chrono::seconds(60));
  };
  EXPECT_THROW(other(), std::runtime_error);
  EXPECT_EQ(message_of(other), "vector too long");
}

TEST(ChildRead, AChildKilledByASignalIsBadInputNamingTheFile) {
  for (const int signal_number : {SIGSEGV, SIGABRT, SIGBUS}) {
    const auto crash = [&] {
      read_in_child(
          "dir/ic.hdf5",
          [&](const ByteSink&) {
            std::signal(signal_number, SIG_DFL);
            std::raise(signal_number);
          },
          std::chrono::seconds(60));
    };
    EXPECT_THROW(crash(), InputError);
    EXPECT_EQ(message_of(crash), "dir/ic.hdf5: the HDF5 library failed reading this file (corrupt structure; signal " +
                                     std::to_string(signal_number) + ")");
  }
}

TEST(ChildRead, TheChildsStderrIsPassedOnOnlyIfTheReadCameBack) {
  testing::internal::CaptureStderr();
  read_in_child(
      "f.hdf5", [](const ByteSink&) { std::fputs("f.hdf5: a warning of the reader\n", stderr); },
      std::chrono::seconds(60));
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "f.hdf5: a warning of the reader\n");
  // A crash report (glibc's, or a sanitizer's: many lines) stays out of the one-line error.
  testing::internal::CaptureStderr();
  EXPECT_THROW(read_in_child(
                   "f.hdf5",
                   [](const ByteSink&) {
                     std::fputs("==1==ERROR: AddressSanitizer: SEGV\n", stderr);
                     std::signal(SIGSEGV, SIG_DFL);
                     std::raise(SIGSEGV);
                   },
                   std::chrono::seconds(60)),
               InputError);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(ChildRead, AChildThatHangsIsKilledAtTheTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const auto hang = [&] {
    read_in_child(
        "dir/ic.hdf5",
        [](const ByteSink&) {
          for (;;) pause();
        },
        std::chrono::seconds(1));
  };
  const std::string message = message_of(hang);
  EXPECT_EQ(message.rfind("dir/ic.hdf5: the HDF5 library did not finish reading this file in 1 s", 0), 0u) << message;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

TEST(ChildRead, InterruptSignalsDoNotKillTheChild) {
  // Ctrl-C reaches the whole process group; the parent's handler records it, the read completes.
  const auto bytes = read_in_child(
      "f.hdf5",
      [](const ByteSink& write) {
        std::raise(SIGINT);
        std::raise(SIGTERM);
        std::raise(SIGHUP);
        write("read", 4);
      },
      std::chrono::seconds(60));
  EXPECT_EQ(bytes.view(), "read");
}

TEST(ChildRead, TheIcReadInTheChildIsTheInProcessRead) {
  const auto dir = temporary_directory("child-read-ic");
  const auto path = dir + "/ic.hdf5";
  InitialConditions written = lattice(7, 1.0, 1.0, 0.3, 11);
  for (std::size_t i = 0; i < written.x.size(); ++i) {
    written.v[i] = {0.1 * i, -0.2, 1e-300};
    written.u[i] = 1.0 + i;
    written.id[i] = 1000 + 3 * i;
  }
  write_ic(path, {}, written);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const auto direct = read_initial_conditions(static_cast<std::int64_t>(file), path, true);
  H5Fclose(file);
  const auto via_child = read_initial_conditions(path, true);
  ASSERT_EQ(via_child.x.size(), direct.x.size());
  for (std::size_t i = 0; i < direct.x.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(via_child.x[i][a], direct.x[i][a]);
      EXPECT_EQ(via_child.v[i][a], direct.v[i][a]);
    }
    EXPECT_EQ(via_child.m[i], direct.m[i]);
    EXPECT_EQ(via_child.h[i], direct.h[i]);
    EXPECT_EQ(via_child.u[i], direct.u[i]);
    EXPECT_EQ(via_child.id[i], direct.id[i]);
  }
  for (int a = 0; a < 3; ++a) EXPECT_EQ(via_child.box.size[a], direct.box.size[a]);
  EXPECT_EQ(via_child.box.periodic, direct.box.periodic);
  EXPECT_EQ(read_initial_conditions(path, false).box.periodic, false);
}

TEST(ChildRead, TimeoutGrowsWithTheFileAndCanBeSet) {
  const auto dir = temporary_directory("child-read-timeout");
  std::ofstream(dir + "/small") << "x";
  unsetenv("ARENA_READ_TIMEOUT");
  EXPECT_EQ(hdf5_read_timeout(dir + "/small"), std::chrono::seconds(60));
  EXPECT_EQ(hdf5_read_timeout(dir + "/missing"), std::chrono::seconds(60));
  std::ofstream(dir + "/large") << std::string(3'500'000, 'x');
  EXPECT_EQ(hdf5_read_timeout(dir + "/large"), std::chrono::seconds(63));
  setenv("ARENA_READ_TIMEOUT", "7", 1);
  EXPECT_EQ(hdf5_read_timeout(dir + "/small"), std::chrono::seconds(7));
  for (const char* bad : {"0", "-3", "soon", "5s", ""}) {
    setenv("ARENA_READ_TIMEOUT", bad, 1);
    EXPECT_THROW(hdf5_read_timeout(dir + "/small"), InputError) << bad;
  }
  unsetenv("ARENA_READ_TIMEOUT");
}

}  // namespace
