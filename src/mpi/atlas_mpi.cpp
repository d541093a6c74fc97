#include "ovm/certificates/atlas_mpi.hpp"

#include <mpi.h>

#include <string>

#include "ovm/io/mpi.hpp"

namespace ovm::atlas::mpi {

namespace {

constexpr int kTagTask = 1, kTagResult = 2, kTagStop = 3;

void send_string(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receive_string(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return s;
}

class Ranks : public Remote {
 public:
  int workers() const override { return ovm::mpi::size() - 1; }
  void send(int worker, const std::string& task) override {
    send_string(task, worker + 1, kTagTask);
  }
  std::optional<std::pair<int, std::string>> poll() override {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st);
    if (flag == 0) return std::nullopt;
    return std::make_pair(st.MPI_SOURCE - 1, receive_string(st));
  }
};

}  // namespace

void worker_loop() {
  for (;;) {
    MPI_Status st;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    const std::string msg = receive_string(st);
    if (st.MPI_TAG == kTagStop) return;
    send_string(evaluate_task(msg), 0, kTagResult);
  }
}

std::unique_ptr<Remote> remote() {
  return std::make_unique<Ranks>();
}

void finish() {
  if (ovm::mpi::rank() == 0) {
    for (int r = 1; r < ovm::mpi::size(); ++r) send_string("", r, kTagStop);
  }
  ovm::mpi::finalize();
}

}  // namespace ovm::atlas::mpi
