#pragma once
// Two-stage rational Runge-Kutta update [Wambecq, Computing 20 (1978) 333; physics-reference §2.5]:
//   g1 = dtau f(q), g2 = dtau f(q + g1/2), g3 = 2 g1 - g2,
//   q_new = q + [2 g1 (g1,g3) - g3 (g1,g1)] / (g3,g3)
// with (a,b) the Euclidean scalar product over the n components of one cell.
namespace evtol::flow {

/// Writes the increment q_new - q into dq (n components). If (g3,g3) vanishes the update falls
/// back to the explicit Euler increment g1.
inline void rational_rk2_increment(const double* g1, const double* g2, int n, double* dq) {
  double g11 = 0, g13 = 0, g33 = 0;
  for (int v = 0; v < n; ++v) {
    const double g3 = 2.0 * g1[v] - g2[v];
    g11 += g1[v] * g1[v];
    g13 += g1[v] * g3;
    g33 += g3 * g3;
  }
  if (!(g33 > 1e-300)) {
    for (int v = 0; v < n; ++v) dq[v] = g1[v];
    return;
  }
  const double i33 = 1.0 / g33;
  for (int v = 0; v < n; ++v) dq[v] = (2.0 * g1[v] * g13 - (2.0 * g1[v] - g2[v]) * g11) * i33;
}

}  // namespace evtol::flow
