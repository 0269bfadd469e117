// What the MPI test programs share: MPI_Init/MPI_Finalize around the whole test module, and
// this process's rank and the rank count of MPI_COMM_WORLD.
#pragma once

#include <boost/test/unit_test.hpp>
#include <mpi.h>

struct MpiFixture {
  MpiFixture() { MPI_Init(nullptr, nullptr); }
  ~MpiFixture() { MPI_Finalize(); }
};
BOOST_TEST_GLOBAL_FIXTURE(MpiFixture);

inline int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

inline int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}
