#include "evtol/flow/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "evtol/core/error.hpp"
#include "evtol/flow/rrk.hpp"

namespace evtol::flow {

namespace {

using std::size_t;

inline size_t sz(std::int64_t i) { return static_cast<size_t>(i); }

/// Venkatakrishnan's limiter function with the SU2 code form (physics-reference §2.4):
/// phi = (d+^2 + 2 d+ d- + eps^2) / (d+^2 + d+ d- + 2 d-^2 + eps^2).
inline double venkat_phi(double dplus, double dminus, double eps2) {
  const double y = dplus * (dplus + dminus) + eps2;
  return (y + dplus * dminus) / (y + 2.0 * dminus * dminus);
}

}  // namespace

void set_num_threads(int n) { omp_set_num_threads(std::max(1, n)); }
int num_threads() { return omp_get_max_threads(); }

EulerSolver::EulerSolver(const mesh::TetMesh& mesh, SchemeOptions scheme, std::vector<BoundaryCondition> bcs)
    : mesh_(mesh), scheme_(scheme), bc_(std::move(bcs)) {
  nc_ = mesh.n_cells();
  nf_ = mesh.n_faces();
  ni_ = mesh.n_interior_faces;
  nb_ = mesh.n_boundary_faces();
  if (bc_.size() != mesh.boundary_names.size())
    throw ConfigError(SourceLocation{mesh.source, 0, 0}, "boundaries",
                      fmt::format("{} boundary conditions given for {} boundary tags", bc_.size(), mesh.boundary_names.size()));
  if (bc_.size() > 255) throw ConfigError(SourceLocation{mesh.source, 0, 0}, "boundaries", "more than 255 boundary tags");
  bface_bc_.resize(sz(nb_));
  for (int b = 0; b < nb_; ++b) bface_bc_[sz(b)] = static_cast<std::uint8_t>(mesh.boundary_face_tag[sz(b)]);

  face_mag_.resize(sz(nf_));
  for (int f = 0; f < nf_; ++f) {
    const double* a = &mesh.face_area[3 * sz(f)];
    const double m = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    face_mag_[sz(f)] = m;
  }
  vg_.assign(sz(nf_), 0.0);
  // Where a boundary face's ghost value sits for the gradient: for mirror conditions (slip wall,
  // symmetry) at the mirror image of the owner centroid, so that a field symmetric about the
  // wall is seen with the right tangential slope; for the others at the face centroid.
  ghost_x_.resize(3 * sz(nb_));
  for (int b = 0; b < nb_; ++b) {
    const int f = ni_ + b;
    const double* xf = &mesh.face_centroid[3 * sz(f)];
    const double* xc = &mesh.cell_centroid[3 * sz(mesh.face_owner[sz(f)])];
    const BcType t = bc_[bface_bc_[sz(b)]].type;
    double* g = &ghost_x_[3 * sz(b)];
    if (t == BcType::slip_wall || t == BcType::symmetry) {
      const double* S = &mesh.face_area[3 * sz(f)];
      const double m2 = S[0] * S[0] + S[1] * S[1] + S[2] * S[2];
      const double dn = ((xf[0] - xc[0]) * S[0] + (xf[1] - xc[1]) * S[1] + (xf[2] - xc[2]) * S[2]) / m2;
      for (int k = 0; k < 3; ++k) g[k] = xc[k] + 2.0 * dn * S[k];
    } else {
      for (int k = 0; k < 3; ++k) g[k] = xf[k];
    }
  }

  // least-squares normal matrices M = sum w d d^T, w = 1/|d|^2 (physics-reference §2.4), inverted once
  lsq_inv_.resize(6 * sz(nc_));
  cell_h3_.resize(sz(nc_));
  for (int c = 0; c < nc_; ++c) {
    const double* xc = &mesh.cell_centroid[3 * sz(c)];
    double M[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      const int nb = mesh.cell_nbr[4 * sz(c) + k];
      const double* xn = nb >= 0 ? &mesh.cell_centroid[3 * sz(nb)] : &ghost_x_[3 * sz(-nb - 1)];
      const double d[3] = {xn[0] - xc[0], xn[1] - xc[1], xn[2] - xc[2]};
      const double w = 1.0 / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      M[0] += w * d[0] * d[0];
      M[1] += w * d[0] * d[1];
      M[2] += w * d[0] * d[2];
      M[3] += w * d[1] * d[1];
      M[4] += w * d[1] * d[2];
      M[5] += w * d[2] * d[2];
    }
    // inverse of the symmetric 3x3 matrix by cofactors
    const double c00 = M[3] * M[5] - M[4] * M[4], c01 = M[2] * M[4] - M[1] * M[5], c02 = M[1] * M[4] - M[2] * M[3];
    const double det = M[0] * c00 + M[1] * c01 + M[2] * c02;
    if (!(std::abs(det) > 1e-12 * std::pow(M[0] + M[3] + M[5], 3)))
      throw ConfigError(SourceLocation{mesh.source, 0, 0}, "",
                        fmt::format("cell {} at ({:.6g},{:.6g},{:.6g}): least-squares gradient matrix is singular", c,
                                    xc[0], xc[1], xc[2]));
    const double id = 1.0 / det;
    double* inv = &lsq_inv_[6 * sz(c)];
    inv[0] = c00 * id;
    inv[1] = c01 * id;
    inv[2] = c02 * id;
    inv[3] = (M[0] * M[5] - M[2] * M[2]) * id;
    inv[4] = (M[1] * M[2] - M[0] * M[4]) * id;
    inv[5] = (M[0] * M[3] - M[1] * M[1]) * id;
    const double kh = scheme_.venkat_k * std::cbrt(mesh.cell_volume[sz(c)]);
    cell_h3_[sz(c)] = kh * kh * kh;
  }

  if (scheme_.gradient == Gradient::green_gauss) {
    // w_f = a w_owner + (1 - a) w_neighbour with a = d_n / (d_o + d_n), d the normal distance of
    // each centroid to the face plane: linear interpolation along the face normal.
    gg_owner_w_.resize(sz(ni_));
    for (int f = 0; f < ni_; ++f) {
      const double* S = &mesh.face_area[3 * sz(f)];
      const double* xf = &mesh.face_centroid[3 * sz(f)];
      const double* xo = &mesh.cell_centroid[3 * sz(mesh.face_owner[sz(f)])];
      const double* xn = &mesh.cell_centroid[3 * sz(mesh.face_neighbour[sz(f)])];
      const double dov =
          std::abs((xf[0] - xo[0]) * S[0] + (xf[1] - xo[1]) * S[1] + (xf[2] - xo[2]) * S[2]);
      const double dnv =
          std::abs((xf[0] - xn[0]) * S[0] + (xf[1] - xn[1]) * S[1] + (xf[2] - xn[2]) * S[2]);
      gg_owner_w_[sz(f)] = dov + dnv > 0 ? dnv / (dov + dnv) : 0.5;
    }
    if (scheme_.gg_corrections > 0) gg_tmp_.resize(15 * sz(nc_));
  }

  q_.assign(5 * sz(nc_), 0.0);
  w_.resize(5 * sz(nc_));
  wb_.resize(5 * sz(nb_));
  if (scheme_.order >= 2) {
    grad_.resize(15 * sz(nc_));
    psi_.resize(5 * sz(nc_));
  }
  flux_.resize(5 * sz(nf_));
  lambda_.resize(sz(nc_));
}

std::size_t EulerSolver::memory_bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(bface_bc_) + b(face_mag_) + b(ghost_x_) + b(lsq_inv_) + b(cell_h3_) + b(gg_owner_w_) +
         b(gg_tmp_) + b(vg_) + b(q_) + b(w_) + b(wb_) + b(grad_) + b(psi_) + b(flux_) + b(lambda_) +
         b(q0_) + b(r0_) + b(r1_) + b(rn_) + b(dtc_) + b(g1_);
}

std::vector<double> EulerSolver::primitive() const {
  std::vector<double> w(5 * sz(nc_));
  for (int c = 0; c < nc_; ++c) cons_to_prim(&q_[5 * sz(c)], scheme_.gamma, &w[5 * sz(c)]);
  return w;
}

void EulerSolver::check_state_or_throw(const double* q) const {
  int bad = std::numeric_limits<int>::max();
  const double g = scheme_.gamma;
#pragma omp parallel for schedule(static) reduction(min : bad)
  for (int c = 0; c < nc_; ++c) {
    double w[5];
    cons_to_prim(q + 5 * sz(c), g, w);
    if (!(w[0] > 0) || !(w[4] > 0) || !std::isfinite(w[1] + w[2] + w[3])) bad = std::min(bad, c);
  }
  if (bad == std::numeric_limits<int>::max()) return;
  const double* qc = q + 5 * sz(bad);
  double w[5];
  cons_to_prim(qc, g, w);
  const double* x = &mesh_.cell_centroid[3 * sz(bad)];
  throw PhysicsError(fmt::format(
      "broken flow state in cell {} (input cell {}) at x = ({:.6g}, {:.6g}, {:.6g}): rho = {:.6g}, "
      "u = ({:.6g}, {:.6g}, {:.6g}), p = {:.6g} (q = [{:.6g}, {:.6g}, {:.6g}, {:.6g}, {:.6g}])",
      bad, mesh_.cell_input_index[sz(bad)], x[0], x[1], x[2], w[0], w[1], w[2], w[3], w[4], qc[0], qc[1], qc[2], qc[3],
      qc[4]));
}

void EulerSolver::compute_primitives(const double* q) {
  int bad = 0;
  const double g = scheme_.gamma;
  double* __restrict w = w_.data();
#pragma omp parallel for schedule(static) reduction(max : bad)
  for (int c = 0; c < nc_; ++c) {
    cons_to_prim(q + 5 * sz(c), g, w + 5 * sz(c));
    const double* wc = w + 5 * sz(c);
    if (!(wc[0] > 0) || !(wc[4] > 0) || !std::isfinite(wc[1] + wc[2] + wc[3])) bad = 1;
  }
  if (bad) check_state_or_throw(q);
}

void EulerSolver::boundary_state(int b, const double* wi, double* wb) const {
  const int f = ni_ + b;
  const double* S = &mesh_.face_area[3 * sz(f)];
  const double im = 1.0 / face_mag_[sz(f)];
  const double n[3] = {S[0] * im, S[1] * im, S[2] * im};
  const double vg = vg_[sz(f)];
  const BoundaryCondition& bc = bc_[bface_bc_[sz(b)]];
  const double g = scheme_.gamma;
  switch (bc.type) {
    case BcType::slip_wall:
    case BcType::symmetry: {
      // mirror state: normal velocity relative to the face reversed
      const double un = wi[1] * n[0] + wi[2] * n[1] + wi[3] * n[2] - vg;
      wb[0] = wi[0];
      for (int k = 0; k < 3; ++k) wb[1 + k] = wi[1 + k] - 2.0 * un * n[k];
      wb[4] = wi[4];
      return;
    }
    case BcType::supersonic_inflow:
      wb[0] = bc.rho;
      for (int k = 0; k < 3; ++k) wb[1 + k] = bc.vel[k];
      wb[4] = bc.p;
      return;
    case BcType::supersonic_outflow:
      for (int k = 0; k < 5; ++k) wb[k] = wi[k];
      return;
    case BcType::subsonic_inflow:
      wb[0] = bc.rho;
      for (int k = 0; k < 3; ++k) wb[1 + k] = bc.vel[k];
      wb[4] = wi[4];
      return;
    case BcType::subsonic_outflow:
      for (int k = 0; k < 4; ++k) wb[k] = wi[k];
      wb[4] = bc.p;
      return;
    case BcType::farfield: {
      // Riemann invariants normal to the face, R+- = U +- 2c/(gamma-1) [Blazek, §8.5 (far-field BC)]
      const double ci = std::sqrt(g * wi[4] / wi[0]), cinf = std::sqrt(g * bc.p / bc.rho);
      const double Ui = wi[1] * n[0] + wi[2] * n[1] + wi[3] * n[2] - vg;
      const double Uinf = bc.vel[0] * n[0] + bc.vel[1] * n[1] + bc.vel[2] * n[2] - vg;
      if (std::abs(Uinf) >= cinf) {  // supersonic: all from outside on inflow, all from inside on outflow
        if (Uinf < 0) {
          wb[0] = bc.rho;
          for (int k = 0; k < 3; ++k) wb[1 + k] = bc.vel[k];
          wb[4] = bc.p;
        } else {
          for (int k = 0; k < 5; ++k) wb[k] = wi[k];
        }
        return;
      }
      const double Rp = Ui + 2.0 * ci / (g - 1.0), Rm = Uinf - 2.0 * cinf / (g - 1.0);
      const double Ub = 0.5 * (Rp + Rm), cb = 0.25 * (g - 1.0) * (Rp - Rm);
      const bool inflow = Ub < 0;
      const double* ws_vel = inflow ? bc.vel : wi + 1;
      const double s = inflow ? bc.p / std::pow(bc.rho, g) : wi[4] / std::pow(wi[0], g);  // entropy p/rho^gamma
      const double rb = std::pow(cb * cb / (g * s), 1.0 / (g - 1.0));
      const double un_side = ws_vel[0] * n[0] + ws_vel[1] * n[1] + ws_vel[2] * n[2];
      wb[0] = rb;
      for (int k = 0; k < 3; ++k) wb[1 + k] = ws_vel[k] + (Ub + vg - un_side) * n[k];
      wb[4] = rb * cb * cb / g;
      return;
    }
  }
}

void EulerSolver::least_squares_gradient(const double* w, const double* wb, double* grad) const {
  const double* xcell = mesh_.cell_centroid.data();
  const double* xghost = ghost_x_.data();
  const std::int32_t* nbr = mesh_.cell_nbr.data();
  const double* inv_all = lsq_inv_.data();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc_; ++c) {
    const double* xc = xcell + 3 * sz(c);
    const double* wc = w + 5 * sz(c);
    double r[5][3] = {};
    for (int k = 0; k < 4; ++k) {
      const int nb = nbr[4 * sz(c) + k];
      const double* xn;
      const double* wn;
      if (nb >= 0) {
        xn = xcell + 3 * sz(nb);
        wn = w + 5 * sz(nb);
      } else {
        xn = xghost + 3 * sz(-nb - 1);
        wn = wb + 5 * sz(-nb - 1);
      }
      const double d0 = xn[0] - xc[0], d1 = xn[1] - xc[1], d2 = xn[2] - xc[2];
      const double iw = 1.0 / (d0 * d0 + d1 * d1 + d2 * d2);
      for (int v = 0; v < 5; ++v) {
        const double dv = (wn[v] - wc[v]) * iw;
        r[v][0] += d0 * dv;
        r[v][1] += d1 * dv;
        r[v][2] += d2 * dv;
      }
    }
    const double* inv = inv_all + 6 * sz(c);
    double* g = grad + 15 * sz(c);
    for (int v = 0; v < 5; ++v) {
      g[3 * v + 0] = inv[0] * r[v][0] + inv[1] * r[v][1] + inv[2] * r[v][2];
      g[3 * v + 1] = inv[1] * r[v][0] + inv[3] * r[v][1] + inv[4] * r[v][2];
      g[3 * v + 2] = inv[2] * r[v][0] + inv[4] * r[v][1] + inv[5] * r[v][2];
    }
  }
}

void EulerSolver::green_gauss_gradient(const double* w, const double* wb, double* grad) const {
  // grad_c = (1/V_c) sum_f w_f S_f (outward S) [Blazek, CFD Principles and Applications, §5.3,
  // Green-Gauss approach]. Pass 0 takes w_f at x_p, where the centroid-centroid line crosses the
  // face plane: w_p = a w_o + (1 - a) w_n, exact for linear fields but at x_p, not at the face
  // centroid x_f, so the gradient is inconsistent on skewed cells (33 % error on a Kuhn grid).
  // Each further pass adds the skewness correction (grad_o + grad_n)/2 . (x_f - x_p) with the
  // previous pass's gradients [e.g. Mathur & Murthy, Numer. Heat Transfer B 31 (1997) 195].
  const std::int32_t* nbr = mesh_.cell_nbr.data();
  const std::int32_t* cface = mesh_.cell_face.data();
  const std::int8_t* csign = mesh_.cell_face_sign.data();
  const double* area = mesh_.face_area.data();
  const double* xface = mesh_.face_centroid.data();
  const double* xcell = mesh_.cell_centroid.data();
  const double* xghost = ghost_x_.data();
  const double* vol = mesh_.cell_volume.data();
  const double* aw = gg_owner_w_.data();
  const std::uint8_t* bbc = bface_bc_.data();
  const double* mag = face_mag_.data();
  const int passes = 1 + std::max(0, scheme_.gg_corrections);
  if (gg_owner_w_.size() != sz(ni_))
    throw std::logic_error("green_gauss_gradient needs SchemeOptions::gradient = green_gauss");
  if (passes > 1 && gg_tmp_.size() < 15 * sz(nc_)) gg_tmp_.resize(15 * sz(nc_));
  // the last pass writes grad; earlier ones alternate so that pass p reads what p-1 wrote
  double* bufs[2] = {grad, gg_tmp_.data()};
  for (int pass = 0; pass < passes; ++pass) {
    double* out = bufs[(passes - 1 - pass) % 2];
    const double* prev = pass > 0 ? bufs[(passes - pass) % 2] : nullptr;
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc_; ++c) {
      const double* wc = w + 5 * sz(c);
      const double* xc = xcell + 3 * sz(c);
      double gs[15] = {};
      for (int k = 0; k < 4; ++k) {
        const int nb = nbr[4 * sz(c) + k];
        const int f = cface[4 * sz(c) + k];
        const double s = csign[4 * sz(c) + k];
        const double* xf = xface + 3 * sz(f);
        double wf[5];
        if (nb >= 0) {
          const double a = s > 0 ? aw[f] : 1.0 - aw[f];  // this cell's weight
          const double* wn = w + 5 * sz(nb);
          for (int v = 0; v < 5; ++v) wf[v] = a * wc[v] + (1.0 - a) * wn[v];
          if (prev) {
            const double* xn = xcell + 3 * sz(nb);
            double r[3];
            for (int d = 0; d < 3; ++d) r[d] = xf[d] - (a * xc[d] + (1.0 - a) * xn[d]);
            const double* go = prev + 15 * sz(c);
            const double* gn = prev + 15 * sz(nb);
            for (int v = 0; v < 5; ++v)
              wf[v] +=
                  0.5 * ((go[3 * v] + gn[3 * v]) * r[0] + (go[3 * v + 1] + gn[3 * v + 1]) * r[1] +
                         (go[3 * v + 2] + gn[3 * v + 2]) * r[2]);
          }
        } else {
          const int b = -nb - 1;
          const double* wg = wb + 5 * sz(b);
          const BcType t = bc_[bbc[b]].type;
          if (t == BcType::slip_wall || t == BcType::symmetry) {
            // wall state (w + mirror(w))/2 at the foot of the normal x_p = (x_c + x_ghost)/2,
            // corrected to the face centroid with the wall-projected cell gradient
            for (int v = 0; v < 5; ++v) wf[v] = 0.5 * (wc[v] + wg[v]);
            if (prev) {
              const double* xg = xghost + 3 * sz(b);
              double r[3];
              for (int d = 0; d < 3; ++d) r[d] = xf[d] - 0.5 * (xc[d] + xg[d]);
              const double* gc = prev + 15 * sz(c);
              double dw[5];
              for (int v = 0; v < 5; ++v)
                dw[v] = gc[3 * v] * r[0] + gc[3 * v + 1] * r[1] + gc[3 * v + 2] * r[2];
              const double* S = area + 3 * sz(f);
              const double im = 1.0 / mag[f];
              const double dun = (dw[1] * S[0] + dw[2] * S[1] + dw[3] * S[2]) * im;
              dw[1] -= dun * S[0] * im;
              dw[2] -= dun * S[1] * im;
              dw[3] -= dun * S[2] * im;
              for (int v = 0; v < 5; ++v) wf[v] += dw[v];
            }
          } else {
            for (int v = 0; v < 5; ++v) wf[v] = wg[v];  // the ghost value sits at the face centroid
          }
        }
        const double* S = area + 3 * sz(f);
        for (int v = 0; v < 5; ++v) {
          const double ws = s * wf[v];
          gs[3 * v + 0] += ws * S[0];
          gs[3 * v + 1] += ws * S[1];
          gs[3 * v + 2] += ws * S[2];
        }
      }
      const double iv = 1.0 / vol[c];
      double* g = out + 15 * sz(c);
      for (int i = 0; i < 15; ++i) g[i] = gs[i] * iv;
    }
  }
}

void EulerSolver::gradient(const double* w, const double* wb, double* grad) const {
  if (scheme_.gradient == Gradient::green_gauss)
    green_gauss_gradient(w, wb, grad);
  else
    least_squares_gradient(w, wb, grad);
}

void EulerSolver::compute_limiter(const double* w, const double* wb, const double* grad, double* psi) const {
  const Limiter lim = scheme_.limiter;
  if (lim == Limiter::none) {
    std::fill(psi, psi + 5 * sz(nc_), 1.0);
    return;
  }
  const double* xcell = mesh_.cell_centroid.data();
  const double* xface = mesh_.face_centroid.data();
  const std::int32_t* nbr = mesh_.cell_nbr.data();
  const std::int32_t* cface = mesh_.cell_face.data();
  const double* h3 = cell_h3_.data();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc_; ++c) {
    const double* wc = w + 5 * sz(c);
    double wmin[5], wmax[5];
    for (int v = 0; v < 5; ++v) wmin[v] = wmax[v] = wc[v];
    for (int k = 0; k < 4; ++k) {
      const int nb = nbr[4 * sz(c) + k];
      const double* wn = nb >= 0 ? w + 5 * sz(nb) : wb + 5 * sz(-nb - 1);
      for (int v = 0; v < 5; ++v) {
        wmin[v] = std::min(wmin[v], wn[v]);
        wmax[v] = std::max(wmax[v], wn[v]);
      }
    }
    const double* xc = xcell + 3 * sz(c);
    const double* g = grad + 15 * sz(c);
    double p[5] = {1, 1, 1, 1, 1};
    const double eps2 = h3[c];
    for (int k = 0; k < 4; ++k) {
      const double* xf = xface + 3 * sz(cface[4 * sz(c) + k]);
      const double d0 = xf[0] - xc[0], d1 = xf[1] - xc[1], d2 = xf[2] - xc[2];
      for (int v = 0; v < 5; ++v) {
        const double dm = g[3 * v] * d0 + g[3 * v + 1] * d1 + g[3 * v + 2] * d2;  // unlimited increment
        if (dm == 0.0) continue;
        const double dp = dm > 0 ? wmax[v] - wc[v] : wmin[v] - wc[v];
        double phi;
        if (lim == Limiter::barth_jespersen) phi = std::min(1.0, dp / dm);  // Barth & Jespersen, AIAA 89-0366
        else phi = venkat_phi(dp, dm, eps2);                                 // Venkatakrishnan, AIAA 93-0880
        p[v] = std::min(p[v], phi);
      }
    }
    for (int v = 0; v < 5; ++v) psi[5 * sz(c) + v] = std::max(0.0, p[v]);
  }
}

void EulerSolver::residual(const double* q, double* R, double* lambda) {
  compute_primitives(q);
  const double* __restrict w = w_.data();
  double* __restrict wb = wb_.data();
  const int ni = ni_, nb = nb_;
  const std::int32_t* owner = mesh_.face_owner.data();
  const std::int32_t* neigh = mesh_.face_neighbour.data();
  // first-order ghost states for the gradients / limiter
#pragma omp parallel for schedule(static)
  for (int b = 0; b < nb; ++b) boundary_state(b, w + 5 * sz(owner[ni + b]), wb + 5 * sz(b));
  const bool second = scheme_.order >= 2;
  if (second) {
    gradient(w, wb, grad_.data());
    compute_limiter(w, wb, grad_.data(), psi_.data());
  }
  const double* __restrict grad = second ? grad_.data() : nullptr;
  const double* __restrict psi = second ? psi_.data() : nullptr;
  const double* __restrict xcell = mesh_.cell_centroid.data();
  const double* __restrict xface = mesh_.face_centroid.data();
  const double* __restrict area = mesh_.face_area.data();
  const double* __restrict mag = face_mag_.data();
  const double* __restrict vg = vg_.data();
  double* __restrict flux = flux_.data();
  const double gamma = scheme_.gamma;
  const EntropyFix fix = scheme_.entropy_fix;

  // MUSCL face state w_f = w_c + psi_c grad_c . (x_f - x_c) [Barth & Jespersen 1989]; falls back to
  // the cell value if the reconstruction is not positive.
  auto reconstruct = [&](int c, const double* xf, double* out) {
    const double* wc = w + 5 * sz(c);
    if (!second) {
      for (int v = 0; v < 5; ++v) out[v] = wc[v];
      return;
    }
    const double* xc = xcell + 3 * sz(c);
    const double d0 = xf[0] - xc[0], d1 = xf[1] - xc[1], d2 = xf[2] - xc[2];
    const double* g = grad + 15 * sz(c);
    const double* ps = psi + 5 * sz(c);
    for (int v = 0; v < 5; ++v) out[v] = wc[v] + ps[v] * (g[3 * v] * d0 + g[3 * v + 1] * d1 + g[3 * v + 2] * d2);
    if (!(out[0] > 0) || !(out[4] > 0))
      for (int v = 0; v < 5; ++v) out[v] = wc[v];
  };

#pragma omp parallel for schedule(static)
  for (int f = 0; f < ni; ++f) {
    const double* xf = xface + 3 * sz(f);
    double wl[5], wr[5], F[5];
    reconstruct(owner[f], xf, wl);
    reconstruct(neigh[f], xf, wr);
    const double m = mag[f], im = 1.0 / m;
    const double* S = area + 3 * sz(f);
    const double n[3] = {S[0] * im, S[1] * im, S[2] * im};
    roe_flux(wl, wr, n, vg[f], gamma, fix, F);
    for (int v = 0; v < 5; ++v) flux[5 * sz(f) + v] = F[v] * m;
  }
#pragma omp parallel for schedule(static)
  for (int b = 0; b < nb; ++b) {
    const int f = ni + b;
    double wl[5], wg[5], F[5];
    reconstruct(owner[f], xface + 3 * sz(f), wl);
    boundary_state(b, wl, wg);
    const double m = mag[f], im = 1.0 / m;
    const double* S = area + 3 * sz(f);
    const double n[3] = {S[0] * im, S[1] * im, S[2] * im};
    roe_flux(wl, wg, n, vg[f], gamma, fix, F);
    for (int v = 0; v < 5; ++v) flux[5 * sz(f) + v] = F[v] * m;
  }
  // gather: each cell sums its own four faces (no write conflicts)
  const std::int32_t* cface = mesh_.cell_face.data();
  const std::int8_t* csign = mesh_.cell_face_sign.data();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc_; ++c) {
    double r[5] = {0, 0, 0, 0, 0};
    double lam = 0;
    const double* wc = w + 5 * sz(c);
    const double cs = std::sqrt(gamma * wc[4] / wc[0]);
    for (int k = 0; k < 4; ++k) {
      const int f = cface[4 * sz(c) + k];
      const double s = csign[4 * sz(c) + k];
      const double* F = flux + 5 * sz(f);
      for (int v = 0; v < 5; ++v) r[v] += s * F[v];
      const double* Sf = area + 3 * sz(f);
      lam += std::abs(wc[1] * Sf[0] + wc[2] * Sf[1] + wc[3] * Sf[2] - vg[f] * mag[f]) + cs * mag[f];
    }
    for (int v = 0; v < 5; ++v) R[5 * sz(c) + v] = r[v];
    if (lambda) lambda[c] = lam;
  }
}

void EulerSolver::explicit_dt(const double* lambda, double cfl, bool local, double* dt_cell,
                              double& dt_global, double max_ratio) const {
  // dt_c = CFL V_c / sum_f (|U| + c) S_f  [Blazek, CFD Principles and Applications, Eq. (6.18)]
  double dmin = std::numeric_limits<double>::max();
  const double* vol = mesh_.cell_volume.data();
#pragma omp parallel for schedule(static) reduction(min : dmin)
  for (int c = 0; c < nc_; ++c) {
    const double d = cfl * vol[c] / lambda[c];
    if (dt_cell) dt_cell[c] = d;
    dmin = std::min(dmin, d);
  }
  dt_global = dmin;
  if (dt_cell && !local) std::fill(dt_cell, dt_cell + nc_, dmin);
  if (dt_cell && local && max_ratio > 0) {
    const double cap = max_ratio * dmin;
#pragma omp parallel for schedule(static)
    for (int c = 0; c < nc_; ++c) dt_cell[c] = std::min(dt_cell[c], cap);
  }
}

double EulerSolver::stable_dt(double cfl) {
  r0_.resize(5 * sz(nc_));
  residual(q_.data(), r0_.data(), lambda_.data());
  double d = 0;
  explicit_dt(lambda_.data(), cfl, false, nullptr, d);
  return d;
}

Totals EulerSolver::totals() const {
  Totals t;
  for (int c = 0; c < nc_; ++c) {
    const double v = mesh_.cell_volume[sz(c)];
    const double* qc = &q_[5 * sz(c)];
    t.mass += qc[0] * v;
    for (int k = 0; k < 3; ++k) t.momentum[k] += qc[1 + k] * v;
    t.energy += qc[4] * v;
  }
  return t;
}

StepInfo EulerSolver::step(const TimeOptions& opt) {
  StepInfo info;
  const size_t n5 = 5 * sz(nc_);
  q0_.resize(n5);
  r0_.resize(n5);
  dtc_.resize(sz(nc_));
  std::copy(q_.begin(), q_.end(), q0_.begin());
  const double* vol = mesh_.cell_volume.data();
  double* q = q_.data();
  const double* q0 = q0_.data();
  double* R = r0_.data();
  double* dtc = dtc_.data();
  try {
    residual(q, R, lambda_.data());
    ++info.residual_evaluations;
    double dtg = 0;
    if (opt.integrator != Integrator::crank_nicolson_rrk) {
      explicit_dt(lambda_.data(), opt.cfl, opt.local_time_step, dtc, dtg, opt.local_dt_max_ratio);
      if (opt.dt > 0 && !opt.local_time_step) {
        dtg = opt.dt;
        std::fill(dtc, dtc + nc_, dtg);
      }
      info.dt = dtg;
      double res2 = 0;
      for (int c = 0; c < nc_; ++c) res2 += R[5 * sz(c)] * R[5 * sz(c)] / (vol[c] * vol[c]);
      info.density_residual = std::sqrt(res2 / nc_);
      if (opt.integrator == Integrator::explicit_euler) {
#pragma omp parallel for schedule(static)
        for (int c = 0; c < nc_; ++c)
          for (int v = 0; v < 5; ++v) q[5 * sz(c) + v] -= dtc[c] / vol[c] * R[5 * sz(c) + v];
      } else {
        // SSP-RK3 [Shu & Osher, J. Comput. Phys. 77 (1988) 439, Eq. (2.18)]
        static constexpr double a[3] = {0.0, 0.75, 1.0 / 3.0};
        static constexpr double b[3] = {1.0, 0.25, 2.0 / 3.0};
        for (int s = 0; s < 3; ++s) {
          if (s > 0) {
            residual(q, R, nullptr);
            ++info.residual_evaluations;
          }
#pragma omp parallel for schedule(static)
          for (int c = 0; c < nc_; ++c)
            for (int v = 0; v < 5; ++v) {
              const size_t i = 5 * sz(c) + v;
              q[i] = a[s] * q0[i] + b[s] * (q[i] - dtc[c] / vol[c] * R[i]);
            }
        }
      }
      check_state_or_throw(q);
      time_ += opt.local_time_step ? 0.0 : dtg;
      ++step_;
      return info;
    }

    // ---- Crank-Nicolson + dual time stepping with 2-stage rational Runge-Kutta ----
    // R*(q) = V (q - q^n)/dt + (R(q^n) + R(q))/2 ;  dq/dtau = -R*(q)/V   (physics-reference §2.5)
    explicit_dt(lambda_.data(), opt.cfl, false, nullptr, dtg);
    const double dt = opt.dt > 0 ? opt.dt : dtg;
    info.dt = dt;
    rn_.assign(R, R + n5);  // R(q^n)
    g1_.resize(n5);
    r1_.resize(n5);
    double* g1 = g1_.data();
    double* qt = r1_.data();
    const double* Rn = rn_.data();
    double res0 = -1;
    // f(q) = -R*(q)/V times the local pseudo step: computes g = dtau f(q) from R = R(q)
    auto pseudo = [&](const double* qs, const double* Rs, double* g, double& res2) {
      double acc = 0;
#pragma omp parallel for schedule(static) reduction(+ : acc)
      for (int c = 0; c < nc_; ++c) {
        const double V = vol[c];
        const double dtau = dtc[c];
        for (int v = 0; v < 5; ++v) {
          const size_t i = 5 * sz(c) + v;
          const double rs = V * (qs[i] - q0[i]) / dt + 0.5 * (Rn[i] + Rs[i]);
          if (v == 0) acc += rs * rs / (V * V);
          g[i] = -dtau * rs / V;
        }
      }
      res2 = acc;
    };
    for (int it = 0; it < opt.inner_max; ++it) {
      if (it > 0) {
        residual(q, R, lambda_.data());
        ++info.residual_evaluations;
      }
      // local pseudo time step from the explicit stability bound, reduced by the physical term
      // (dtau <= 2 dt keeps the rational update well scaled)
      explicit_dt(lambda_.data(), opt.inner_cfl, true, dtc, dtg);
      for (int c = 0; c < nc_; ++c) dtc[c] = std::min(dtc[c], 2.0 * dt);
      double res2 = 0;
      pseudo(q, R, g1, res2);
      const double res = std::sqrt(res2 / nc_);
      if (res0 < 0) res0 = res > 0 ? res : 1.0;
      info.residual_drop = res / res0;
      info.inner_iterations = it;
      if (it > 0 && info.residual_drop < opt.inner_drop) break;
      // stage 2 at q + c2 g1, c2 = 1/2 (Wambecq 1978; physics-reference §2.5)
#pragma omp parallel for schedule(static)
      for (size_t i = 0; i < n5; ++i) qt[i] = q[i] + 0.5 * g1[i];
      residual(qt, R, nullptr);
      ++info.residual_evaluations;
      double dummy = 0;
      pseudo(qt, R, R, dummy);  // R now holds g2
      const double* g2 = R;
      // q += [2 g1 (g1,g3) - g3 (g1,g1)] / (g3,g3), g3 = 2 g1 - g2, scalar products per cell
#pragma omp parallel for schedule(static)
      for (int c = 0; c < nc_; ++c) {
        double dq[5];
        rational_rk2_increment(g1 + 5 * sz(c), g2 + 5 * sz(c), 5, dq);
        for (int v = 0; v < 5; ++v) q[5 * sz(c) + v] += dq[v];
      }
      check_state_or_throw(q);
      info.inner_iterations = it + 1;
    }
    check_state_or_throw(q);
    time_ += dt;
    ++step_;
    return info;
  } catch (const PhysicsError& e) {
    std::copy(q0_.begin(), q0_.end(), q_.begin());
    throw PhysicsError(fmt::format("t = {:.6g}, step {}: {}", time_, step_ + 1, e.what()));
  }
}

}  // namespace evtol::flow
