#pragma once
// Exact reference solutions for the validation cases.
#include <array>

namespace evtol::flow {

/// Exact solution of the 1-D Riemann problem for an ideal gas [Toro, Riemann Solvers and
/// Numerical Methods for Fluid Dynamics, 3rd ed., ch. 4: Newton iteration on p*, Eqs. (4.5)-(4.9),
/// sampling per §4.5]. States are (rho, u, p).
class ExactRiemann {
 public:
  ExactRiemann(std::array<double, 3> left, std::array<double, 3> right, double gamma = 1.4);
  /// (rho, u, p) at similarity coordinate s = (x - x0)/t.
  [[nodiscard]] std::array<double, 3> sample(double s) const;
  [[nodiscard]] double p_star() const { return p_star_; }
  [[nodiscard]] double u_star() const { return u_star_; }

 private:
  std::array<double, 3> l_, r_;
  double g_, cl_, cr_, p_star_ = 0, u_star_ = 0;
};

/// Isentropic vortex of Shu (ICASE 97-65), physics-reference §7.2: mean (rho, u, v, p) =
/// (1, u0, v0, 1), strength beta, centre (xc, yc) at t = 0, advected with (u0, v0).
struct IsentropicVortex {
  double beta = 5.0, u0 = 1.0, v0 = 1.0, xc = 5.0, yc = 5.0, gamma = 1.4;
  /// Primitive state (rho, u, v, w, p) at (x, y) and time t (unbounded domain).
  void primitive(double x, double y, double t, double* w) const;
};

}  // namespace evtol::flow
