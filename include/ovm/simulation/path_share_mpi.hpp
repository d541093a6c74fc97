// The paths of check-stochastic across MPI ranks (src/mpi/stochastic_mpi.cpp, built only where
// CMake finds MPI): every rank runs the same program, simulates its share of each batch of
// paths (path_share.hpp) and receives the others'; only rank 0 writes the outputs.
#pragma once

#include <memory>

#include "ovm/simulation/path_share.hpp"

namespace ovm::sde::mpi {

std::unique_ptr<PathShare> share();  // MPI_COMM_WORLD's ranks (MPI started: ovm/io/mpi.hpp)

}  // namespace ovm::sde::mpi
