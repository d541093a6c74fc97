#include <mpi.h>

#include <limits>
#include <stdexcept>
#include <type_traits>

#include "ovm/io/mpi.hpp"
#include "ovm/simulation/path_share_mpi.hpp"

namespace ovm::sde::mpi {

namespace {

// Every rank runs the same executable, so a PathResult travels as its bytes.
static_assert(std::is_trivially_copyable_v<PathResult>);

class Ranks : public PathShare {
 public:
  Ranks() : rank_(ovm::mpi::rank()), size_(ovm::mpi::size()) {
    MPI_Type_contiguous(static_cast<int>(sizeof(PathResult)), MPI_BYTE, &type_);
    MPI_Type_commit(&type_);
  }
  ~Ranks() override { MPI_Type_free(&type_); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void all_gather(std::vector<PathResult>& results,
                  const std::vector<std::uint64_t>& first) override {
    std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(counts.size());
    for (std::size_t r = 0; r < counts.size(); ++r) {
      if (first[r + 1] > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        throw std::length_error("too many paths for one MPI collective");
      }
      counts[r] = static_cast<int>(first[r + 1] - first[r]);
      offsets[r] = static_cast<int>(first[r]);
    }
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, results.data(), counts.data(),
                   offsets.data(), type_, MPI_COMM_WORLD);
  }

 private:
  int rank_, size_;
  MPI_Datatype type_{};
};

}  // namespace

std::unique_ptr<PathShare> share() {
  return std::make_unique<Ranks>();
}

}  // namespace ovm::sde::mpi
