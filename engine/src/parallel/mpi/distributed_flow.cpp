#include "parallel/mpi/distributed_flow.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <stdexcept>

#include <fmt/format.h>
#include <mpi.h>

#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/core/log.hpp"
#include "evtol/flow/integrators.hpp"
#include "evtol/flow/kernels.hpp"
#include "evtol/record/checkpoint.hpp"

namespace evtol::parallel {

using std::size_t;
namespace {
inline size_t uz(std::int64_t i) { return static_cast<size_t>(i); }
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw RuntimeError(fmt::format("MPI: {} failed (code {})", what, rc));
}
constexpr int kHaloTag = 18;

/// Adds the process CPU time of its scope (std::clock: the same clock as the step loop's in
/// summary.json) to `sum`: the time in MPI calls, where OpenMPI polls while it waits.
class MpiClock {
 public:
  explicit MpiClock(double& sum) : sum_(sum), t0_(std::clock()) {}
  ~MpiClock() { sum_ += static_cast<double>(std::clock() - t0_) / CLOCKS_PER_SEC; }
  MpiClock(const MpiClock&) = delete;
  MpiClock& operator=(const MpiClock&) = delete;

 private:
  double& sum_;
  std::clock_t t0_;
};
}  // namespace

int mpi_start() {
  int init = 0;
  MPI_Initialized(&init);
  if (!init) {
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    std::atexit([] {
      int fin = 0;
      MPI_Finalized(&fin);
      if (!fin) MPI_Finalize();
    });
  }
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

int mpi_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

ProcessMemory process_memory() {
  ProcessMemory m;
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    std::uint64_t kib = 0;
    if (key == "VmHWM:" && in >> kib) m.peak = kib * 1024;
    if (key == "VmRSS:" && in >> kib) m.current = kib * 1024;
  }
  return m;
}

int halo_layers(const flow::SchemeOptions& scheme) {
  // an owned cell reads its neighbours' limited slopes, which read their neighbours' states;
  // every Green-Gauss correction pass widens the stencil by one
  return 2 + (scheme.order >= 2 && scheme.gradient == flow::Gradient::green_gauss
                  ? std::max(0, scheme.gg_corrections)
                  : 0);
}

Partition partition_for_ranks(const mesh::TetMesh& global, const std::filesystem::path& cache_file,
                              int layers) {
  const int n = mpi_start();
  Partition p;
  PartitionOptions o;
  o.parts = n;
  o.sliding_layers = layers;
  on_rank0_or_throw(world(), [&] {
    // the groups once for the cache key, the graph and the check
    const std::vector<SlidingGroup> groups = sliding_groups(global, layers);
    o.sliding_groups = &groups;
    if (!groups.empty()) {  // what bounds the rank count of a run with turning rotors
      const auto [lo, hi] = std::minmax_element(
          groups.begin(), groups.end(),
          [](const SlidingGroup& a, const SlidingGroup& b) { return a.cells.size() < b.cells.size(); });
      log::get("flow")->info(
          "{} sliding groups of {}-{} cells ({} layers); a rank's share {} cells; they allow at "
          "most {} ranks",
          groups.size(), lo->cells.size(), hi->cells.size(), layers, global.n_cells() / n,
          static_cast<std::size_t>(global.n_cells()) / hi->cells.size());
    }
    p = cache_file.empty() ? partition_mesh(global, o) : cached_partition(global, o, cache_file);
    require_sliding_whole(global, p, layers, &groups);
  });
  p.parts = n;
  p.cell_part.resize(uz(global.n_cells()));
  check(MPI_Bcast(p.cell_part.data(), global.n_cells(), MPI_INT32_T, 0, MPI_COMM_WORLD),
        "MPI_Bcast (partition)");
  return p;
}

/// The halo cells' values from their owners: primitives before the gradients (FaceExchange
/// seam), conserved states after a step.
class DistributedFlow::Halo : public flow::FaceExchange {
 public:
  /// `colour`: the whole grid's colour of every local cell (n_colours colours), for the
  /// exchanges of one colour's cells (LU-SGS sweeps).
  Halo(const SubGrid& s, double& mpi_cpu_s, const std::vector<std::int32_t>& colour, int n_colours)
      : s_(s), mpi_cpu_s_(mpi_cpu_s) {
    for (const auto& p : s.peers) {
      send_.emplace_back(flow::StateLayout::size(static_cast<std::int64_t>(p.send_local.size())));
      recv_.emplace_back(flow::StateLayout::size(static_cast<std::int64_t>(p.recv_local.size())));
      // both sides list the same global cells in the same (global) order, and the colouring is
      // the whole grid's: each colour's positions agree between sender and receiver
      auto by_colour = [&](const std::vector<std::int32_t>& cells) {
        std::vector<std::vector<std::int32_t>> at(uz(n_colours));
        for (size_t j = 0; j < cells.size(); ++j)
          at[uz(colour[uz(cells[j])])].push_back(static_cast<std::int32_t>(j));
        return at;
      };
      send_at_.push_back(by_colour(p.send_local));
      recv_at_.push_back(by_colour(p.recv_local));
    }
  }
  /// The piece's own exchange (sliding interfaces), called after the halo's work; may be null.
  flow::FaceExchange* local = nullptr;

  // the halo primitives before the local ghost states: the halo cells' boundary faces then get
  // their ghost states from the solver's own kernels (their FMA-or-not bits, docs/mpi.md)
  void primitives(flow::ResidualFields& f) override {
    exchange(f.w);
    if (local) local->primitives(f);
  }
  /// The `mpi_halo` faces (outer faces of the last halo layer): no ghost state is read from them
  /// by any owned cell's residual (the halo is deep enough), so none is written.
  void ghost_states(flow::ResidualFields& f) override {
    if (local) local->ghost_states(f);
  }
  void interface_fluxes(flow::ResidualFields& f) override {
    if (local) local->interface_fluxes(f);
  }
  void begin_step(double t0_s, double dt_hint_s) override {
    if (local) local->begin_step(t0_s, dt_hint_s);
  }
  /// Replaces the halo cells' 5 values per cell of `field` with the owners': of every halo
  /// cell, or (colour >= 0) of that colour's only (the cells a sweep's colour changed).
  void exchange(double* field, int colour = -1) {
    const size_t np = s_.peers.size();
    std::vector<MPI_Request> req(2 * np);
    // the k-th value sent to / received from peer i: of its k-th listed cell, or of the cell at
    // the k-th position of the colour's
    auto count = [&](const std::vector<std::int32_t>& cells,
                     const std::vector<std::vector<std::int32_t>>& at) {
      return colour < 0 ? cells.size() : at[uz(colour)].size();
    };
    auto cell = [&](const std::vector<std::int32_t>& cells,
                    const std::vector<std::vector<std::int32_t>>& at,
                    size_t k) { return colour < 0 ? cells[k] : cells[uz(at[uz(colour)][k])]; };
    for (size_t i = 0; i < np; ++i) {
      const auto& p = s_.peers[i];
      const size_t n = count(p.recv_local, recv_at_[i]);
      MpiClock clock(mpi_cpu_s_);
      check(MPI_Irecv(recv_[i].data(), static_cast<int>(flow::kNv * n), MPI_DOUBLE, p.rank,
                      kHaloTag, MPI_COMM_WORLD, &req[i]),
            "MPI_Irecv (halo)");
    }
    for (size_t i = 0; i < np; ++i) {
      const auto& p = s_.peers[i];
      const size_t n = count(p.send_local, send_at_[i]);
      for (size_t k = 0; k < n; ++k)
        for (int v = 0; v < flow::kNv; ++v)
          send_[i][flow::kNv * k + uz(v)] =
              field[flow::StateLayout::at(cell(p.send_local, send_at_[i], k), v)];
      MpiClock clock(mpi_cpu_s_);
      check(MPI_Isend(send_[i].data(), static_cast<int>(flow::kNv * n), MPI_DOUBLE, p.rank,
                      kHaloTag, MPI_COMM_WORLD, &req[np + i]),
            "MPI_Isend (halo)");
    }
    {
      MpiClock clock(mpi_cpu_s_);
      check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE),
            "MPI_Waitall (halo)");
    }
    for (size_t i = 0; i < np; ++i) {
      const auto& p = s_.peers[i];
      const size_t n = count(p.recv_local, recv_at_[i]);
      for (size_t k = 0; k < n; ++k)
        for (int v = 0; v < flow::kNv; ++v)
          field[flow::StateLayout::at(cell(p.recv_local, recv_at_[i], k), v)] =
              recv_[i][flow::kNv * k + uz(v)];
    }
  }

 private:
  const SubGrid& s_;
  double& mpi_cpu_s_;
  std::vector<std::vector<double>> send_, recv_;  ///< kNv values a cell, cell after cell
  /// per peer and colour: the positions in send_local / recv_local of that colour's cells
  std::vector<std::vector<std::vector<std::int32_t>>> send_at_, recv_at_;
};

/// Owned-cell reductions completed across ranks: sums gathered on rank 0, added there in global
/// cell order (the serial loop's order), then broadcast. Rank 0 holds, besides its piece, the
/// rank-order place of every global cell (4 bytes a cell) and a buffer for the gathered values
/// of the widest sum so far (8 bytes a cell and component).
class DistributedFlow::Reduction : public flow::CellReduction {
 public:
  explicit Reduction(const DistributedFlow& d) : d_(d) {
    owned_.resize(d.sub_.layer.size());
    for (size_t l = 0; l < owned_.size(); ++l) owned_[l] = d.sub_.layer[l] == 0;
    n_global_ = d.displs_.back() + d.counts_.back();
  }
  [[nodiscard]] const std::uint8_t* owned() const override { return owned_.data(); }
  [[nodiscard]] const std::int32_t* global_cell() const override {
    return d_.sub_.local_to_global.data();
  }
  [[nodiscard]] double global_min(double local_min) const override {
    double g = local_min;
    MpiClock clock(d_.mpi_cpu_s_);
    check(MPI_Allreduce(&local_min, &g, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD),
          "MPI_Allreduce (min)");
    return g;
  }
  void refresh_halo(double* field, int colour) const override { d_.halo_->exchange(field, colour); }
  [[nodiscard]] const std::int32_t* grid_colouring(int& n_colours) const override {
    n_colours = d_.n_colours_;
    return d_.colour_.data();
  }
  [[nodiscard]] std::uint64_t global_sum(std::uint64_t local) const override {
    std::uint64_t g = 0;
    MpiClock clock(d_.mpi_cpu_s_);
    check(MPI_Allreduce(&local, &g, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD),
          "MPI_Allreduce (sum)");
    return g;
  }
  // The buffers persist from one sum to the next and nothing is zeroed (Gatherv fills `all_`
  // whole): allocating and zeroing two arrays of 8 bytes a cell and component per sum made rank 0
  // the slow rank of a 2-rank run (perf: 0.13 s of its 0.37 s a step in memset and the kernel's
  // page faults on the Octorotor medium grid, docs/mpi.md).
  long global_ordered_sums(const double* v, int ncomp, double* out) const override {
    const auto k = uz(ncomp);
    std::vector<double>& mine = mine_;
    mine.resize(k * d_.owned_local_.size());
    for (size_t i = 0; i < d_.owned_local_.size(); ++i)
      for (size_t j = 0; j < k; ++j) mine[k * i + j] = v[k * uz(d_.owned_local_[i]) + j];
    std::vector<int> ck(d_.counts_.size()), dk(d_.displs_.size());
    for (size_t r = 0; r < ck.size(); ++r) {
      ck[r] = ncomp * d_.counts_[r];
      dk[r] = ncomp * d_.displs_[r];
    }
    const bool root = d_.rank_ == 0;
    std::vector<double>& all = all_;
    all.resize(root ? k * uz(n_global_) : 0);
    {
      MpiClock clock(d_.mpi_cpu_s_);
      check(MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(),
                        ck.data(), dk.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD),
            "MPI_Gatherv (sum)");
    }
    std::fill(out, out + ncomp, 0.0);
    if (root) {
      // the serial loop: global cell c's values sit at its place in rank order
      const std::int32_t* at = d_.gathered_at_.data();
      for (size_t c = 0; c < uz(n_global_); ++c)
        for (size_t j = 0; j < k; ++j) out[j] += all[k * uz(at[c]) + j];
    }
    MpiClock clock(d_.mpi_cpu_s_);
    check(MPI_Bcast(out, ncomp, MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast (sum)");
    return n_global_;
  }

 private:
  const DistributedFlow& d_;
  long n_global_ = 0;
  std::vector<std::uint8_t> owned_;
  mutable std::vector<double> mine_, all_;  ///< this rank's values; rank 0: every rank's
};

DistributedFlow::DistributedFlow(const mesh::TetMesh& global, const Partition& partition,
                                 const flow::SchemeOptions& scheme,
                                 const std::vector<flow::BoundaryCondition>& global_bcs) {
  mpi_start();
  ranks_ = world();
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (!ranks_) throw std::logic_error("DistributedFlow: one rank");
  if (partition.parts != size_)
    throw std::invalid_argument(fmt::format(
        "DistributedFlow: a partition into {} parts for {} ranks", partition.parts, size_));
  sub_ = make_subgrid(global, partition, rank_, halo_layers(scheme));
  {  // the whole grid's colouring of the local cells, for colour-ordered sweeps (LU-SGS)
    const std::vector<std::int32_t> all = flow::greedy_colouring(global);
    for (const std::int32_t c : all) n_colours_ = std::max(n_colours_, c + 1);
    colour_.resize(sub_.local_to_global.size());
    for (size_t l = 0; l < colour_.size(); ++l) colour_[l] = all[uz(sub_.local_to_global[l])];
  }
  local_mesh_ =
      mesh::build_tet_mesh(sub_.raw, fmt::format("{} (rank {} of {})", global.source, rank_, size_),
                           subgrid_build_options());
  sub_.raw = {};  // the piece's mesh holds it now
  for (const auto& name : local_mesh_.boundary_names) {
    if (name == kHaloBoundary) {
      flow::BoundaryCondition b;
      b.type = flow::BcType::exchange;
      bcs_.push_back(b);
      continue;
    }
    const int g = global.boundary_index(name);
    if (g < 0)
      throw std::logic_error("DistributedFlow: boundary '" + name + "' is not in the grid");
    bcs_.push_back(global_bcs[uz(g)]);
  }
  ghost_.resize(uz(local_mesh_.n_cells()));
  for (std::int32_t l = 0; l < local_mesh_.n_cells(); ++l) {
    ghost_[uz(l)] = sub_.layer[uz(l)] > 0;
    if (sub_.layer[uz(l)] == 0) owned_local_.push_back(l);
  }
  counts_.assign(uz(size_), 0);
  int mine = static_cast<int>(owned_local_.size());
  check(MPI_Allgather(&mine, 1, MPI_INT, counts_.data(), 1, MPI_INT, MPI_COMM_WORLD),
        "MPI_Allgather");
  displs_.assign(uz(size_), 0);
  for (size_t r = 1; r < displs_.size(); ++r) displs_[r] = displs_[r - 1] + counts_[r - 1];
  if (displs_.back() + counts_.back() != global.n_cells())
    throw std::logic_error("DistributedFlow: the owned cells do not cover the grid");
  std::vector<std::int32_t> gmine(owned_local_.size());
  for (size_t i = 0; i < gmine.size(); ++i) gmine[i] = sub_.local_to_global[uz(owned_local_[i])];
  std::vector<std::int32_t> gathered(rank_ == 0 ? uz(global.n_cells()) : 0);
  check(MPI_Gatherv(gmine.data(), mine, MPI_INT32_T, gathered.data(), counts_.data(),
                    displs_.data(), MPI_INT32_T, 0, MPI_COMM_WORLD),
        "MPI_Gatherv (cells)");
  if (rank_ == 0) {  // the inverse: where each global cell sits in rank order
    gathered_at_.resize(gathered.size());
    for (size_t i = 0; i < gathered.size(); ++i)
      gathered_at_[uz(gathered[i])] = static_cast<std::int32_t>(i);
  }
  halo_ = std::make_unique<Halo>(sub_, mpi_cpu_s_, colour_, n_colours_);
  reduction_ = std::make_unique<Reduction>(*this);
}

DistributedFlow::~DistributedFlow() = default;

void DistributedFlow::attach(flow::EulerSolver& s, flow::FaceExchange* local) {
  if (&s.mesh() != &local_mesh_)
    throw std::logic_error("DistributedFlow::attach: the solver is not on this rank's piece");
  halo_->local = local;
  s.set_exchange(halo_.get());
  s.set_reduction(reduction_.get());
}

void DistributedFlow::refresh_halo(flow::EulerSolver& s) { halo_->exchange(s.q().data()); }

flow::StepInfo DistributedFlow::step(flow::EulerSolver& s, const flow::TimeOptions& opt) {
  flow::StepInfo info;
  try {
    info = s.step(opt);
  } catch (const PhysicsError& e) {
    // the other ranks wait in the next exchange or sum: stop them all
    abort_other_ranks(fmt::format("physics error: {}", e.what()), 3);
  } catch (const std::exception& e) {
    abort_other_ranks(e.what(), 1);
  }
  refresh_halo(s);
  return info;
}

std::string DistributedFlow::write_fields(const std::filesystem::path& dir, const std::string& stem,
                                          const std::vector<mesh::CellField>& fields,
                                          const std::vector<double>* points) const {
  const std::string piece = fmt::format("{}/piece_{:04d}.vtu", stem, rank_);
  on_rank0_or_throw(ranks_, [&] { std::filesystem::create_directories(dir / stem); });
  // every piece is on disk (or every rank stops with the first failure) before the .pvtu names them
  on_every_rank_or_throw(
      ranks_, [&] { mesh::write_vtu(dir / piece, local_mesh_, fields, points, &ghost_); });
  std::vector<std::string> pieces;
  for (int r = 0; r < size_; ++r) pieces.push_back(fmt::format("{}/piece_{:04d}.vtu", stem, r));
  on_rank0_or_throw(ranks_,
                    [&] { mesh::write_pvtu(dir / (stem + ".pvtu"), pieces, fields, true); });
  return stem + ".pvtu";
}

std::vector<std::uint64_t> DistributedFlow::gather(std::uint64_t mine) const {
  std::vector<std::uint64_t> all(rank_ == 0 ? uz(size_) : 0);
  check(MPI_Gather(&mine, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD),
        "MPI_Gather");
  return all;
}

std::vector<std::uint8_t> DistributedFlow::state_blob(const flow::EulerSolver& s) const {
  std::vector<std::uint8_t> out;
  record::StateWriter w(out);
  w.text("flow_case_piece");
  w.i64(rank_);
  w.i64(size_);
  std::vector<std::uint8_t> ids(sizeof(std::int32_t) * owned_local_.size());
  std::vector<double> q(flow::StateLayout::size(static_cast<std::int64_t>(owned_local_.size())));
  for (size_t i = 0; i < owned_local_.size(); ++i) {
    const std::int32_t g = sub_.local_to_global[uz(owned_local_[i])];
    std::memcpy(ids.data() + sizeof g * i, &g, sizeof g);
    for (int v = 0; v < flow::kNv; ++v)
      q[flow::StateLayout::at(static_cast<std::int64_t>(i), v)] =
          s.q()[flow::StateLayout::at(owned_local_[i], v)];
  }
  w.bytes(ids);
  w.f64s(q);
  return out;
}

void DistributedFlow::restore_blob(const std::vector<std::uint8_t>& blob, const std::string& what,
                                   flow::EulerSolver& s) {
  on_every_rank_or_throw(ranks_, [&] {
    record::StateReader r(blob, what);
    if (r.text("kind") != "flow_case_piece")
      throw RuntimeError(fmt::format("flow --resume: {} holds no flow state piece", what));
    const std::int64_t rank = r.i64("rank"), ranks = r.i64("ranks");
    if (rank != rank_ || ranks != size_)
      throw RuntimeError(fmt::format(
          "flow --resume: {} is rank {} of {}, read by rank {} of {}", what, rank, ranks, rank_,
          size_));
    const std::vector<std::uint8_t> ids = r.bytes("cells");
    bool same = ids.size() == sizeof(std::int32_t) * owned_local_.size();
    for (size_t i = 0; same && i < owned_local_.size(); ++i) {
      std::int32_t g = 0;
      std::memcpy(&g, ids.data() + sizeof g * i, sizeof g);
      same = g == sub_.local_to_global[uz(owned_local_[i])];
    }
    if (!same)
      throw RuntimeError(fmt::format(
          "flow --resume: {} holds other cells than rank {} owns now (another decomposition: "
          "was '<grid>.metis{}' changed?)",
          what, rank_, size_));
    std::vector<double> q(flow::StateLayout::size(static_cast<std::int64_t>(owned_local_.size())));
    r.f64s("q", q);
    r.finish();
    for (size_t i = 0; i < owned_local_.size(); ++i)
      for (int v = 0; v < flow::kNv; ++v)
        s.q()[flow::StateLayout::at(owned_local_[i], v)] =
            q[flow::StateLayout::at(static_cast<std::int64_t>(i), v)];
  });  // the first failing rank's message on every rank
  refresh_halo(s);
}

std::vector<double> DistributedFlow::gather_rows(std::span<const std::int32_t> keys,
                                                 std::span<const double> values, int ncomp,
                                                 std::int64_t n_keys) const {
  if (values.size() != keys.size() * uz(ncomp))
    throw std::invalid_argument("gather_rows: values are not ncomp per key");
  MpiClock clock(mpi_cpu_s_);
  int n = static_cast<int>(keys.size());
  std::vector<int> counts(uz(size_)), displs(uz(size_));
  check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD),
        "MPI_Gather (row counts)");
  std::vector<int> vcounts(uz(size_)), vdispls(uz(size_));
  int total = 0;
  for (size_t r = 0; r < counts.size(); ++r) {
    displs[r] = total;
    vcounts[r] = ncomp * counts[r];
    vdispls[r] = ncomp * total;
    total += counts[r];
  }
  const bool root = rank_ == 0;
  std::vector<std::int32_t> all_keys(root ? uz(total) : 0);
  std::vector<double> all_values(root ? uz(total) * uz(ncomp) : 0);
  check(MPI_Gatherv(keys.data(), n, MPI_INT32_T, all_keys.data(), counts.data(), displs.data(),
                    MPI_INT32_T, 0, MPI_COMM_WORLD),
        "MPI_Gatherv (row keys)");
  check(MPI_Gatherv(values.data(), n * ncomp, MPI_DOUBLE, all_values.data(), vcounts.data(),
                    vdispls.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD),
        "MPI_Gatherv (rows)");
  std::vector<double> out;
  if (!root) return out;
  out.assign(uz(n_keys) * uz(ncomp), 0.0);
  for (size_t i = 0; i < all_keys.size(); ++i) {
    if (all_keys[i] < 0 || all_keys[i] >= n_keys)
      throw std::logic_error("gather_rows: a key out of range");
    std::copy_n(&all_values[i * uz(ncomp)], ncomp, &out[uz(all_keys[i]) * uz(ncomp)]);
  }
  return out;
}

}  // namespace evtol::parallel
