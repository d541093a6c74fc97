// certify-atlas across processes (MPI; src/mpi/atlas_mpi.cpp, built only where CMake finds
// MPI): rank 0 runs the atlas and hands pieces to the other ranks one at a time, as they
// finish (a work queue); each rank evaluates a piece exactly as a local thread would, so the
// atlas does not depend on the number of ranks.
#pragma once

#include <memory>

#include "ovm/certificates/atlas.hpp"

namespace ovm::atlas::mpi {

// The other ranks: receive tasks, evaluate them, send the results back, until rank 0 says stop.
void worker_loop();
std::unique_ptr<Remote> remote();  // rank 0's view of ranks 1..size-1
void finish();                     // rank 0: tell the workers to stop; every rank: MPI_Finalize

}  // namespace ovm::atlas::mpi
