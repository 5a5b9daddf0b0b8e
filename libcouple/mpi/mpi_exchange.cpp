#include "femdem/couple/mpi_exchange.hpp"

#include <stdexcept>

#include "femdem/couple/file_exchange.hpp"  // balanced_ranges
#include "femdem/couple/rev_material.hpp"   // append_state / read_state

namespace femdem::couple {

namespace {
void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}
}  // namespace

MpiExchange::MpiExchange(MPI_Comm comm) : comm_(comm) {
  check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
}

void MpiExchange::ensure_ranges(std::size_t n) const {
  if (ranges_.empty() || ranges_.back() != n) ranges_ = balanced_ranges(n, size_, {});
}

std::vector<std::size_t> MpiExchange::owned(std::size_t n) const {
  ensure_ranges(n);
  std::vector<std::size_t> mine;
  for (std::size_t q = ranges_[rank_]; q < ranges_[rank_ + 1]; ++q) mine.push_back(q);
  return mine;
}

void MpiExchange::share(std::span<const fem::Mat2> F_trial, bool, std::span<PointResult> results) {
  const std::size_t n = F_trial.size();
  ensure_ranges(n);
  std::vector<int> counts(size_), displacements(size_);
  for (int r = 0; r < size_; ++r) {
    counts[r] = static_cast<int>((ranges_[r + 1] - ranges_[r]) * kPointRecordSize);
    displacements[r] = static_cast<int>(ranges_[r] * kPointRecordSize);
  }
  std::vector<double> all(n * kPointRecordSize);
  for (std::size_t q = ranges_[rank_]; q < ranges_[rank_ + 1]; ++q)
    pack_point_result(results[q],
                      std::span<double>(all).subspan(q * kPointRecordSize, kPointRecordSize));
  check(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, all.data(), counts.data(),
                       displacements.data(), MPI_DOUBLE, comm_),
        "MPI_Allgatherv of the Gauss-point results");
  cost_.assign(n, 1.0);
  for (std::size_t q = 0; q < n; ++q) {
    const bool mine = q >= ranges_[rank_] && q < ranges_[rank_ + 1];
    if (!mine)
      results[q] = unpack_point_result(
          std::span<const double>(all).subspan(q * kPointRecordSize, kPointRecordSize));
    cost_[q] = static_cast<double>(results[q].dem_steps);
  }
}

void MpiExchange::committed(std::vector<dem::RevState>& converged) {
  const std::size_t n = converged.size();
  ensure_ranges(n);
  const std::vector<std::size_t> next = balanced_ranges(n, size_, cost_);
  auto owner = [&](const std::vector<std::size_t>& ranges, std::size_t q) {
    int r = 0;
    while (q >= ranges[r + 1]) ++r;
    return r;
  };
  // Every rank walks the points in the same order; each move involves its two ranks only, so the
  // blocking send/receive pairs cannot deadlock.
  last_migrations_ = 0;
  std::vector<double> buffer;
  for (std::size_t q = 0; q < n; ++q) {
    const int from = owner(ranges_, q), to = owner(next, q);
    if (from == to) continue;
    ++last_migrations_;
    const int tag = static_cast<int>(q % 30000);
    if (rank_ == from) {
      buffer.clear();
      append_state(converged[q], buffer);
      const unsigned long long size = buffer.size();
      check(MPI_Send(&size, 1, MPI_UNSIGNED_LONG_LONG, to, tag, comm_), "MPI_Send (size)");
      check(MPI_Send(buffer.data(), static_cast<int>(size), MPI_DOUBLE, to, tag, comm_),
            "MPI_Send (REV state)");
    } else if (rank_ == to) {
      unsigned long long size = 0;
      check(MPI_Recv(&size, 1, MPI_UNSIGNED_LONG_LONG, from, tag, comm_, MPI_STATUS_IGNORE),
            "MPI_Recv (size)");
      buffer.resize(size);
      check(MPI_Recv(buffer.data(), static_cast<int>(size), MPI_DOUBLE, from, tag, comm_,
                     MPI_STATUS_IGNORE),
            "MPI_Recv (REV state)");
      std::size_t offset = 0;
      converged[q] = read_state(buffer, offset);
      converged[q].track_energy = false;
    }
  }
  ranges_ = next;
}

void MpiExchange::gather_states(std::vector<dem::RevState>& converged) {
  const std::size_t n = converged.size();
  ensure_ranges(n);
  std::vector<double> buffer;
  for (int r = 0; r < size_; ++r)
    for (std::size_t q = ranges_[r]; q < ranges_[r + 1]; ++q) {
      buffer.clear();
      if (rank_ == r) append_state(converged[q], buffer);
      unsigned long long size = buffer.size();
      check(MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, r, comm_), "MPI_Bcast (size)");
      buffer.resize(size);
      check(MPI_Bcast(buffer.data(), static_cast<int>(size), MPI_DOUBLE, r, comm_),
            "MPI_Bcast (REV state)");
      if (rank_ != r) {
        std::size_t offset = 0;
        converged[q] = read_state(buffer, offset);
        converged[q].track_energy = false;
      }
    }
}

}  // namespace femdem::couple
