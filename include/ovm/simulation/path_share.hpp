// Sharing the paths of sde::simulate with other processes (check-stochastic --mpi, through
// src/mpi/stochastic_mpi.cpp where CMake finds MPI). Every process runs the same program; in
// each call of simulate, process r simulates the contiguous run of packets
// [packets r / n, packets (r + 1) / n) of the n processes, then one collective gathers every
// result into every process. Path i uses the stream keyed by (seed, i) alone, so the results,
// and everything computed from them, are bit for bit those of one process.
#pragma once

#include <cstdint>
#include <vector>

#include "ovm/simulation/sde.hpp"

namespace ovm::sde {

class PathShare {
 public:
  virtual ~PathShare() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Collective. On entry each process holds the results of its own paths
  // [first[rank], first[rank + 1]) (first has size() + 1 entries, first[size()] = the number of
  // paths); on return every process holds all of them.
  virtual void all_gather(std::vector<PathResult>& results,
                          const std::vector<std::uint64_t>& first) = 0;
};

// The share that simulate uses from now on (nullptr, the default: this process simulates every
// path). Set it before any simulation, from the main thread.
void set_path_share(PathShare* share);
PathShare* path_share();

}  // namespace ovm::sde
