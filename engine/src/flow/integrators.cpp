#include "evtol/flow/integrators.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "evtol/core/error.hpp"
#include "evtol/flow/euler.hpp"
#include "evtol/flow/kernels.hpp"
#include "evtol/flow/rrk.hpp"

namespace evtol::flow {

namespace {
using std::size_t;
inline size_t sz(std::int64_t i) { return static_cast<size_t>(i); }

/// Sizes the common work arrays once.
void size_work(const EulerSolver& s, std::vector<double>& R, std::vector<double>& lambda,
               std::vector<double>& dtc) {
  R.resize(StateLayout::size(s.n_cells()));
  lambda.resize(sz(s.n_cells()));
  dtc.resize(sz(s.n_cells()));
}

/// Physical step of the explicit schemes: CFL (global or local) unless a fixed dt is given.
double explicit_step_size(const EulerSolver& s, const TimeOptions& opt, const double* lambda,
                          double* dtc) {
  double dtg = 0;
  s.explicit_dt(lambda, opt.cfl, opt.local_time_step, dtc, dtg, opt.local_dt_max_ratio);
  if (opt.dt > 0 && !opt.local_time_step) {
    dtg = opt.dt;
    std::fill(dtc, dtc + s.n_cells(), dtg);
  }
  return dtg;
}
/// Crank-Nicolson's physical step (the fixed dt, or CFL times the global explicit step) with
/// R(q^n) in R on the slab's mid-step configuration (physics-reference §2.5).
double crank_nicolson_start(EulerSolver& s, const TimeOptions& opt, std::vector<double>& R,
                            std::vector<double>& lambda, StepInfo& info) {
  const double t = s.time();
  double* q = s.q().data();
  double dt = opt.dt;
  if (dt > 0) {
    s.place_grid(t, t + dt);
    s.residual(q, R.data(), lambda.data());
    info.residual_evaluations = 1;
  } else {
    s.place_grid(t, t);
    s.residual(q, R.data(), lambda.data());
    info.residual_evaluations = 1;
    double dtg = 0;
    s.explicit_dt(lambda.data(), opt.cfl, false, nullptr, dtg);
    dt = dtg;
    if (s.motion()) {  // R(q^n) again, on the slab's configuration
      s.place_grid(t, t + dt);
      s.residual(q, R.data(), lambda.data());
      ++info.residual_evaluations;
    }
  }
  info.dt = dt;
  return dt;
}

/// dF = (dF_n/dq) dq of the ALE flux F_n = F(q).n - V_g q through a face with unit normal n and
/// normal speed vg at the primitive state w (Euler flux Jacobian, e.g. Blazek, CFD Principles
/// and Applications, §A.9; physics-reference §2.2 for F_n): with U = u.n,
/// dp = (gamma-1)(dE - u.dm + |u|^2 drho/2), dU = (dm.n - U drho)/rho, H = (E + p)/rho:
/// [dm.n, dm U + u rho dU + dp n, (dE + dp) U + rho H dU] - vg dq.
void flux_jacobian_product(const double* w, const double* n, double vg, double gamma,
                           const double* dq, double* dF) {
  const double r = w[0], u0 = w[1], u1 = w[2], u2 = w[3], p = w[4];
  const double U = u0 * n[0] + u1 * n[1] + u2 * n[2];
  const double q2 = u0 * u0 + u1 * u1 + u2 * u2;
  const double H = (p / (gamma - 1.0) + 0.5 * r * q2 + p) / r;
  const double dmn = dq[1] * n[0] + dq[2] * n[1] + dq[3] * n[2];
  const double dp =
      (gamma - 1.0) * (dq[4] - (u0 * dq[1] + u1 * dq[2] + u2 * dq[3]) + 0.5 * q2 * dq[0]);
  const double rdU = dmn - U * dq[0];
  dF[0] = dmn - vg * dq[0];
  dF[1] = dq[1] * U + u0 * rdU + dp * n[0] - vg * dq[1];
  dF[2] = dq[2] * U + u1 * rdU + dp * n[1] - vg * dq[2];
  dF[3] = dq[3] * U + u2 * rdU + dp * n[2] - vg * dq[3];
  dF[4] = (dq[4] + dp) * U + H * rdU - vg * dq[4];
}

/// Face slot ck (= 4 c + k) of cell c as cell c sees it: the face, its area |S|, the unit normal
/// out of c and the face's normal speed along it.
struct SlotFace {
  std::int32_t f;
  double m, n[3], vg;
};
inline SlotFace slot_face(const GeometryView& g, std::int64_t ck) {
  SlotFace sf{};
  sf.f = g.cell_face[ck];
  const double sg = g.cell_face_sign[ck];
  const double* S = g.face_area + VectorLayout::at(sf.f, 0);
  sf.m = g.face_mag[sf.f];
  for (int d = 0; d < 3; ++d) sf.n[d] = sg * S[d] / sf.m;
  sf.vg = sg * g.face_vg[sf.f];
  return sf;
}

/// In place inverse of the 5 x 5 row-major matrix a (Gauss-Jordan, partial pivoting); false if
/// it is singular.
bool invert5(double* a) {
  double inv[kNv * kNv] = {};
  for (int i = 0; i < kNv; ++i) inv[i * kNv + i] = 1.0;
  for (int col = 0; col < kNv; ++col) {
    int piv = col;
    for (int r = col + 1; r < kNv; ++r)
      if (std::abs(a[r * kNv + col]) > std::abs(a[piv * kNv + col])) piv = r;
    if (!(std::abs(a[piv * kNv + col]) > 0)) return false;
    if (piv != col)
      for (int k = 0; k < kNv; ++k) {
        std::swap(a[piv * kNv + k], a[col * kNv + k]);
        std::swap(inv[piv * kNv + k], inv[col * kNv + k]);
      }
    const double d = 1.0 / a[col * kNv + col];
    for (int k = 0; k < kNv; ++k) {
      a[col * kNv + k] *= d;
      inv[col * kNv + k] *= d;
    }
    for (int r = 0; r < kNv; ++r) {
      if (r == col) continue;
      const double f = a[r * kNv + col];
      if (f == 0.0) continue;
      for (int k = 0; k < kNv; ++k) {
        a[r * kNv + k] -= f * a[col * kNv + k];
        inv[r * kNv + k] -= f * inv[col * kNv + k];
      }
    }
  }
  std::copy(inv, inv + kNv * kNv, a);
  return true;
}

/// out += B x for a 5 x 5 row-major block (stored in single precision: a preconditioner's).
inline void block_product(const float* B, const double* x, double* out) {
  for (int v = 0; v < kNv; ++v) {
    double d = 0;
    for (int e = 0; e < kNv; ++e) d += B[v * kNv + e] * x[e];
    out[v] += d;
  }
}

/// The switch mode of a step's residual evaluations (TimeOptions::freeze_switches_at and
/// freeze_limiter): live before the iterate it names, recorded at it, frozen after; live again
/// when the step ends (or throws).
class SwitchFreeze {
 public:
  SwitchFreeze(EulerSolver& s, int at, bool limiter) : s_(s), at_(at), limiter_(limiter) { set(0); }
  ~SwitchFreeze() { s_.set_switch_mode(SwitchMode::live); }
  SwitchFreeze(const SwitchFreeze&) = delete;
  SwitchFreeze& operator=(const SwitchFreeze&) = delete;
  /// Before the residual of inner iterate `it` (0: q^n).
  void set(int it) {
    s_.set_switch_mode(at_ < 0 || it < at_ ? SwitchMode::live
                       : it == at_         ? SwitchMode::record
                                           : SwitchMode::frozen,
                       limiter_);
  }
  /// Before the perturbed residuals of iterate `it` (a Jacobian by differences): the iterate's
  /// switches from the one recorded on, else live.
  void perturbations(int it) {
    if (at_ >= 0 && it >= at_) s_.set_switch_mode(SwitchMode::frozen, limiter_);
  }

 private:
  EulerSolver& s_;
  int at_;
  bool limiter_;
};
}  // namespace

double density_residual(const EulerSolver& s, const double* R) {
  const double* vol = s.mesh().cell_volume.data();
  std::vector<double> r2(sz(s.n_cells()));
  for (int c = 0; c < s.n_cells(); ++c) {
    const double r = R[StateLayout::at(c, 0)] / vol[c];
    r2[sz(c)] = r * r;
  }
  double res2 = 0;
  const long n = ordered_cell_sums(s, r2.data(), 1, &res2);
  return std::sqrt(res2 / static_cast<double>(n));
}

std::unique_ptr<TimeIntegrator> make_integrator(Integrator kind, InnerSolver inner) {
  switch (kind) {
    case Integrator::explicit_euler:
      return std::make_unique<ExplicitEulerIntegrator>();
    case Integrator::ssp_rk3:
      return std::make_unique<SspRk3Integrator>();
    case Integrator::crank_nicolson_rrk:
      if (inner == InnerSolver::lu_sgs) return std::make_unique<CrankNicolsonLuSgsIntegrator>();
      return std::make_unique<CrankNicolsonRrkIntegrator>();
  }
  return std::make_unique<SspRk3Integrator>();
}

StepInfo ExplicitEulerIntegrator::step(EulerSolver& s, const TimeOptions& opt) {
  size_work(s, R_, lambda_, dtc_);
  StepInfo info;
  const int nc = s.n_cells();
  const double t = s.time();
  s.place_grid(t, t);
  double* q = s.q().data();
  s.residual(q, R_.data(), lambda_.data());
  info.residual_evaluations = 1;
  const double dtg = explicit_step_size(s, opt, lambda_.data(), dtc_.data());
  info.dt = dtg;
  info.density_residual = density_residual(s, R_.data());
  const double* vol = s.mesh().cell_volume.data();
  const double* R = R_.data();
  const double* dtc = dtc_.data();
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(max : bad)
  for (int c = 0; c < nc; ++c) {
    const double k = dtc[c] / vol[c];
    double* qc = q + StateLayout::at(c, 0);
    for (int v = 0; v < kNv; ++v) qc[v] -= k * R[StateLayout::at(c, v)];
    if (!conserved_state_ok(qc)) bad = 1;
  }
  if (bad) s.check_state_or_throw(q);  // names the cell
  s.advance_clock(opt.local_time_step ? 0.0 : dtg);
  return info;
}

StepInfo SspRk3Integrator::step(EulerSolver& s, const TimeOptions& opt) {
  size_work(s, R_, lambda_, dtc_);
  StepInfo info;
  const int nc = s.n_cells();
  const double t = s.time();
  double* q = s.q().data();
  const double* q0 = s.step_start_state().data();
  s.place_grid(t, t);
  s.residual(q, R_.data(), lambda_.data());
  info.residual_evaluations = 1;
  const double dtg = explicit_step_size(s, opt, lambda_.data(), dtc_.data());
  info.dt = dtg;
  info.density_residual = density_residual(s, R_.data());
  // SSP-RK3 [Shu & Osher, J. Comput. Phys. 77 (1988) 439, Eq. (2.18)]; stage times t, t+dt, t+dt/2
  static constexpr double a[3] = {0.0, 0.75, 1.0 / 3.0};
  static constexpr double b[3] = {1.0, 0.25, 2.0 / 3.0};
  static constexpr double ct[3] = {0.0, 1.0, 0.5};
  const double stage_dt = opt.local_time_step ? 0.0 : dtg;
  const double* vol = s.mesh().cell_volume.data();
  const double* R = R_.data();
  const double* dtc = dtc_.data();
  for (int st = 0; st < 3; ++st) {
    if (st > 0) {
      const double ts = t + ct[st] * stage_dt;
      s.place_grid(ts, ts);
      s.residual(q, R_.data(), nullptr);
      ++info.residual_evaluations;
    }
    const double as = a[st], bs = b[st];
    int bad = 0;  // intermediate stages are checked by the next residual's primitives
#pragma omp parallel for schedule(static) reduction(max : bad)
    for (int c = 0; c < nc; ++c) {
      const double k = dtc[c] / vol[c];
      for (int v = 0; v < kNv; ++v) {
        const size_t i = StateLayout::at(c, v);
        q[i] = as * q0[i] + bs * (q[i] - k * R[i]);
      }
      if (!conserved_state_ok(q + StateLayout::at(c, 0))) bad = 1;
    }
    if (bad && st == 2) s.check_state_or_throw(q);  // names the cell
  }
  s.advance_clock(stage_dt);
  return info;
}

StepInfo CrankNicolsonRrkIntegrator::step(EulerSolver& s, const TimeOptions& opt) {
  // R*(q) = V (q - q^n)/dt + (R(q^n) + R(q))/2 ;  dq/dtau = -R*(q)/V   (physics-reference §2.5),
  // every R on the slab's mid-step configuration
  size_work(s, R_, lambda_, dtc_);
  StepInfo info;
  const int nc = s.n_cells();
  const size_t n5 = StateLayout::size(nc);
  double* q = s.q().data();
  const double* q0 = s.step_start_state().data();
  const double dt = crank_nicolson_start(s, opt, R_, lambda_, info);
  Rn_.assign(R_.begin(), R_.end());  // R(q^n)
  g1_.resize(n5);
  qt_.resize(n5);
  double* g1 = g1_.data();
  double* qt = qt_.data();
  double* R = R_.data();
  double* dtc = dtc_.data();
  const double* Rn = Rn_.data();
  const double* vol = s.mesh().cell_volume.data();
  double res0 = -1;
  // f(q) = -R*(q)/V times the local pseudo step: computes g = dtau f(q) from R = R(q)
  // (and, if r2 is non-null, the density component's (R*/V)^2 per cell into r2)
  r2_.resize(sz(nc));
  auto pseudo = [&](const double* qs, const double* Rs, double* g, double* r2) {
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc; ++c) {
      const double V = vol[c];
      const double dtau = dtc[c];
      for (int v = 0; v < kNv; ++v) {
        const size_t i = StateLayout::at(c, v);
        const double rs = V * (qs[i] - q0[i]) / dt + 0.5 * (Rn[i] + Rs[i]);
        if (v == 0 && r2) r2[c] = rs * rs / (V * V);
        g[i] = -dtau * rs / V;
      }
    }
  };
  for (int it = 0; it < opt.inner_max; ++it) {
    if (it > 0) {
      s.residual(q, R, lambda_.data());
      ++info.residual_evaluations;
    }
    // local pseudo time step from the explicit stability bound, reduced by the physical term
    // (dtau <= 2 dt keeps the rational update well scaled)
    double dtg = 0;
    s.explicit_dt(lambda_.data(), opt.inner_cfl, true, dtc, dtg);
    for (int c = 0; c < nc; ++c) dtc[c] = std::min(dtc[c], 2.0 * dt);
    pseudo(q, R, g1, r2_.data());
    // the stopping norm in cell order over the whole grid (all ranks): the same decision for
    // every thread and rank count
    double res2 = 0;
    const long n = ordered_cell_sums(s, r2_.data(), 1, &res2);
    const double res = std::sqrt(res2 / static_cast<double>(n));
    if (res0 < 0) res0 = res > 0 ? res : 1.0;
    info.residual_drop = res / res0;
    info.inner_iterations = it;
    if (it > 0 && (info.residual_drop < opt.inner_drop || res * dt < opt.inner_abs)) break;
      // stage 2 at q + c2 g1, c2 = 1/2 (Wambecq 1978; physics-reference §2.5)
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n5; ++i) qt[i] = q[i] + 0.5 * g1[i];
    s.residual(qt, R, nullptr);
    ++info.residual_evaluations;
    pseudo(qt, R, R, nullptr);  // R now holds g2
    const double* g2 = R;
    // q += [2 g1 (g1,g3) - g3 (g1,g1)] / (g3,g3), g3 = 2 g1 - g2, scalar products per cell,
    // weighted by the cell's scales at t^n (rho, rho c, rho c^2: unit-free); no update where g1 is
    // rounding noise against q (a uniform state: 0/0)
    const double gam = s.scheme().gamma;
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc; ++c) {
      double* qc = q + StateLayout::at(c, 0);
      double wn[kNv];
      cons_to_prim(q0 + StateLayout::at(c, 0), gam, wn);
      const double c2 = gam * wn[4] / wn[0];
      const double sr = 1.0 / (wn[0] * wn[0]), sm = sr / c2, se = sm / c2;
      const double W[kNv] = {sr, sm, sm, sm, se};
      double qq = 0;
      for (int v = 0; v < kNv; ++v) qq += W[v] * qc[v] * qc[v];
      double dq[kNv];
      rational_rk2_increment(g1 + StateLayout::at(c, 0), g2 + StateLayout::at(c, 0), kNv, dq,
                             kRrkNoise * kRrkNoise * qq, W);
      for (int v = 0; v < kNv; ++v) qc[v] += dq[v];
    }
    s.check_state_or_throw(q);
    info.inner_iterations = it + 1;
  }
  s.check_state_or_throw(q);
  s.advance_clock(dt);
  return info;
}

}  // namespace evtol::flow

namespace evtol::flow {

std::vector<std::int32_t> greedy_colouring(const mesh::TetMesh& mesh) {
  const std::int32_t nc = mesh.n_cells();
  std::vector<std::int32_t> colour(sz(nc), -1);
  for (std::int32_t c = 0; c < nc; ++c) {
    unsigned used = 0;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t nb = mesh.cell_nbr[4 * sz(c) + sz(k)];
      if (nb >= 0 && colour[sz(nb)] >= 0) used |= 1u << colour[sz(nb)];
    }
    int col = 0;
    while (used & (1u << col)) ++col;
    colour[sz(c)] = col;
  }
  return colour;
}

void CrankNicolsonLuSgsIntegrator::build_colours(const EulerSolver& s) {
  // a distributed run sweeps in the whole grid's colouring (and its colour count on every rank)
  const int nc = s.n_cells();
  int n_colours = 0;
  const std::int32_t* grid = s.reduction() ? s.reduction()->grid_colouring(n_colours) : nullptr;
  if (grid) {
    colour_.assign(grid, grid + nc);
  } else {
    colour_ = greedy_colouring(s.mesh());
    for (const std::int32_t c : colour_) n_colours = std::max(n_colours, c + 1);
  }
  colour_begin_.assign(sz(n_colours) + 1, 0);
  for (int c = 0; c < nc; ++c) ++colour_begin_[sz(colour_[sz(c)]) + 1];
  for (int k = 0; k < n_colours; ++k) colour_begin_[sz(k) + 1] += colour_begin_[sz(k)];
  colour_cells_.resize(sz(nc));
  std::vector<std::int32_t> fill(colour_begin_.begin(), colour_begin_.end() - 1);
  for (int c = 0; c < nc; ++c) colour_cells_[sz(fill[sz(colour_[sz(c)])]++)] = c;
}

void CrankNicolsonLuSgsIntegrator::build_roe_blocks(const EulerSolver& s, const double* q,
                                                    const double* wq, const double* rf,
                                                    double dt, double inv_cfl, const double* h) {
  // The CN Jacobian V/dt + (1/2) dR/dq of the first-order residual R_c = sum_f F(q_c, q_j) |S_f|
  // (out of c): diagonal block V/dt + Lambda/CFL_tau + (1/2) sum_f dF/dq_c |S|, off-diagonal
  // block (1/2) dF/dq_j |S| per face slot, dF/dq by forward differences of the residual's Roe
  // flux (entropy fix and low-Mach correction included) at the iterate, steps h per variable.
  // Boundary faces (walls, far field: their ghosts depend on q_c) keep the Rusanov splitting
  // (1/4)(A_c |S| + r_f) of the scalar sweeps.
  const GeometryView& g = s.geometry().view();
  const int nc = s.n_cells();
  const double gam = s.scheme().gamma;
  const RoeDissipation fix(s.scheme().entropy_fix, s.scheme().low_mach);
  blocks_.resize(sz(nc) * 4 * kBlock);
  dinv_.resize(sz(nc) * kBlock);
  float* off = blocks_.data();
  float* dinv = dinv_.data();
  const double* vol = g.cell_volume;
  int singular = -1;
  // stored in sweep order (position i of the colour-ordered cells), so that the sweeps stream
  // through the blocks
#pragma omp parallel for schedule(static) reduction(max : singular)
  for (int i = 0; i < nc; ++i) {
    const std::int32_t c = colour_cells_[sz(i)];
    double D[kBlock];
    double lam = 0;
    for (int k = 0; k < 4; ++k) lam += rf[g.cell_face[4 * static_cast<std::int64_t>(c) + k]];
    for (size_t e = 0; e < kBlock; ++e) D[e] = 0.0;
    for (int v = 0; v < kNv; ++v) D[v * kNv + v] = vol[c] / dt + lam * inv_cfl;
    const double* qc = q + StateLayout::at(c, 0);
    const double* wc = wq + StateLayout::at(c, 0);
    for (int k = 0; k < 4; ++k) {
      const std::int64_t ck = 4 * static_cast<std::int64_t>(c) + k;
      const std::int32_t nb = g.cell_nbr[ck];
      const SlotFace sf = slot_face(g, ck);
      const std::int32_t f = sf.f;
      const double m = sf.m, vg = sf.vg;
      const double* n = sf.n;
      if (nb < 0) {
        for (int e = 0; e < kNv; ++e) {  // column e: the product with the unit vector e
          double u[kNv] = {0, 0, 0, 0, 0}, au[kNv];
          u[e] = 1.0;
          flux_jacobian_product(wc, n, vg, gam, u, au);
          for (int v = 0; v < kNv; ++v)
            D[v * kNv + e] += 0.25 * (au[v] * m + (v == e ? rf[f] : 0.0));
        }
        continue;
      }
      const double* qj = q + StateLayout::at(nb, 0);
      const double* wj = wq + StateLayout::at(nb, 0);
      double F0[kNv], F1[kNv], qp[kNv], wp[kNv];
      roe_flux(wc, wj, n, vg, gam, fix, F0);
      float* B = off + (4 * sz(i) + sz(k)) * kBlock;
      for (int e = 0; e < kNv; ++e) {
        for (int v = 0; v < kNv; ++v) qp[v] = qc[v] + (v == e ? h[e] : 0.0);
        cons_to_prim(qp, gam, wp);
        roe_flux(wp, wj, n, vg, gam, fix, F1);
        for (int v = 0; v < kNv; ++v) D[v * kNv + e] += 0.5 * m * (F1[v] - F0[v]) / h[e];
        for (int v = 0; v < kNv; ++v) qp[v] = qj[v] + (v == e ? h[e] : 0.0);
        cons_to_prim(qp, gam, wp);
        roe_flux(wc, wp, n, vg, gam, fix, F1);
        for (int v = 0; v < kNv; ++v)
          B[v * kNv + e] = static_cast<float>(0.5 * m * (F1[v] - F0[v]) / h[e]);
      }
    }
    if (!invert5(D)) singular = std::max(singular, c);
    for (size_t e = 0; e < kBlock; ++e) dinv[sz(i) * kBlock + e] = static_cast<float>(D[e]);
  }
  if (singular >= 0)
    throw PhysicsError(
        "CN + LU-SGS: the Roe preconditioner's diagonal block of cell " + std::to_string(singular) +
        " is singular (krylov_preconditioner: rusanov does not need it)");
}

StepInfo CrankNicolsonLuSgsIntegrator::step(EulerSolver& s, const TimeOptions& opt) {
  // R*(q) = V (q - q^n)/dt + (R(q^n) + R(q))/2 (physics-reference §2.5); each inner iteration
  // solves (D + L) D^-1 (D + U) dq = -R*(q) [Jameson & Yoon 1987] and sets q += dq, with
  //   D_i = V_i/dt + Lambda_i/CFL_tau + (1/4) Lambda_i,  Lambda_i = sum_f r_f,
  //   (L, U)_ij dq_j = (1/4) [dF_j . S_ij - r_f dq_j]  (CN's 1/2 times the Rusanov split 1/2),
  // dF_j = F(q_j + dq_j) - F(q_j) the ALE flux change through face f out of cell i
  // [Sharov & Nakahashi, AIAA J. 36 (1998) 484]; "lower" = a neighbour of a lower colour.
  size_work(s, R_, lambda_, diag_);
  StepInfo info;
  const int nc = s.n_cells();
  if (colour_.size() != sz(nc)) build_colours(s);
  double* q = s.q().data();
  const double* q0 = s.step_start_state().data();
  SwitchFreeze freeze(s, opt.freeze_switches_at, opt.freeze_limiter);
  const double dt = crank_nicolson_start(s, opt, R_, lambda_, info);
  Rn_.assign(R_.begin(), R_.end());
  const size_t n5 = StateLayout::size(nc);
  dq_.resize(n5);
  const GeometryView& g = s.geometry().view();
  rf_.resize(sz(g.n_faces));
  const double gam = s.scheme().gamma;
  const double inv_cfl = opt.lusgs_cfl > 0 ? 1.0 / opt.lusgs_cfl : 0.0;
  double* R = R_.data();
  double* dq = dq_.data();
  double* diag = diag_.data();
  double* rf = rf_.data();
  const double* Rn = Rn_.data();
  const double* vol = g.cell_volume;
  const std::int32_t* col = colour_.data();
  const std::int32_t* cells = colour_cells_.data();
  const int n_colours = colours();
  double res0 = -1;
  // Newton-Krylov's per-variable scales, from q^n's means (fixed for the whole step).
  double sc[kNv] = {1.0, 1.0, 1.0, 1.0, 1.0};
  if (opt.krylov_dim > 0) {
    double rho = 0, p = 0;
    for (int c = 0; c < nc; ++c) {
      double w[kNv];
      cons_to_prim(q0 + StateLayout::at(c, 0), gam, w);
      rho += w[0];
      p += w[4];
    }
    rho /= nc;
    p /= nc;
    const double cs = std::sqrt(gam * p / rho);
    sc[0] = 1.0 / rho;
    sc[1] = sc[2] = sc[3] = 1.0 / (rho * cs);
    sc[4] = 1.0 / (rho * cs * cs);
  }
  for (int it = 0; it < opt.inner_max; ++it) {
    if (it > 0) {
      freeze.set(it);
      s.residual(q, R, nullptr);
      ++info.residual_evaluations;
    }
    // R* into R, and its density norm
    r2_.resize(sz(nc));
    double* r2 = r2_.data();
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc; ++c) {
      const double V = vol[c];
      for (int v = 0; v < kNv; ++v) {
        const size_t i = StateLayout::at(c, v);
        R[i] = V * (q[i] - q0[i]) / dt + 0.5 * (Rn[i] + R[i]);
      }
      const double r = R[StateLayout::at(c, 0)] / V;
      r2[c] = r * r;
    }
    double acc = 0;
    const long n_cells = ordered_cell_sums(s, r2, 1, &acc);  // cell order: any thread count
    const double res = std::sqrt(acc / static_cast<double>(n_cells));
    // The reference is the larger of the first two iterates' residuals: R*(q^n) = R(q^n)
    // measures how far the step has to go, except where q^n is a steady state of the residual
    // without the step's new sources (an impulsive start from still air: R_rho(q^n) = 0, the
    // momentum sources alone), where the first update's residual is the step's scale.
    if (it <= 1) res0 = std::max(res0, res);
    info.residual_drop = res0 > 0 ? res / res0 : 0.0;  // 0: q^n and its update are steady
    info.inner_iterations = it;
    if (it > 0 && (info.residual_drop < opt.inner_drop || res * dt < opt.inner_abs)) break;
    // the iterate's primitives, once: q stays fixed over this iteration's sweeps (one, or one
    // per Krylov vector), which read them for every neighbour
    wq_.resize(n5);
    double* wq = wq_.data();
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc; ++c)
      cons_to_prim(q + StateLayout::at(c, 0), gam, wq + StateLayout::at(c, 0));
      // spectral radii r_f = max over the face's cells of (|u.n - V_g| + c) |S|
#pragma omp parallel for schedule(static)
    for (int f = 0; f < g.n_faces; ++f) {
      const double* S = g.face_area + VectorLayout::at(f, 0);
      const double m = g.face_mag[f];
      auto radius = [&](std::int32_t c) {
        const double* w = wq + StateLayout::at(c, 0);
        return std::abs((w[1] * S[0] + w[2] * S[1] + w[3] * S[2]) / m - g.face_vg[f]) +
               std::sqrt(gam * w[4] / w[0]);
      };
      double r = radius(g.face_owner[f]);
      if (f < g.n_interior) r = std::max(r, radius(g.face_neighbour[f]));
      rf[f] = r * m;
    }
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc; ++c) {
      double lam = 0;
      for (int k = 0; k < 4; ++k) lam += rf[g.cell_face[4 * static_cast<std::int64_t>(c) + k]];
      diag[c] = vol[c] / dt + lam * (inv_cfl + 0.25);
    }
    const bool roe_pc =
        opt.krylov_dim > 0 && opt.krylov_preconditioner == KrylovPreconditioner::roe;
    if (roe_pc && it == 0) {
      double h[kNv];  // difference steps: 1e-7 of q^n's mean scales
      for (int v = 0; v < kNv; ++v) h[v] = 1e-7 / sc[v];
      build_roe_blocks(s, q, wq, rf, dt, inv_cfl, h);
    }
    const float* roe_off = blocks_.data();
    const float* roe_dinv = dinv_.data();
    // fn(k, ck, j) for every face neighbour j of cell c on the `lower` (or upper) colour side
    auto side_neighbours = [&](std::int32_t c, bool lower, auto&& fn) {
      const std::int32_t cc = col[c];
      for (int k = 0; k < 4; ++k) {
        const std::int64_t ck = 4 * static_cast<std::int64_t>(c) + k;
        const std::int32_t nb = g.cell_nbr[ck];
        if (nb < 0 || (lower ? col[nb] >= cc : col[nb] <= cc)) continue;
        fn(k, ck, nb);
      }
    };
    // the Roe blocks' products with dq_j over the `lower` (or upper) neighbours of cell c
    auto offdiag_roe = [&](std::int32_t c, std::int32_t i, bool lower, double* out) {
      for (int v = 0; v < kNv; ++v) out[v] = 0.0;
      side_neighbours(c, lower, [&](int k, std::int64_t, std::int32_t nb) {
        block_product(roe_off + (4 * sz(i) + sz(k)) * kBlock, dq + StateLayout::at(nb, 0), out);
      });
    };
    // sum over the neighbours j of cell c on the `lower` (or upper) side of (1/4)(dF_j - r dq_j);
    // dF_j the flux change F(q_j + dq_j) - F(q_j) (linear: the flux Jacobian's A_j dq_j)
    auto offdiag = [&](std::int32_t c, bool lower, bool linear, double* out) {
      for (int v = 0; v < kNv; ++v) out[v] = 0.0;
      side_neighbours(c, lower, [&](int, std::int64_t ck, std::int32_t nb) {
        const SlotFace sf = slot_face(g, ck);
        const std::int32_t f = sf.f;
        const double m = sf.m, vg = sf.vg;
        const double* n = sf.n;
        const double* qj = q + StateLayout::at(nb, 0);
        const double* dqj = dq + StateLayout::at(nb, 0);
        const double* w0 = wq + StateLayout::at(nb, 0);
        double dF[kNv];
        if (linear) {
          flux_jacobian_product(w0, n, vg, gam, dqj, dF);
        } else {
          double qn[kNv], w1[kNv], F0[kNv], F1[kNv];
          for (int v = 0; v < kNv; ++v) qn[v] = qj[v] + dqj[v];
          cons_to_prim(qn, gam, w1);
          physical_flux(w0, n, vg, gam, F0);
          physical_flux(w1, n, vg, gam, F1);
          for (int v = 0; v < kNv; ++v) dF[v] = F1[v] - F0[v];
        }
        for (int v = 0; v < kNv; ++v) out[v] += 0.25 * (dF[v] * m - rf[f] * dqj[v]);
      });
    };
    // distributed: the halo cells' updates of colour k are their owners' before colour k + 1
    const CellReduction* red = s.reduction();
    // dq = -[(D + L) D^-1 (D + U)]^-1 rhs: the forward sweep (D + L) dq* = -rhs, then the
    // backward sweep (D + U) dq = D dq*
    auto sweep = [&](const double* rhs, bool linear) {
      for (int k = 0; k < n_colours; ++k) {
        const std::int32_t b = colour_begin_[sz(k)], e = colour_begin_[sz(k) + 1];
#pragma omp parallel for schedule(static)
        for (std::int32_t i = b; i < e; ++i) {
          const std::int32_t c = cells[i];
          double o[kNv];
          if (roe_pc && linear) {
            offdiag_roe(c, i, true, o);
            double r[kNv], d[kNv] = {0, 0, 0, 0, 0};
            for (int v = 0; v < kNv; ++v) r[v] = -(rhs[StateLayout::at(c, v)] + o[v]);
            block_product(roe_dinv + sz(i) * kBlock, r, d);
            for (int v = 0; v < kNv; ++v) dq[StateLayout::at(c, v)] = d[v];
            continue;
          }
          offdiag(c, true, linear, o);
          const double id = 1.0 / diag[c];
          for (int v = 0; v < kNv; ++v)
            dq[StateLayout::at(c, v)] = -(rhs[StateLayout::at(c, v)] + o[v]) * id;
        }
        if (red) red->refresh_halo(dq, k);  // the colour's updated cells only
      }
      for (int k = n_colours - 1; k >= 0; --k) {
        const std::int32_t b = colour_begin_[sz(k)], e = colour_begin_[sz(k) + 1];
#pragma omp parallel for schedule(static)
        for (std::int32_t i = b; i < e; ++i) {
          const std::int32_t c = cells[i];
          double o[kNv];
          if (roe_pc && linear) {
            offdiag_roe(c, i, false, o);
            double d[kNv] = {0, 0, 0, 0, 0};
            block_product(roe_dinv + sz(i) * kBlock, o, d);
            for (int v = 0; v < kNv; ++v) dq[StateLayout::at(c, v)] -= d[v];
            continue;
          }
          offdiag(c, false, linear, o);
          const double id = 1.0 / diag[c];
          for (int v = 0; v < kNv; ++v) dq[StateLayout::at(c, v)] -= o[v] * id;
        }
        if (red) red->refresh_halo(dq, k);  // the colour's updated cells only
      }
    };
    if (opt.krylov_dim > 0) {
      // Jacobian-free Newton-Krylov [Knoll & Keyes, J. Comput. Phys. 193 (2004) 357]: the
      // Newton step J dq = -R*(q) of the CN residual, solved by GMRES(m) [Saad & Schultz, SIAM
      // J. Sci. Stat. Comput. 7 (1986) 856] right-preconditioned by one linear LU-SGS sweep pair
      // (the sweep above with dF = A dq); J v by a forward difference of R* (Knoll & Keyes §2.2).
      // Unknowns and equations are scaled per cell: dq by (rho, rho c, rho c, rho c, rho c^2) of
      // q^n's means, R* by the same and by the cell volume, so that GMRES minimises the norm of
      // R*/V the stopping criterion measures.
      if (red)  // its scalar products and scales are over the local cells
        throw std::invalid_argument(
            "CN + LU-SGS: the Newton-Krylov inner iterations (krylov) run serially only");
      freeze.perturbations(it);
      const int mk = opt.krylov_dim;
      kv_.resize(n5 * sz(mk + 1));
      kz_.resize(n5 * sz(mk));
      kq_.resize(n5);
      kr_.resize(n5);
      // x.y as fixed blocks of kDotBlock entries summed in parallel, then the blocks' sums in
      // block order: the same bits for any thread count (the blocks do not depend on it)
      constexpr size_t kDotBlock = 4096;
      const size_t n_blocks = (n5 + kDotBlock - 1) / kDotBlock;
      dot_parts_.resize(n_blocks);
      double* parts = dot_parts_.data();
      auto dot = [&](const double* x, const double* y) {
#pragma omp parallel for schedule(static)
        for (size_t b = 0; b < n_blocks; ++b) {
          const size_t e = std::min(n5, (b + 1) * kDotBlock);
          double d = 0;
          for (size_t i = b * kDotBlock; i < e; ++i) d += x[i] * y[i];
          parts[b] = d;
        }
        double d = 0;
        for (size_t b = 0; b < n_blocks; ++b) d += parts[b];
        return d;
      };
      double* Vb = kv_.data();
      double* Zb = kz_.data();
      double* qp = kq_.data();
      double* rp = kr_.data();
#pragma omp parallel for schedule(static)
      for (int c = 0; c < nc; ++c)
        for (int v = 0; v < kNv; ++v) {
          const size_t i = StateLayout::at(c, v);
          Vb[i] = -sc[v] * R[i] / vol[c];
        }
      const double beta = std::sqrt(dot(Vb, Vb));
      if (beta > 0) {
#pragma omp parallel for schedule(static)
        for (size_t k = 0; k < n5; ++k) Vb[k] /= beta;
      }
      std::vector<double> H(sz((mk + 1) * mk), 0.0), cs(sz(mk)), sn(sz(mk)), gv(sz(mk + 1), 0.0);
      auto h = [&](int i, int j) -> double& { return H[sz(i * mk + j)]; };
      gv[0] = beta;
      int nk = 0;
      for (int j = 0; j < mk && beta > 0; ++j) {
        double* vj = Vb + sz(j) * n5;
        double* zj = Zb + sz(j) * n5;
        double* wv = Vb + sz(j + 1) * n5;
        // z_j = S M^-1 (V S^-1 v_j): the sweep gives dq = -M^-1 rhs
#pragma omp parallel for schedule(static)
        for (int c = 0; c < nc; ++c)
          for (int v = 0; v < kNv; ++v) {
            const size_t i = StateLayout::at(c, v);
            rp[i] = -vol[c] * vj[i] / sc[v];
          }
        sweep(rp, true);
        double zmax = 0;  // a max: the same for any thread count
#pragma omp parallel for schedule(static) reduction(max : zmax)
        for (int c = 0; c < nc; ++c)
          for (int v = 0; v < kNv; ++v) {
            const size_t i = StateLayout::at(c, v);
            zj[i] = sc[v] * dq[i];
            zmax = std::max(zmax, std::abs(zj[i]));
          }
        // w = (S/V) J S^-1 z_j = (S/V) [R*(q + eps S^-1 z_j) - R*(q)] / eps, a relative
        // perturbation of 1e-7 of the largest scaled entry
        const double eps = zmax > 0 ? 1e-7 / zmax : 1.0;
#pragma omp parallel for schedule(static)
        for (int c = 0; c < nc; ++c)
          for (int v = 0; v < kNv; ++v) {
            const size_t i = StateLayout::at(c, v);
            qp[i] = q[i] + eps * zj[i] / sc[v];
          }
        s.residual(qp, rp, nullptr);
        ++info.residual_evaluations;
#pragma omp parallel for schedule(static)
        for (int c = 0; c < nc; ++c) {
          const double V = vol[c];
          for (int v = 0; v < kNv; ++v) {
            const size_t i = StateLayout::at(c, v);
            const double rs = V * (qp[i] - q0[i]) / dt + 0.5 * (Rn[i] + rp[i]);
            wv[i] = sc[v] * (rs - R[i]) / (eps * V);
          }
        }
        // modified Gram-Schmidt, then the Givens rotations of the Hessenberg column
        for (int i = 0; i <= j; ++i) {
          const double* vi = Vb + sz(i) * n5;
          h(i, j) = dot(wv, vi);
          const double hij = h(i, j);
#pragma omp parallel for schedule(static)
          for (size_t k = 0; k < n5; ++k) wv[k] -= hij * vi[k];
        }
        const double hn = std::sqrt(dot(wv, wv));
        h(j + 1, j) = hn;
        if (hn > 0) {
#pragma omp parallel for schedule(static)
          for (size_t k = 0; k < n5; ++k) wv[k] /= hn;
        }
        for (int i = 0; i < j; ++i) {
          const double a = h(i, j), b = h(i + 1, j);
          h(i, j) = cs[sz(i)] * a + sn[sz(i)] * b;
          h(i + 1, j) = -sn[sz(i)] * a + cs[sz(i)] * b;
        }
        const double a = h(j, j), b = h(j + 1, j), r = std::hypot(a, b);
        cs[sz(j)] = r > 0 ? a / r : 1.0;
        sn[sz(j)] = r > 0 ? b / r : 0.0;
        h(j, j) = r;
        h(j + 1, j) = 0.0;
        gv[sz(j + 1)] = -sn[sz(j)] * gv[sz(j)];
        gv[sz(j)] *= cs[sz(j)];
        nk = j + 1;
        if (std::abs(gv[sz(j + 1)]) <= opt.krylov_tol * beta || hn == 0) break;
      }
      info.krylov_iterations += nk;
      // y from the triangular system, dq = S^-1 sum_j y_j z_j
      std::vector<double> y(sz(nk), 0.0);
      for (int i = nk - 1; i >= 0; --i) {
        double t = gv[sz(i)];
        for (int k = i + 1; k < nk; ++k) t -= h(i, k) * y[sz(k)];
        y[sz(i)] = h(i, i) != 0 ? t / h(i, i) : 0.0;
      }
#pragma omp parallel for schedule(static)
      for (int c = 0; c < nc; ++c)
        for (int v = 0; v < kNv; ++v) {
          const size_t i = StateLayout::at(c, v);
          double d = 0;
          for (int k = 0; k < nk; ++k) d += y[sz(k)] * Zb[sz(k) * n5 + i];
          dq[i] = d / sc[v];
        }
    } else {
      sweep(R, false);
    }
    int bad = 0;
#pragma omp parallel for schedule(static) reduction(max : bad)
    for (int c = 0; c < nc; ++c) {
      double* qc = q + StateLayout::at(c, 0);
      for (int v = 0; v < kNv; ++v) qc[v] += dq[StateLayout::at(c, v)];
      if (!conserved_state_ok(qc)) bad = 1;
    }
    if (bad) s.check_state_or_throw(q);
    info.inner_iterations = it + 1;
  }
  s.check_state_or_throw(q);
  s.advance_clock(dt);
  return info;
}

}  // namespace evtol::flow
