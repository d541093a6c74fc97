// The paths of check-stochastic across MPI ranks (src/mpi/stochastic_mpi.cpp, built only where
// CMake finds MPI): every rank runs the same program, simulates its share of each batch of
// paths (path_share.hpp) and receives the others'; only rank 0 writes the outputs.
#pragma once

#include <memory>

#include "ovm/simulation/path_share.hpp"

namespace ovm::sde::mpi {

void init(int* argc, char*** argv);  // MPI_Init_thread, funneled: only the main thread calls MPI
int rank();
std::unique_ptr<PathShare> share();   // MPI_COMM_WORLD's ranks
void finish();                        // MPI_Finalize
[[noreturn]] void abort(int status);  // MPI_Abort: every rank ends with `status`

}  // namespace ovm::sde::mpi
