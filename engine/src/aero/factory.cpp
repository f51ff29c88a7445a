#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "evtol/aero/aero_model.hpp"
#include "evtol/aero/bemt_model.hpp"
#include "evtol/aero/cfd_model.hpp"
#include "evtol/aero/check_aero_model.hpp"
#include "evtol/aero/rpm_model.hpp"
#include "evtol/config/yaml_reader.hpp"
#include "evtol/core/error.hpp"
#include "evtol/flow/case.hpp"
#include "evtol/mesh/mesh_cache.hpp"
#include "evtol/mesh/mesher.hpp"
#include "evtol/mesh/msh_io.hpp"
#include "evtol/mesh/tet_mesh.hpp"
#include "evtol/parallel/ranks.hpp"

namespace evtol::aero {

namespace {

/// Reads aero.params with `read(MapReader&)`; problems are reported at the scenario's aero entry.
template <class Read>
void read_params(const config::AeroModelConfig& aero, Read&& read) {
  DiagnosticList diags;
  const std::string text = aero.params_yaml.empty() ? std::string("{}") : aero.params_yaml;
  auto doc = config::YamlDocument::load_string(text, aero.where.str() + " (aero.params)");
  config::MapReader r = doc.root_map(diags);
  read(r);
  r.finish();
  if (!diags.empty()) {
    std::vector<Diagnostic> items;
    for (Diagnostic d : diags.items()) {
      d.where = aero.where;
      d.key_path = "aero.params" + (d.key_path.empty() ? "" : "." + d.key_path);
      items.push_back(std::move(d));
    }
    throw ConfigError(std::move(items));
  }
}

}  // namespace

std::unique_ptr<AeroModel> make_aero_model(const config::AeroModelConfig& aero,
                                           const config::VehicleConfig& vehicle) {
  AeroContext context;
  context.vehicle = &vehicle;
  return make_aero_model(aero, context);
}

namespace {

/// make_aero_model; with check_only, a model whose grid would have to be made first is checked
/// without it and not built (null).
std::unique_ptr<AeroModel> make_model(const config::AeroModelConfig& aero,
                                      const AeroContext& context, bool check_only) {
  if (context.vehicle == nullptr) throw RuntimeError("make_aero_model: the context has no vehicle");
  const config::VehicleConfig& vehicle = *context.vehicle;
  if (aero.type == "rpm") {
    // Parameters of the control model: the air density (default ISA sea level) and whether the
    // vehicle's body drag (drag_area_m2) applies (body_drag: false = the drag-free control model).
    double rho = 1.225;
    bool body_drag = true;
    read_params(aero, [&](config::MapReader& r) {
      r.optional("air_density_kg_m3", rho, config::Range::positive());
      r.optional("body_drag", body_drag);
    });
    std::vector<double> a, b;
    for (const auto& rotor : vehicle.rotors) {
      a.push_back(rotor.thrust_coeff_N_s2);
      b.push_back(rotor.torque_coeff_N_m_s2);
    }
    return std::make_unique<RpmModel>(std::move(a), std::move(b),
                                      body_drag ? vehicle.drag_area_m2 : Eigen::Vector3d::Zero(),
                                      rho);
  }
  if (aero.type == "bemt") {
    // The blade-element rotor model (docs/bemt.md "Parameters").
    BemtModelOptions o;
    read_params(aero, [&](config::MapReader& r) {
      BemtOptions& b = o.rotor;
      r.optional("air_density_kg_m3", b.air_density_kg_m3, config::Range::positive());
      r.optional("radial_stations", b.radial_stations, config::Range::closed(2, 200));
      r.optional("azimuth_stations", b.azimuth_stations, config::Range::closed(4, 720));
      r.optional("tip_loss", b.tip_loss);
      r.optional("root_loss", b.root_loss);
      r.optional("skewed_inflow", b.skewed_inflow);
      r.optional("dynamic_inflow", b.dynamic_inflow);
      r.optional("tolerance", b.tolerance, config::Range::closed(1e-14, 1e-3));
      r.optional("max_iterations", b.max_iterations, config::Range::closed(5, 1000));
      std::string stage = "scaled";
      r.optional_enum("stage_loads", stage, {"scaled", "solved"});
      o.scaled_stage_loads = stage == "scaled";
      if (b.dynamic_inflow && !o.scaled_stage_loads)
        r.error("dynamic_inflow",
                "dynamic_inflow steps the inflow once per physical step and needs stage_loads: "
                "scaled (stage_loads: solved re-solves at every Runge-Kutta stage)");
      r.optional("resolve_threshold", o.resolve_threshold, config::Range::closed(0.0, 1e-2));
    });
    return std::make_unique<BemtModel>(vehicle, o);
  }
  if (aero.type == "cfd") {
    // The coupled flow model (docs/coupling.md "The cfd model"): its grid, the air, the CFL of
    // its flow sub-steps, and how the rotors are represented (control model, actuator disks or
    // resolved blades).
    CfdParams p;
    std::string grid_file, grid_level, grid_cache = "grids", rotors = "control_model",
                                       step_check = "error";
    read_params(aero, [&](config::MapReader& r) {
      // The grid: a .msh file, or the vehicle's grid at a mesher level, made on first use into
      // grid_cache (mesh::cached_grid; both relative to the scenario file).
      r.optional("grid", grid_file);
      r.optional("grid_level", grid_level);
      r.optional("grid_cache", grid_cache);
      const auto& levels = mesh::grid_levels();
      if (grid_file.empty() == grid_level.empty()) {
        r.error("grid",
                "give either grid (a .msh file in the body frame) or grid_level (the "
                "vehicle's grid at a mesher level, made on first use)");
      } else if (!grid_level.empty() &&
                 std::find(levels.begin(), levels.end(), grid_level) == levels.end()) {
        r.error("grid_level", fmt::format("grid_level '{}' is not a mesher level; expected one of: "
                                          "{}",
                                          grid_level, fmt::join(levels, ", ")));
      }
      r.optional("air_density_kg_m3", p.air_density_kg_m3, config::Range::positive());
      r.optional("air_pressure_Pa", p.air_pressure_Pa, config::Range::positive());
      r.optional("cfl", p.cfl, config::Range::positive());
      r.optional("rotors", rotors);
      if (rotors == "actuator") {
        p.rotors = CfdRotors::actuator;
      } else if (rotors == "resolved") {
        p.rotors = CfdRotors::resolved;
      } else if (rotors != "control_model") {
        r.error("rotors", fmt::format("rotors: '{}' is not available; expected control_model, "
                                      "actuator or resolved",
                                      rotors));
      }
      // Actuator disks (docs/actuator-disk.md): stations and kernel.
      if (auto a = r.optional_map("actuator")) {
        if (p.rotors != CfdRotors::actuator)
          r.error("actuator", "the actuator mapping applies only with rotors: actuator");
        ActuatorDiskOptions& d = p.actuator;
        a->optional("radial_stations", d.radial_stations, config::Range::closed(2, 200));
        a->optional("azimuth_stations", d.azimuth_stations, config::Range::closed(4, 720));
        a->optional("kernel_width_cells", d.kernel_width_cells, config::Range::closed(0.5, 20.0));
        a->optional("kernel_width_m", d.kernel_width_m, config::Range::positive());
        a->optional("kernel_cutoff", d.kernel_cutoff, config::Range::closed(1.5, 5.0));
        a->optional("tip_loss", d.tip_loss);
        a->optional("root_loss", d.root_loss);
        a->finish();
      }
      std::string flow_step = "ssp_rk3";
      r.optional_enum("flow_step", flow_step, {"ssp_rk3", "cn_lusgs", "cn_rrk"});
      p.flow_step = flow_step == "cn_lusgs" ? CfdFlowStep::cn_lusgs
                    : flow_step == "cn_rrk" ? CfdFlowStep::cn_rrk
                                            : CfdFlowStep::ssp_rk3;
      r.optional("inner_max", p.inner_max, config::Range::closed(1, 1000));
      r.optional("inner_drop", p.inner_drop, config::Range::closed(1e-12, 0.5));
      r.optional("pseudo_cfl", p.pseudo_cfl, config::Range::non_negative());
      if (r.optional("freeze_switches_at", p.freeze_switches_at, config::Range::closed(-1, 1000)) &&
          p.flow_step != CfdFlowStep::cn_lusgs)
        r.error("freeze_switches_at", "applies only with flow_step: cn_lusgs");
      if (r.optional("freeze_limiter", p.freeze_limiter) && p.freeze_switches_at < 0)
        r.error("freeze_limiter", "needs freeze_switches_at >= 0 (the iterate to freeze at)");
      if (r.optional("inner_krylov", p.inner_krylov, config::Range::closed(0, 200)) &&
          p.flow_step != CfdFlowStep::cn_lusgs)
        r.error("inner_krylov", "applies only with flow_step: cn_lusgs");
      r.optional("krylov_tol", p.krylov_tol, config::Range::closed(1e-6, 0.9));
      std::string pc = "rusanov";
      if (r.optional_enum("krylov_preconditioner", pc, {"rusanov", "roe"}) && p.inner_krylov <= 0)
        r.error("krylov_preconditioner", "applies only with inner_krylov > 0");
      p.krylov_preconditioner = pc == "roe" ? flow::KrylovPreconditioner::roe
                                            : flow::KrylovPreconditioner::rusanov;
      if (auto sm = r.optional_map("scheme")) flow::read_scheme_options(*sm, p.scheme);
      r.optional("snapshot_every_steps", p.snapshot_every_steps, config::Range::non_negative());
      r.optional_enum("step_check", step_check, {"error", "warn"});
      p.step_check = step_check == "warn" ? StepCheck::warn : StepCheck::error;
    });
    std::shared_ptr<const mesh::TetMesh> grid = context.grid;
    if (!grid) {
      std::filesystem::path path = grid_file;
      if (path.is_relative()) path = context.scenario_file.parent_path() / path;
      if (!grid_level.empty()) {
        if (check_only) return nullptr;  // checked; the grid is made when the run starts
        std::filesystem::path cache = grid_cache;
        if (cache.is_relative()) cache = context.scenario_file.parent_path() / cache;
        // under mpirun rank 0 alone makes (or finds) the grid; the others then read its file
        const parallel::Ranks* ranks = parallel::world();
        parallel::on_rank0_or_throw(
            ranks, [&] { path = mesh::cached_grid(vehicle.file, grid_level, cache).msh; });
        if (ranks) path = ranks->broadcast(path.string());
      }
      grid = std::make_shared<const mesh::TetMesh>(mesh::read_msh(path));
    }
    p.out_dir = context.out_dir;
    auto model = std::make_unique<CfdModel>(std::move(grid), vehicle, p);
    const ExplicitStepBound& b = model->step_bound();
    if (context.dt_s > b.dt_max_s) {
      const std::string why = fmt::format(
          "the physical step {:.6g} s exceeds the explicit coupling's stable bound {:.6g} s for "
          "this grid and vehicle (its {} mode: the walls' acoustic impedance against the "
          "vehicle's mass and inertia, docs/coupling.md); use dt_s <= {:.6g}",
          context.dt_s, b.dt_max_s, b.dominant, b.dt_max_s);
      if (p.step_check == StepCheck::error) throw ConfigError(aero.where, "time.dt_s", why);
    }
    return model;
  }
  throw ConfigError(
      aero.where, "aero.type",
      fmt::format("unknown aerodynamic model '{}'; expected one of: rpm, bemt, cfd", aero.type));
}

}  // namespace

std::unique_ptr<AeroModel> make_aero_model(const config::AeroModelConfig& aero,
                                           const AeroContext& context) {
  return make_model(aero, context, false);
}

void check_aero_model(const config::AeroModelConfig& aero, const AeroContext& context) {
  (void)make_model(aero, context, true);
}

}  // namespace evtol::aero
