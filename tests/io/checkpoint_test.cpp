// Checkpoint files: written collectively, to NAME.tmp and renamed, so that a writer that fails before
// it commits (an exception, a crash) leaves the previous checkpoint whole and readable.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "silodem/io/checkpoint.hpp"

namespace silodem::io {
namespace {

namespace fs = std::filesystem;

fs::path sharedDirectory(const char* test) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  // Rank 0's pid names the folder for every rank.
  int pid = rank == 0 ? static_cast<int>(::getpid()) : 0;
  MPI_Bcast(&pid, 1, MPI_INT, 0, MPI_COMM_WORLD);
  const fs::path dir = fs::temp_directory_path() / ("silodem-checkpoint-" + std::to_string(pid) + "-" + test);
  if (rank == 0) fs::create_directories(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  return dir;
}

void writeCheckpoint(const fs::path& path, std::int64_t step, bool commit) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  CheckpointWriter out(parallel::Context(), path.string());
  out.attribute("step", step);
  const std::vector<double> mine(3 * (rank + 1), static_cast<double>(step));
  out.rows("position", mine, 3);
  if (commit) out.commit();
}

TEST(Checkpoint, AWriterThatDoesNotCommitLeavesThePreviousCheckpoint) {
  const fs::path dir = sharedDirectory("no-commit");
  const fs::path path = dir / "run.checkpoint.h5";
  writeCheckpoint(path, 100, true);
  writeCheckpoint(path, 200, false);  // as if the run died while writing
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  {
    const CheckpointReader in(parallel::Context(), path.string());
    EXPECT_EQ(in.integerAttribute("step"), 100);
    EXPECT_EQ(in.rowCount("position"), static_cast<std::uint64_t>(size * (size + 1) / 2));
    for (double x : in.doubles("position")) EXPECT_EQ(x, 100.0);
  }
  EXPECT_FALSE(fs::exists(dir / "run.checkpoint.h5.tmp")) << "the unfinished file is removed";
  writeCheckpoint(path, 300, true);
  {
    const CheckpointReader in(parallel::Context(), path.string());
    EXPECT_EQ(in.integerAttribute("step"), 300);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) fs::remove_all(dir);
}

TEST(Checkpoint, RefusesAFileThatIsNotOne) {
  const fs::path dir = sharedDirectory("foreign");
  const fs::path path = dir / "plain.txt";
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) std::ofstream(path) << "not HDF5\n";
  MPI_Barrier(MPI_COMM_WORLD);
  try {
    const CheckpointReader in(parallel::Context(), path.string());
    ADD_FAILURE() << "a text file was read as a checkpoint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plain.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("damaged, truncated or not a silodem checkpoint"), std::string::npos)
        << e.what();
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) fs::remove_all(dir);
}

// A checkpoint of an earlier layout (format_version 1: the run's parts stored by position, not under
// named datasets) is refused with what to do, not misread.
TEST(Checkpoint, RefusesTheLayoutOfAnEarlierSilodem) {
  const fs::path dir = sharedDirectory("old-layout");
  const fs::path path = dir / "old.checkpoint.h5";
  writeCheckpoint(path, 100, true);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t attribute = H5Aopen(file, "format_version", H5P_DEFAULT);
    const std::int64_t old = 1;
    ASSERT_GE(H5Awrite(attribute, H5T_NATIVE_INT64, &old), 0);
    H5Aclose(attribute);
    H5Fclose(file);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  try {
    const CheckpointReader in(parallel::Context(), path.string());
    ADD_FAILURE() << "a checkpoint of layout 1 was read";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("old.checkpoint.h5"), std::string::npos) << message;
    EXPECT_NE(message.find("layout version 1"), std::string::npos) << message;
    EXPECT_NE(message.find("reads version 3"), std::string::npos) << message;
    EXPECT_NE(message.find("earlier silodem"), std::string::npos) << message;
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) fs::remove_all(dir);
}

}  // namespace
}  // namespace silodem::io
