// The MPI calls of the executables that run across ranks (certify-atlas --mpi, check-stochastic
// --mpi; src/mpi/mpi.cpp, built into them only where CMake finds MPI): starting and stopping
// MPI and this process's rank. What the ranks exchange is in atlas_mpi.hpp and
// path_share_mpi.hpp.
#pragma once

namespace ovm::mpi {

void init(int* argc, char*** argv);  // MPI_Init_thread, funneled: only the main thread calls MPI
int rank();                          // in MPI_COMM_WORLD
int size();
void finalize();                      // MPI_Finalize
[[noreturn]] void abort(int status);  // MPI_Abort: every rank ends with `status`

}  // namespace ovm::mpi
