#include <gtest/gtest.h>

#include "silodem/parallel/context.hpp"

int main(int argc, char** argv) {
  silodem::parallel::Environment mpi(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
