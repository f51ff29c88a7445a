#include "evtol/flow/case.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "evtol/config/vehicle.hpp"
#include "evtol/config/yaml_reader.hpp"
#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/core/log.hpp"
#include "evtol/flow/exact.hpp"
#include "evtol/flow/solver.hpp"
#ifdef EVTOL_HAVE_MPI
#include "parallel/mpi/distributed_flow.hpp"
#endif
#include "evtol/mcd/moving_domain.hpp"
#include "evtol/mcd/sliding_exchange.hpp"
#include "evtol/mesh/msh_io.hpp"
#include "evtol/mesh/vtu_writer.hpp"
#include "evtol/parallel/ranks.hpp"
#include "evtol/record/checkpoint.hpp"

namespace evtol::flow {

std::optional<Limiter> limiter_from_name(std::string_view name) {
  if (name == "none") return Limiter::none;
  if (name == "barth_jespersen") return Limiter::barth_jespersen;
  if (name == "venkatakrishnan") return Limiter::venkatakrishnan;
  if (name == "van_leer") return Limiter::van_leer;
  return std::nullopt;
}

/// The `scheme:` mapping (order, limiter, gradient, entropy fix, low-Mach fix) into o; the
/// flow case's and the coupled cfd model's (aero.params.scheme) one reader.
void read_scheme_options(config::MapReader& r, SchemeOptions& o) {
  using config::Range;
  r.optional("order", o.order, Range::closed(1, 2));
  std::string lim = "venkatakrishnan";
  r.optional_enum("limiter", lim, {"none", "barth_jespersen", "venkatakrishnan", "van_leer"});
  o.limiter = *limiter_from_name(lim);
  r.optional("venkat_k", o.venkat_k, Range::non_negative());
  r.optional("venkat_length", o.venkat_length, Range::non_negative());
  r.optional("venkat_range", o.venkat_range, Range::non_negative());
  std::string grad = "least_squares";
  r.optional_enum("gradient", grad, {"least_squares", "green_gauss"});
  o.gradient = grad == "green_gauss" ? Gradient::green_gauss : Gradient::least_squares;
  r.optional("gg_corrections", o.gg_corrections, Range::closed(0, 8));
  {
    std::string lm = o.low_mach == LowMachFix::rieper     ? "rieper"
                     : o.low_mach == LowMachFix::thornber ? "thornber"
                                                          : "none";
    r.optional_enum("low_mach", lm, {"none", "rieper", "thornber"});
    o.low_mach = lm == "rieper"     ? LowMachFix::rieper
                 : lm == "thornber" ? LowMachFix::thornber
                                    : LowMachFix::none;
  }
  if (auto e = r.optional_map("entropy_fix")) {
    e->optional("epsilon", o.entropy_fix.epsilon, Range::non_negative());
    const EntropyFixScaling d = o.entropy_fix.scaling;  // the default unless given
    std::string sc = d == EntropyFixScaling::none              ? "none"
                     : d == EntropyFixScaling::constant        ? "constant"
                     : d == EntropyFixScaling::sound_speed     ? "sound_speed"
                     : d == EntropyFixScaling::wave_speed_jump ? "wave_speed_jump"
                                                               : "spectral_radius";
    e->optional_enum("scaling", sc,
                     {"none", "constant", "sound_speed", "spectral_radius", "wave_speed_jump"});
    o.entropy_fix.scaling = sc == "none"              ? EntropyFixScaling::none
                            : sc == "constant"        ? EntropyFixScaling::constant
                            : sc == "sound_speed"     ? EntropyFixScaling::sound_speed
                            : sc == "wave_speed_jump" ? EntropyFixScaling::wave_speed_jump
                                                      : EntropyFixScaling::spectral_radius;
    e->optional("acoustic_only", o.entropy_fix.acoustic_only);
    e->finish();
  }
  r.finish();
}

namespace {

namespace fs = std::filesystem;
using config::MapReader;
using config::Range;

struct State {
  double rho = 1.0, vel[3] = {0, 0, 0}, p = 1.0 / 1.4;
};

void read_state(MapReader r, State& s) {
  r.required("rho", s.rho, Range::positive());
  Eigen::Vector3d v(s.vel[0], s.vel[1], s.vel[2]);
  r.optional("velocity", v);
  for (int k = 0; k < 3; ++k) s.vel[k] = v[k];
  r.required("p", s.p, Range::positive());
  r.finish();
}

struct Initial {
  std::string type = "uniform";
  State uniform, left, right;
  double x0 = 0.5;
  int axis = 0;
  IsentropicVortex vortex;
};

struct Case {
  // mesh
  fs::path mesh_file;
  mesh::BoxSpec box;
  bool use_box = false;
  SchemeOptions scheme;
  TimeOptions time;
  double t_end = 0;
  int max_steps = 1000000;
  Initial init;
  std::map<std::string, BoundaryCondition> bcs;
  std::map<std::string, SourceLocation> bc_where;
  SourceLocation boundaries_where;
  int fields_every = 0, history_every = 1;
  double steady_drop = 0;  ///< local-time-step runs stop when the density residual fell by this
  std::shared_ptr<const mcd::PrescribedMotion> motion;  ///< null: the grid stays where it is
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();       ///< reference-frame point it turns about
  fs::path rotors_vehicle;  ///< `rotors:` spin every rotor of this vehicle (sliding interfaces)
  double rotor_speed_scale = 1.0;  ///< times each rotor's omega_hover_rad_s
  SourceLocation rotors_where;
};

Case read_case(const config::YamlDocument& doc, DiagnosticList& diags) {
  Case c;
  MapReader root = doc.root_map(diags);
  {
    MapReader m = root.map("mesh");
    if (m.has("file") && m.has("box")) m.error("", "give either 'file' or 'box', not both");
    if (m.has("file")) {
      m.required_path("file", c.mesh_file, true);
    } else if (auto b = m.optional_map("box")) {
      c.use_box = true;
      Eigen::Vector3d lo(0, 0, 0), hi(1, 1, 1);
      b->optional("lo", lo);
      b->optional("hi", hi);
      std::vector<double> n = {4, 4, 4};
      b->required("n", n, Range::at_least(1));
      if (n.size() != 3) b->error("n", "needs three cell counts [nx, ny, nz]");
      bool whole = n.size() == 3;
      double hexes = 1.0;
      for (const double nk : n) {
        if (nk != std::floor(nk) || nk > 1e6) {
          b->error("n", fmt::format("needs whole cell counts up to 1e6 per axis, got {}", nk));
          whole = false;
        }
        hexes *= nk;
      }
      if (whole && 6.0 * hexes > 2147483647.0) {  // 6 tetrahedra per box cell, 32-bit indices
        b->error("n", fmt::format("a box of {} x {} x {} cells makes {:.3g} tetrahedra, more than "
                                  "a grid holds (2^31 - 1)",
                                  n[0], n[1], n[2], 6.0 * hexes));
        whole = false;
      }
      for (int k = 0; k < 3; ++k) {
        c.box.lo[k] = lo[k];
        c.box.hi[k] = hi[k];
        c.box.n[k] = whole ? static_cast<int>(n[static_cast<std::size_t>(k)]) : 1;
        if (hi[k] <= lo[k]) b->error("hi", "must be above lo on every axis");
      }
      b->optional("perturb", c.box.perturb, Range::closed(0.0, 0.2));
      int seed = 1;
      b->optional("seed", seed, Range::at_least(0));
      c.box.seed = static_cast<unsigned>(seed);
      b->finish();
    } else {
      m.error("", "needs 'file' (a Gmsh .msh) or 'box'");
    }
    m.finish();
  }
  root.optional("gamma", c.scheme.gamma, Range{1.0, 3.0, true, false});
  if (auto s = root.optional_map("scheme")) read_scheme_options(*s, c.scheme);
  {
    MapReader t = root.map("time");
    std::string integ = "ssp_rk3";
    t.optional_enum("integrator", integ, {"explicit_euler", "ssp_rk3", "crank_nicolson_rrk"});
    c.time.integrator = integ == "explicit_euler" ? Integrator::explicit_euler
                        : integ == "ssp_rk3"      ? Integrator::ssp_rk3
                                                  : Integrator::crank_nicolson_rrk;
    t.optional("cfl", c.time.cfl, Range::positive());
    t.optional("dt", c.time.dt, Range::non_negative());
    t.optional("local_time_step", c.time.local_time_step);
    t.optional("local_dt_max_ratio", c.time.local_dt_max_ratio, Range::non_negative());
    const bool has_end = t.optional("t_end", c.t_end, Range::positive());
    const bool has_steps = t.optional("max_steps", c.max_steps, Range::at_least(1));
    if (!has_end && !has_steps) t.error("", "needs 't_end' or 'max_steps'");
    t.optional("steady_residual_drop", c.steady_drop, Range::closed(0.0, 1.0));
    if (c.time.local_time_step && c.time.integrator == Integrator::crank_nicolson_rrk)
      t.error("local_time_step", "is for the explicit integrators; Crank-Nicolson uses local pseudo-time steps itself");
    if (auto in = t.optional_map("inner")) {
      std::string solver = "rrk";
      in->optional_enum("solver", solver, {"rrk", "lu_sgs"});
      c.time.inner_solver = solver == "lu_sgs" ? InnerSolver::lu_sgs : InnerSolver::rrk;
      in->optional("max_iterations", c.time.inner_max, Range::at_least(1));
      in->optional("residual_drop", c.time.inner_drop, Range::closed(0.0, 1.0));
      // the pseudo-time CFL of the chosen solver (LU-SGS: none given = no pseudo-time term)
      in->optional("cfl",
                   c.time.inner_solver == InnerSolver::lu_sgs ? c.time.lusgs_cfl : c.time.inner_cfl,
                   Range::positive());
      if (in->optional("freeze_switches_at", c.time.freeze_switches_at, Range::closed(-1, 1000)) &&
          c.time.inner_solver != InnerSolver::lu_sgs)
        in->error("freeze_switches_at", "applies only with solver: lu_sgs");
      if (in->optional("freeze_limiter", c.time.freeze_limiter) && c.time.freeze_switches_at < 0)
        in->error("freeze_limiter", "needs freeze_switches_at >= 0 (the iterate to freeze at)");
      if (in->optional("krylov", c.time.krylov_dim, Range::closed(0, 200)) &&
          c.time.inner_solver != InnerSolver::lu_sgs)
        in->error("krylov", "applies only with solver: lu_sgs");
      in->optional("krylov_tol", c.time.krylov_tol, Range::closed(1e-6, 0.9));
      std::string pc = "rusanov";
      if (in->optional_enum("krylov_preconditioner", pc, {"rusanov", "roe"}) &&
          c.time.krylov_dim <= 0)
        in->error("krylov_preconditioner", "applies only with krylov > 0");
      c.time.krylov_preconditioner =
          pc == "roe" ? KrylovPreconditioner::roe : KrylovPreconditioner::rusanov;
      in->finish();
    }
    t.finish();
  }
  {
    MapReader i = root.map("initial");
    i.required_enum("type", c.init.type, {"uniform", "sod", "riemann", "vortex"});
    if (c.init.type == "uniform") {
      read_state(i.map("state"), c.init.uniform);
    } else if (c.init.type == "riemann") {
      read_state(i.map("left"), c.init.left);
      read_state(i.map("right"), c.init.right);
    } else if (c.init.type == "sod") {
      c.init.left = State{1.0, {0, 0, 0}, 1.0};  // Sod 1978
      c.init.right = State{0.125, {0, 0, 0}, 0.1};
    } else {
      i.optional("beta", c.init.vortex.beta, Range::non_negative());
      std::vector<double> ctr = {5, 5}, u0 = {1, 1};
      i.optional("center", ctr);
      i.optional("velocity", u0);
      if (ctr.size() != 2) i.error("center", "needs [x, y]");
      if (u0.size() != 2) i.error("velocity", "needs [u, v]");
      if (ctr.size() == 2 && u0.size() == 2) {
        c.init.vortex.xc = ctr[0];
        c.init.vortex.yc = ctr[1];
        c.init.vortex.u0 = u0[0];
        c.init.vortex.v0 = u0[1];
      }
    }
    if (c.init.type == "sod" || c.init.type == "riemann") {
      i.optional("x0", c.init.x0);
      std::string ax = "x";
      i.optional_enum("axis", ax, {"x", "y", "z"});
      c.init.axis = ax == "x" ? 0 : ax == "y" ? 1 : 2;
    }
    c.init.vortex.gamma = c.scheme.gamma;
    i.finish();
  }
  {
    MapReader b = root.map("boundaries");
    c.boundaries_where = b.where();
    for (const std::string& tag : b.keys()) {
      MapReader e = b.map(tag);
      BoundaryCondition bc;
      std::string type;
      e.required_enum("type", type, {"slip_wall", "symmetry", "farfield", "supersonic_inflow", "supersonic_outflow",
                                     "subsonic_inflow", "subsonic_outflow", "pressure_farfield", "sliding"});
      const std::map<std::string, BcType> types = {
          {"slip_wall", BcType::slip_wall},           {"symmetry", BcType::symmetry},
          {"farfield", BcType::farfield},             {"supersonic_inflow", BcType::supersonic_inflow},
          {"supersonic_outflow", BcType::supersonic_outflow}, {"subsonic_inflow", BcType::subsonic_inflow},
          {"subsonic_outflow", BcType::subsonic_outflow}, {"pressure_farfield", BcType::pressure_farfield},
          {"sliding", BcType::exchange}};
      if (types.count(type)) bc.type = types.at(type);
      const bool needs_state = bc.type == BcType::farfield || bc.type == BcType::pressure_farfield || bc.type == BcType::supersonic_inflow || bc.type == BcType::subsonic_inflow;
      if (needs_state) {
        State s;
        read_state(e.map("state"), s);
        bc.rho = s.rho;
        for (int k = 0; k < 3; ++k) bc.vel[k] = s.vel[k];
        bc.p = s.p;
      } else if (bc.type == BcType::subsonic_outflow) {
        e.required("p", bc.p, Range::positive());
      }
      e.finish();
      c.bcs[tag] = bc;
      c.bc_where[tag] = e.where();
    }
    b.finish();
  }
  if (auto mo = root.optional_map("motion")) {
    // the Moving Computational Domain: the whole grid moves rigidly (docs/mcd.md)
    mo->optional("pivot", c.pivot);
    c.motion = mcd::read_motion(*mo);
    if (c.motion && c.time.local_time_step)
      mo->error("", "a moving domain needs time-accurate steps (time.local_time_step is set)");
    mo->finish();
  }
  if (auto r = root.optional_map("rotors")) {
    // every rotor of the vehicle turns in its sub-domain (docs/sliding-mesh.md)
    c.rotors_where = r->where();
    r->required_path("vehicle", c.rotors_vehicle, true);
    r->optional("speed_scale", c.rotor_speed_scale, Range::non_negative());
    r->finish();
  }
  if (auto o = root.optional_map("output")) {
    o->optional("fields_every_steps", c.fields_every, Range::at_least(0));
    o->optional("history_every_steps", c.history_every, Range::at_least(1));
    o->finish();
  }
  root.finish();
  return c;
}


/// One condition per boundary tag of the grid, in the grid's order; a tag without a condition and
/// a condition without a tag go to `diags`.
std::vector<BoundaryCondition> match_boundaries(const Case& c, const mesh::TetMesh& m,
                                                DiagnosticList& diags) {
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  std::string known;
  for (const auto& n : m.boundary_names) known += (known.empty() ? "" : ", ") + n;
  for (std::size_t i = 0; i < m.boundary_names.size(); ++i) {
    const auto it = c.bcs.find(m.boundary_names[i]);
    if (it == c.bcs.end())
      diags.add(c.boundaries_where, "boundaries", fmt::format("no condition for boundary '{}' of the mesh (tags: {})", m.boundary_names[i], known));
    else
      bcs[i] = it->second;
  }
  for (const auto& [tag, bc] : c.bcs)
    if (m.boundary_index(tag) < 0)
      diags.add(c.bc_where.at(tag), "boundaries." + tag,
                fmt::format("the mesh has no boundary '{}' (tags: {})", tag, known));
  return bcs;
}

/// The case file with its overrides applied; syntax errors throw ConfigError.
config::YamlDocument load_case_document(const fs::path& file,
                                        const std::vector<std::string>& overrides) {
  config::YamlDocument doc = config::YamlDocument::load_file(file);
  for (const auto& o : overrides) doc.set(o);
  return doc;
}

mesh::TetMesh case_grid(const Case& c, const fs::path& case_file, const mesh::BoxSpec& box) {
  return c.use_box
             ? mesh::build_tet_mesh(mesh::make_box_tets(box), case_file.string() + " (mesh.box)")
             : mesh::read_msh(c.mesh_file);
}

/// history.csv: one row per step, each flushed as it is written (a killed run keeps its rows).
/// A resumed run cuts the file back to the size its checkpoint recorded, after checking that
/// those bytes are the ones the checkpoint saw, and appends.
class HistoryFile {
 public:
  HistoryFile(fs::path path, const std::string& header, std::uintmax_t resume_bytes,
              const std::string& resume_fnv)
      : path_(std::move(path)) {
    if (resume_bytes > 0) {
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(path_, ec);
      if (ec || size < resume_bytes ||
          fmt::format("{:016x}", record::file_range_fnv1a64(path_, 0, resume_bytes)) != resume_fnv)
        throw RuntimeError(fmt::format(
            "flow --resume: '{}' is not the history the checkpoint saw (it needs its first {} "
            "bytes unchanged; the file has {}{})",
            path_.string(), resume_bytes, ec ? 0 : size, ec ? ": " + ec.message() : std::string()));
      fs::resize_file(path_, resume_bytes);
      bytes_ = resume_bytes;
      hash_ = record::file_range_fnv1a64(path_, 0, resume_bytes);
    }
    f_ = std::fopen(path_.c_str(), resume_bytes > 0 ? "ab" : "wb");
    if (!f_)
      throw RuntimeError(fmt::format("cannot open '{}': {}", path_.string(), std::strerror(errno)));
    if (resume_bytes == 0) write(header);
  }
  ~HistoryFile() { std::fclose(f_); }
  HistoryFile(const HistoryFile&) = delete;
  HistoryFile& operator=(const HistoryFile&) = delete;

  void write(const std::string& text) {
    if (std::fputs(text.c_str(), f_) < 0 || std::fflush(f_) != 0)
      throw RuntimeError(
          fmt::format("cannot write '{}': {}", path_.string(), std::strerror(errno)));
    bytes_ += text.size();
    hash_ = record::fnv1a64(text, hash_);
  }
  /// Bytes written so far, synced to disk (a checkpoint records them).
  std::uintmax_t synced_bytes() {
    if (::fsync(::fileno(f_)) != 0)
      throw RuntimeError(fmt::format("cannot sync '{}': {}", path_.string(), std::strerror(errno)));
    return bytes_;
  }
  [[nodiscard]] std::string checksum() const { return fmt::format("{:016x}", hash_); }

 private:
  fs::path path_;
  std::FILE* f_ = nullptr;
  std::uintmax_t bytes_ = 0;
  std::uint64_t hash_ = record::fnv1a64(std::string_view{});
};

/// What a run keeps of the global grid once a distributed run has dropped it.
struct GridFacts {
  std::string source;
  long cells = 0, faces = 0;
  std::vector<std::string> boundaries, zones;
};

/// Checks that a checkpoint is one of a flow case on this grid, written by `ranks` ranks (one
/// state file per rank).
void check_flow_checkpoint(const record::LoadedCheckpoint& cp, const GridFacts& grid, int ranks) {
  const nlohmann::json& meta = cp.meta;
  const std::string where = cp.dir.string();
  if (meta.value("kind", "") != "flow_case")
    throw RuntimeError(
        fmt::format("flow --resume: {} is not a checkpoint of a flow case (kind '{}')", where,
                    meta.value("kind", "")));
  const auto& g = meta.at("mesh");
  if (g.at("cells").get<long>() != grid.cells || g.at("faces").get<long>() != grid.faces)
    throw RuntimeError(fmt::format(
        "flow --resume: {} is of a grid with {} cells and {} faces ({}), this case's grid "
        "{} has {} cells and {} faces",
        where, g.at("cells").get<long>(), g.at("faces").get<long>(),
        g.at("source").get<std::string>(), grid.source, grid.cells, grid.faces));
  const int written_by = meta.value("ranks", 1);
  if (written_by != ranks)
    throw RuntimeError(fmt::format(
        "flow --resume: {} was written by {} MPI rank(s), this run has {}: resume it with "
        "mpirun -n {} (the same rank count and so the same decomposition)",
        where, written_by, ranks, written_by));
  if (cp.files.size() != static_cast<std::size_t>(ranks))
    throw RuntimeError(fmt::format("flow --resume: {} holds {} state files, {} rank(s) write {}",
                                   where, cp.files.size(), ranks, ranks));
  for (int r = 0; r < ranks; ++r)
    if (cp.files[static_cast<std::size_t>(r)].name != fmt::format("rank_{}.bin", r))
      throw RuntimeError(fmt::format("flow --resume: {} has '{}' where rank_{}.bin belongs", where,
                                     cp.files[static_cast<std::size_t>(r)].name, r));
}

/// Puts a serial flow-case checkpoint's state and clock into the solver (checked first).
void restore_flow_state(const record::LoadedCheckpoint& cp, const GridFacts& grid,
                        EulerSolver& s) {
  check_flow_checkpoint(cp, grid, 1);
  const std::string where = cp.dir.string();
  record::StateReader r(cp.files[0].bytes, where + "/" + cp.files[0].name);
  if (r.text("kind") != "flow_case")
    throw RuntimeError(fmt::format("flow --resume: {} holds no flow state", r.what()));
  r.f64s("q", s.q());
  r.finish();
  s.set_clock(cp.time_s, static_cast<long>(cp.step));
}

}  // namespace

std::vector<mesh::CellField> fields_of(const EulerSolver& s) {
  const auto w = s.primitive();
  const int nc = s.n_cells();
  const double g = s.scheme().gamma;
  mesh::CellField rho{"rho", 1, {}}, vel{"velocity", 3, {}}, p{"p", 1, {}}, mach{"mach", 1, {}};
  rho.values.reserve(static_cast<std::size_t>(nc));
  for (int c = 0; c < nc; ++c) {
    const double* wc = &w[5 * static_cast<std::size_t>(c)];
    rho.values.push_back(wc[0]);
    vel.values.insert(vel.values.end(), {wc[1], wc[2], wc[3]});
    p.values.push_back(wc[4]);
    const double a = std::sqrt(std::max(0.0, g * wc[4] / wc[0]));
    mach.values.push_back(std::sqrt(wc[1] * wc[1] + wc[2] * wc[2] + wc[3] * wc[3]) / (a > 0 ? a : 1.0));
  }
  return {rho, vel, p, mach};
}

void check_flow_case(const fs::path& case_file, const std::vector<std::string>& overrides,
                     DiagnosticList& diags) {
  try {
    const config::YamlDocument doc = load_case_document(case_file, overrides);
    DiagnosticList mine;
    const Case c = read_case(doc, mine);
    diags.append(mine);
    if (!mine.empty()) return;  // the grid is named by a sound case only, as in run_flow_case
    // A box's tags do not depend on its cell counts: one cell per axis checks them at no cost.
    mesh::BoxSpec one_cell = c.box;
    for (int& n : one_cell.n) n = 1;
    (void)match_boundaries(c, case_grid(c, case_file, one_cell), diags);
  } catch (const ConfigError& e) {
    for (const auto& d : e.diagnostics()) diags.add(d);
  }
}

int launched_ranks() {
#ifdef EVTOL_HAVE_MPI
  return parallel::mpi_start();
#else
  return 1;
#endif
}

CaseResult run_flow_case(const CaseRunOptions& opt) {
  auto lg = log::get("flow");
  const config::YamlDocument doc = load_case_document(opt.case_file, opt.overrides);
  DiagnosticList diags;
  Case c = read_case(doc, diags);
  diags.throw_if_any();

  // the global grid; a distributed run keeps it only until its piece is built
  auto global = std::make_unique<mesh::TetMesh>(case_grid(c, opt.case_file, c.box));
  // every boundary tag needs a condition, and every condition a tag
  const std::vector<BoundaryCondition> bcs = match_boundaries(c, *global, diags);
  diags.throw_if_any();
  const GridFacts grid{global->source, global->n_cells(), global->n_faces(),
                       global->boundary_names, global->zone_names};
  const bool sliding = std::any_of(bcs.begin(), bcs.end(), [](const BoundaryCondition& b) { return b.type == BcType::exchange; });

  if (opt.threads > 0) set_num_threads(opt.threads);
  // the limiter's reference length from the whole grid, so that every MPI piece uses the same
  SchemeOptions scheme = c.scheme;
  if (!(scheme.venkat_length > 0)) scheme.venkat_length = grid_reference_length(*global);
  // under mpirun (-DEVTOL_MPI=ON): every rank steps its METIS piece only, rank 0 writes the
  // series, every rank its field pieces and checkpoint file (docs/mpi.md)
  bool writer = true;
  int ranks = 1;
#ifdef EVTOL_HAVE_MPI
  std::unique_ptr<parallel::DistributedFlow> dist;
  if (ranks = parallel::mpi_start(); ranks > 1) {
    const fs::path cache = c.use_box ? fs::path{} : parallel::partition_cache_path(c.mesh_file, ranks);
    dist = std::make_unique<parallel::DistributedFlow>(*global, parallel::partition_for_ranks(*global, cache, parallel::halo_layers(scheme)), scheme, bcs);
    global.reset();  // from here on the rank holds its piece only
    writer = dist->rank() == 0;
    lg->info("rank {} of {}: {} owned cells, {} with halo", dist->rank(), ranks, dist->owned_cells(), dist->local_cells());
  }
  const mesh::TetMesh& m = dist ? dist->mesh() : *global;
  EulerSolver s(m, scheme, dist ? dist->bcs() : bcs);
  if (dist) dist->attach(s, nullptr);
  auto step_once = [&](const TimeOptions& to) { return dist ? dist->step(s, to) : s.step(to); };
#else
  const mesh::TetMesh& m = *global;
  EulerSolver s(m, scheme, bcs);
  auto step_once = [&](const TimeOptions& to) { return s.step(to); };
#endif
  std::unique_ptr<mcd::MovingDomain> domain;
  if (sliding && c.rotors_vehicle.empty())
    throw ConfigError(c.boundaries_where, "boundaries", "boundaries of type 'sliding' need a 'rotors:' section (vehicle: FILE) that says how the rotors turn");
  if (c.motion || !c.rotors_vehicle.empty()) {
    auto still = std::make_shared<mcd::ConstantMotion>(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    domain = std::make_unique<mcd::MovingDomain>(m, c.motion ? c.motion : still, c.pivot);
    s.set_motion(domain.get());
  }
  std::unique_ptr<mcd::SlidingExchange> exchange;
  if (!c.rotors_vehicle.empty()) {
    if (!sliding)
      throw ConfigError(c.rotors_where, "rotors", "the rotors turn only where the grid's sliding_<rotor>_* boundaries have type 'sliding'");
    // a distributed run: the rotors whose zone and interface are on this rank (docs/mpi.md)
    exchange = mcd::spin_rotors(s, *domain, config::load_vehicle(c.rotors_vehicle), c.rotor_speed_scale, ranks > 1);
  }
#ifdef EVTOL_HAVE_MPI
  if (dist) dist->attach(s, exchange.get());  // the halo first, then the piece's interfaces
#endif
  if (domain) s.place_grid(0.0, 0.0);  // the initial condition is set on the grid as it is at t = 0
  auto stable_dt = [&](double cfl) { return s.stable_dt(cfl); };  // collective when distributed
  const Initial& ini = c.init;
  const double gamma = c.scheme.gamma;
  s.set_primitive([&](const double* x, double* w) {
    if (ini.type == "uniform") {
      w[0] = ini.uniform.rho;
      for (int k = 0; k < 3; ++k) w[1 + k] = ini.uniform.vel[k];
      w[4] = ini.uniform.p;
    } else if (ini.type == "vortex") {
      ini.vortex.primitive(x[0], x[1], 0.0, w);
    } else {
      const State& st = x[ini.axis] < ini.x0 ? ini.left : ini.right;
      w[0] = st.rho;
      for (int k = 0; k < 3; ++k) w[1 + k] = st.vel[k];
      w[4] = st.p;
    }
  });

  if (writer) fs::create_directories(opt.out_dir / "fields");
  const fs::path cp_root = opt.out_dir / "checkpoints";
  std::unique_ptr<record::CheckpointStore> store;
  if (opt.checkpoint_every_steps > 0 || opt.checkpoint_every_min > 0)
    store = std::make_unique<record::CheckpointStore>(cp_root, opt.checkpoint_keep);
  // a resumed run: state, clock, the fields written so far, where history.csv stood
  std::optional<record::LoadedCheckpoint> cp;
  auto pick_checkpoint = [&] {
    return record::pick_checkpoint(cp_root, opt.resume_checkpoint,
                                   fmt::format("evtolsim flow {} --out {} --resume",
                                               opt.case_file.string(), opt.out_dir.string()));
  };
  if (opt.resume) {
    // rank 0 reads and verifies the checkpoint and sends every rank its file (docs/mpi.md)
    cp = parallel::read_rank_checkpoint(
        parallel::world(), pick_checkpoint,
        [&](const record::LoadedCheckpoint& read) { check_flow_checkpoint(read, grid, ranks); });
#ifdef EVTOL_HAVE_MPI
    if (dist) {
      dist->restore_blob(cp->files[0].bytes,
                         fmt::format("{}/rank_{}.bin", cp->dir.string(), dist->rank()), s);
      s.set_clock(cp->time_s, static_cast<long>(cp->step));
    } else
#endif
      restore_flow_state(*cp, grid, s);
  }
  mesh::PvdSeries pvd(opt.out_dir / "flow.pvd");
  nlohmann::json fields_written =
      nlohmann::json::array();  // [time, file] of every field in the .pvd
  // name: the file's stem; a distributed run writes a .pvtu and one .vtu piece per rank. The
  // grid in the domain's frame with every zone where the solver has it (a rotor zone turned to
  // its azimuth, docs/sliding-mesh.md)
  auto write_fields = [&](const std::string& stem) {
    const std::vector<double> nodes = domain ? domain->node_positions(m, s.time()) : m.node_xyz;
    std::string file = stem + ".vtu";
#ifdef EVTOL_HAVE_MPI
    if (dist) file = dist->write_fields(opt.out_dir / "fields", stem, fields_of(s), &nodes);
#endif
    if (!writer) return;
    if (ranks == 1) mesh::write_vtu(opt.out_dir / "fields" / file, m, fields_of(s), &nodes);
    pvd.add(s.time(), "fields/" + file);
    fields_written.push_back({s.time(), "fields/" + file});
  };
  std::string header =
      "step,time,dt,residual_rho,mass,momentum_x,momentum_y,momentum_z,energy,residual_evaluations,"
      "inner_iterations,inner_residual_drop";
  // a moving domain adds its pose: the pivot's displacement (m) and rotation vector (rad), world
  header += c.motion ? ",domain_dx,domain_dy,domain_dz,domain_rx,domain_ry,domain_rz\n" : "\n";
  std::unique_ptr<HistoryFile> hist;
  Totals t0;
  double wall_before = 0;  // wall time of the runs before the checkpoint
  if (cp) {
    const nlohmann::json& meta = cp->meta;
    for (const auto& f : meta.at("fields")) {
      pvd.add(f.at(0).get<double>(), f.at(1).get<std::string>());
      fields_written.push_back(f);
    }
    if (writer)
      hist = std::make_unique<HistoryFile>(opt.out_dir / "history.csv", header,
                                           meta.at("history_bytes").get<std::uintmax_t>(),
                                           meta.at("history_fnv1a64").get<std::string>());
    t0.mass = meta.at("totals_initial").at("mass").get<double>();
    t0.energy = meta.at("totals_initial").at("energy").get<double>();
    wall_before = meta.at("wall_s").get<double>();
    lg->info("resumed from {} (step {}, t = {:.9g} s)", cp->dir.string(), s.step_count(), s.time());
  } else {
    write_fields("flow_000000");
    if (writer) hist = std::make_unique<HistoryFile>(opt.out_dir / "history.csv", header, 0, "");
    t0 = s.totals();
  }
  auto add_hist = [&](const StepInfo& in) {
    const Totals t = s.totals();  // collective when distributed
    if (!hist) return;
    std::string row = fmt::format(
        "{},{:.10g},{:.6g},{:.6e},{:.15e},{:.15e},{:.15e},{:.15e},{:.15e},{},{},{:.3e}",
        s.step_count(), s.time(), in.dt, in.density_residual, t.mass, t.momentum[0], t.momentum[1],
        t.momentum[2], t.energy, in.residual_evaluations, in.inner_iterations, in.residual_drop);
    if (c.motion) {
      const mcd::RigidState st = c.motion->at(s.time());
      const Eigen::Vector3d rv = mcd::rotation_vector(st.R);
      row += fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}", st.d.x(), st.d.y(),
                         st.d.z(), rv.x(), rv.y(), rv.z());
    }
    hist->write(row + "\n");
  };
  if (!cp) add_hist(StepInfo{});
  CaseResult res;
  res.cells = grid.cells;
  nlohmann::json summary;
  summary["case"] = opt.case_file.string();
  summary["mesh"] = {{"source", grid.source}, {"cells", grid.cells}, {"faces", grid.faces}, {"boundaries", grid.boundaries}, {"zones", grid.zones}};
  summary["ranks"] = ranks;
  summary["threads"] = num_threads();
  if (cp)
    summary["resumed_from"] = {
        {"checkpoint", cp->dir.string()}, {"step", cp->step}, {"time", cp->time_s}};
  if (c.motion)
    summary["motion"] = {{"domain", c.motion->describe()}, {"pivot", {c.pivot.x(), c.pivot.y(), c.pivot.z()}}};
  if (!c.rotors_vehicle.empty()) {
    std::uint64_t interfaces = exchange ? static_cast<std::uint64_t>(exchange->interfaces().size()) : 0;
#ifdef EVTOL_HAVE_MPI
    if (dist) {  // every rank serves the interfaces of its rotors
      const auto per_rank = dist->gather(interfaces);
      interfaces = std::accumulate(per_rank.begin(), per_rank.end(), std::uint64_t{0});
    }
#endif
    summary["rotors"] = {{"vehicle", c.rotors_vehicle.string()}, {"speed_scale", c.rotor_speed_scale}, {"interfaces", interfaces}};
  }
  const auto wall0 = std::chrono::steady_clock::now();
  // CPU time of this process in the step loop (std::clock: all threads), for the MPI benchmark
  std::clock_t loop_cpu0 = 0;
  auto wall_now = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  double last_checkpoint_wall = 0;
  // one state file per rank (rank_<r>.bin) in one folder, one manifest; rank 0 writes them
  auto write_checkpoint = [&] {
    std::vector<record::CheckpointFile> files;
#ifdef EVTOL_HAVE_MPI
    if (dist) {
      auto blobs = dist->ranks().gather_blobs(dist->state_blob(s));
      for (std::size_t r = 0; r < blobs.size(); ++r)
        files.push_back({fmt::format("rank_{}.bin", r), std::move(blobs[r])});
    }
#endif
    auto write = [&] {
      nlohmann::json meta = {
          {"kind", "flow_case"},
          {"case", opt.case_file.string()},
          {"mesh", {{"source", grid.source}, {"cells", grid.cells}, {"faces", grid.faces}}},
          {"ranks", ranks},
          {"history_bytes", hist->synced_bytes()},
          {"history_fnv1a64", hist->checksum()},
          {"fields", fields_written},
          {"totals_initial", {{"mass", t0.mass}, {"energy", t0.energy}}},
          {"wall_s", wall_before + wall_now()}};
      if (ranks == 1) {
        files.resize(1);
        files[0].name = "rank_0.bin";
        record::StateWriter w(files[0].bytes);
        w.text("flow_case");
        w.f64s(s.q());
      }
      store->write(s.step_count(), s.time(), meta, files);
    };
#ifdef EVTOL_HAVE_MPI
    if (dist)
      parallel::on_rank0_or_throw(parallel::world(), write);
    else
#endif
      write();
    last_checkpoint_wall = wall_now();
  };
  auto finish = [&](const std::string& status, const std::string& message) {
    res.status = status;
    res.steps = s.step_count();
    res.time = s.time();
    res.wall_s = wall_now();
    // error against the exact solution where the case has one
    if (status == "completed" && (ini.type == "sod" || ini.type == "riemann" || ini.type == "vortex") && s.time() > 0) {
      const auto w = s.primitive();
      // per cell |e| V, e^2 V, V, summed in (global) cell order
      std::vector<double> e(3 * static_cast<std::size_t>(m.n_cells()));
      std::unique_ptr<ExactRiemann> ex;
      if (ini.type != "vortex")
        ex = std::make_unique<ExactRiemann>(std::array<double, 3>{ini.left.rho, ini.left.vel[ini.axis], ini.left.p},
                                            std::array<double, 3>{ini.right.rho, ini.right.vel[ini.axis], ini.right.p}, gamma);
      for (int cc = 0; cc < m.n_cells(); ++cc) {
        const double* x = &m.cell_centroid[3 * static_cast<std::size_t>(cc)];
        double re;
        if (ex) {
          re = ex->sample((x[ini.axis] - ini.x0) / s.time())[0];
        } else {
          double we[5];
          ini.vortex.primitive(x[0], x[1], s.time(), we);
          re = we[0];
        }
        const double d = w[5 * static_cast<std::size_t>(cc)] - re, V = m.cell_volume[static_cast<std::size_t>(cc)];
        double* ec = &e[3 * static_cast<std::size_t>(cc)];
        ec[0] = std::abs(d) * V;
        ec[1] = d * d * V;
        ec[2] = V;
      }
      double sums[3];
      (void)ordered_cell_sums(s, e.data(), 3, sums);
      const double l1 = sums[0], l2 = sums[1], vol = sums[2];
      res.l1_rho = l1 / vol;
      res.l2_rho = std::sqrt(l2 / vol);
      summary["error_vs_exact"] = {{"l1_rho", res.l1_rho}, {"l2_rho", res.l2_rho}};
    }
    const Totals t1 = s.totals();
    summary["status"] = status;
    if (!message.empty()) summary["message"] = message;
    summary["steps"] = res.steps;
    summary["time"] = res.time;
    summary["wall_s"] = res.wall_s;
    const double loop_cpu_s = static_cast<double>(std::clock() - loop_cpu0) / CLOCKS_PER_SEC;
    summary["step_loop_cpu_s"] = loop_cpu_s;
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    summary["peak_rss_bytes"] = static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;  // Linux: KiB
    summary["fields_written"] = fields_written.size();
    summary["wall_s_all_runs"] = wall_before + res.wall_s;
    summary["totals_initial"] = {{"mass", t0.mass}, {"energy", t0.energy}};
    summary["totals_final"] = {{"mass", t1.mass}, {"energy", t1.energy}};
    // equal digests: bitwise equal states (any rank count gives the serial digest)
    summary["state_digest"] = fmt::format("{:016x}", state_digest(s));
#ifdef EVTOL_HAVE_MPI
    if (dist) {
      const auto mem = parallel::process_memory();
      const auto peak = dist->gather(mem.peak), now = dist->gather(mem.current);
      const auto owned = dist->gather(static_cast<std::uint64_t>(dist->owned_cells()));
      const auto local = dist->gather(static_cast<std::uint64_t>(dist->local_cells()));
      const auto cpu_us = dist->gather(static_cast<std::uint64_t>(1e6 * loop_cpu_s));
      const auto mpi_us = dist->gather(static_cast<std::uint64_t>(1e6 * dist->mpi_cpu_s()));
      summary["per_rank"] = {{"peak_rss_bytes", peak}, {"rss_bytes", now}, {"owned_cells", owned}, {"cells_with_halo", local}, {"step_loop_cpu_us", cpu_us}, {"mpi_cpu_us", mpi_us}};
    }
#endif
    if (writer) io::write_file_atomic(opt.out_dir / "summary.json", summary.dump(2) + "\n");
  };
  double res0 = -1;
  loop_cpu0 = std::clock();
  try {
    while (s.step_count() < c.max_steps && (c.t_end <= 0 || c.time.local_time_step || s.time() < c.t_end - 1e-12 * c.t_end)) {
      TimeOptions to = c.time;
      if (c.t_end > 0 && !c.time.local_time_step) {
        const double dt = to.dt > 0 ? to.dt : stable_dt(to.cfl);
        to.dt = std::min(dt, c.t_end - s.time());
      }
      const StepInfo in = step_once(to);
      if (s.step_count() % c.history_every == 0) add_hist(in);
      if (c.fields_every > 0 && s.step_count() % c.fields_every == 0) write_fields(fmt::format("flow_{:06d}", s.step_count()));
      if (res0 < 0) res0 = in.density_residual > 0 ? in.density_residual : 1.0;
      if (c.steady_drop > 0 && in.density_residual / res0 < c.steady_drop) break;
      bool due = store && ((opt.checkpoint_every_steps > 0 && s.step_count() % opt.checkpoint_every_steps == 0) ||
                           (opt.checkpoint_every_min > 0 && wall_now() - last_checkpoint_wall >= 60 * opt.checkpoint_every_min));
#ifdef EVTOL_HAVE_MPI
      if (dist) due = dist->ranks().agree(due);  // rank 0's clock decides for all
#endif
      if (due) write_checkpoint();
    }
  } catch (const PhysicsError& e) {
    // the solver restored the last good state: write it, then stop the run
    write_fields("last_good");
    finish("physics_error", e.what());
    lg->error("{}", e.what());
    throw;
  }
  if (c.fields_every == 0 || s.step_count() % c.fields_every != 0) write_fields(fmt::format("flow_{:06d}", s.step_count()));
  finish("completed", "");
  lg->info("{}: {} cells, {} steps, t = {:.6g}, {:.2f} s", opt.case_file.string(), res.cells, res.steps, res.time, res.wall_s);
  return res;
}

}  // namespace evtol::flow
