// Validation of the ISO 2631-1 Wd / Wk weightings used by the smoothness evaluator:
// analog |W(f)| against the standard's tabulated one-third-octave values (physics-reference §1.3,
// nominal column), the digital cascade against the analog function, weighted RMS of pure sines,
// and the comfort classification against every label of the paper's Tables 3 and 4.
// The shared signal-processing headers live in metrics/common (plugin side, no engine dependency);
// the tests include them relative to the tests/ include directory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "../metrics/common/include/evtol/metrics_common/iso2631.hpp"

namespace {
using evtol::metrics::iso2631::Weighting;
namespace iso = evtol::metrics::iso2631;
namespace dsp = evtol::metrics::dsp;

struct Row {
  double f_nom, wk, wd;
};
// physics-reference §1.3, columns Wk(f_nom) and Wd(f_nom) (= ISO 2631-1:1997 Table 3 convention).
const std::vector<Row> kTable = {
    {0.1, 0.03121, 0.06242},  {0.125, 0.04862, 0.09728}, {0.16, 0.07901, 0.15823},
    {0.2, 0.12123, 0.24310},  {0.25, 0.18173, 0.36516},  {0.315, 0.26292, 0.52997},
    {0.4, 0.35208, 0.71317},  {0.5, 0.41825, 0.85282},   {0.63, 0.45867, 0.94386},
    {0.8, 0.47698, 0.99232},  {1.0, 0.48247, 1.01102},   {1.25, 0.48455, 1.00759},
    {1.6, 0.49425, 0.96837},  {2.0, 0.53141, 0.89024},   {2.5, 0.63052, 0.77595},
    {3.15, 0.80397, 0.64201}, {4.0, 0.96718, 0.51191},   {5.0, 1.03883, 0.40914},
    {6.3, 1.05438, 0.32312},  {8.0, 1.03637, 0.25313},   {10.0, 0.98841, 0.20171},
    {12.5, 0.90231, 0.16090}, {16.0, 0.76870, 0.12541},  {20.0, 0.63592, 0.10015},
    {25.0, 0.51272, 0.07996}, {31.5, 0.40475, 0.06324},  {40.0, 0.31440, 0.04940},
    {50.0, 0.24579, 0.03882}, {63.0, 0.18608, 0.02951},  {80.0, 0.13237, 0.02106},
    {100.0, 0.08873, 0.01414}, {125.0, 0.05404, 0.00863}, {160.0, 0.02847, 0.00455},
    {200.0, 0.01517, 0.00243}, {250.0, 0.00790, 0.00126}, {315.0, 0.00398, 0.00064},
    {400.0, 0.00195, 0.00031}};

TEST(IsoWeighting, AnalogMatchesTabulatedOneThirdOctaveValues) {
  double worst = 0.0;
  for (const Row& r : kTable) {
    const double wk = iso::analog_magnitude(Weighting::Wk, r.f_nom);
    const double wd = iso::analog_magnitude(Weighting::Wd, r.f_nom);
    std::printf("f=%8.3f Hz  |Wk|=%.5f (table %.5f)  |Wd|=%.5f (table %.5f)\n", r.f_nom, wk, r.wk,
                wd, r.wd);
    // Table entries are rounded to 5 decimals: relative tolerance 2 %, absolute 1e-5 for the tail.
    EXPECT_NEAR(wk, r.wk, std::max(0.02 * r.wk, 1e-5)) << "Wk at " << r.f_nom << " Hz";
    EXPECT_NEAR(wd, r.wd, std::max(0.02 * r.wd, 1e-5)) << "Wd at " << r.f_nom << " Hz";
    if (r.wk > 1e-3) worst = std::max(worst, std::abs(wk / r.wk - 1.0));
    if (r.wd > 1e-3) worst = std::max(worst, std::abs(wd / r.wd - 1.0));
  }
  std::printf("worst relative deviation from the table: %.3e\n", worst);
}

TEST(IsoWeighting, AnalogMatchesZetlabReferenceAt100RadPerSecond) {
  const double f = 100.0 / (2.0 * std::numbers::pi);
  EXPECT_NEAR(iso::analog_magnitude(Weighting::Wd, f), 0.126080, 5e-6);
  EXPECT_NEAR(iso::analog_magnitude(Weighting::Wk, f), 0.771818, 5e-6);
}

TEST(IsoWeighting, DigitalCascadeMatchesAnalogUpTo80HzAt1kHz) {
  const double fs = 1000.0;
  for (Weighting w : {Weighting::Wd, Weighting::Wk}) {
    const dsp::Cascade c = iso::digital(w, fs);
    ASSERT_EQ(c.sections.size(), w == Weighting::Wk ? 4u : 3u);
    double worst = 0.0;
    for (const Row& r : kTable) {
      if (r.f_nom > 80.0) continue;
      const double a = iso::analog_magnitude(w, r.f_nom);
      const double d = std::abs(c.response(r.f_nom, fs));
      const double err = d / a - 1.0;
      worst = std::max(worst, std::abs(err));
      // Pre-warped bilinear at 1 kHz: < 0.1 % to 16 Hz, < 0.5 % to 31.5 Hz, < 2 % to 80 Hz.
      const double tol = r.f_nom <= 16.0 ? 1e-3 : (r.f_nom <= 31.5 ? 5e-3 : 0.02);
      EXPECT_LT(std::abs(err), tol)
          << iso::name(w) << " at " << r.f_nom << " Hz";
    }
    std::printf("%s digital vs analog at fs=1 kHz, 0.1..80 Hz: worst %.3e\n", iso::name(w),
                worst);
  }
}

TEST(IsoWeighting, SteadyStateSineRmsEqualsMagnitudeOverSqrt2) {
  const double fs = 1000.0, A = 0.7;
  for (Weighting w : {Weighting::Wd, Weighting::Wk}) {
    const dsp::Cascade c = iso::digital(w, fs);
    for (double f : {0.5, 1.0, 4.0, 8.0, 16.0, 31.5}) {
      std::vector<double> x(static_cast<std::size_t>(40.0 * fs));
      for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = A * std::sin(2.0 * std::numbers::pi * f * static_cast<double>(i) / fs);
      const std::vector<double> y = c.filter(x);
      // Samples 20..40 s: start-up transient of the 0.4 Hz high-pass has decayed.
      const std::span<const double> tail(y.data() + y.size() / 2, y.size() / 2);
      const double got = dsp::rms(tail);
      const double want = iso::analog_magnitude(w, f) * A / std::numbers::sqrt2;
      std::printf("%s sine %5.1f Hz amplitude %.2f: weighted RMS %.6f, |W|A/sqrt2 %.6f\n",
                  iso::name(w), f, A, got, want);
      EXPECT_NEAR(got, want, 0.02 * want) << iso::name(w) << " at " << f << " Hz";
    }
  }
}

TEST(IsoWeighting, SteadyStateInitialisationGivesNoStartupTransient) {
  // A constant input (e.g. 1 g not removed) through a filter started at its steady state
  // must give zero output (the high-pass has zero DC gain), not the 8 m/s² spike of §1.4.
  const dsp::Cascade c = iso::digital(Weighting::Wk, 1000.0);
  const std::vector<double> x(2000, 9.80665);
  const std::vector<double> y = c.filter(x);
  double peak = 0.0;
  for (double v : y) peak = std::max(peak, std::abs(v));
  EXPECT_LT(peak, 1e-9);
}

TEST(IsoWeighting, RefusesSampleRateBelowBandEdgeRule) {
  try {
    (void)iso::digital(Weighting::Wd, 200.0);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 250 Hz"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("200"), std::string::npos) << e.what();
  }
}

TEST(ComfortClass, ReproducesEveryLabelOfPaperTables3And4) {
  struct Case {
    double a_v;
    const char* label;
  };
  const Case cases[] = {
      // Table 3 (Octorotor)
      {0.449, "A little uncomfortable"},
      {0.203, "Comfortable"},
      {0.116, "Comfortable"},
      {0.238, "Comfortable"},
      // Table 4 (Dodecarotor)
      {11.44, "Extremely uncomfortable"},
      {0.916, "Fairly uncomfortable"},
      {3.412, "Extremely uncomfortable"},
      {3.75, "Extremely uncomfortable"},
  };
  for (const Case& c : cases) EXPECT_EQ(iso::comfort_class(c.a_v), c.label) << c.a_v;
  // Band edges of the rule: upper bounds are exclusive.
  EXPECT_EQ(iso::comfort_class(0.315), "A little uncomfortable");
  EXPECT_EQ(iso::comfort_class(0.3149), "Comfortable");
  EXPECT_EQ(iso::comfort_class(1.6), "Very uncomfortable");
  EXPECT_EQ(iso::comfort_class(2.5), "Extremely uncomfortable");
}

TEST(ComfortClass, VectorSumReproducesPaperAv) {
  // Paper per-axis values (its x travel, y vertical, z lateral) with k = 1.4, 1.0, 1.4.
  EXPECT_NEAR(iso::vector_sum(0.285, 0.00707, 0.204, 1.4, 1.4, 1.0), 0.449, 0.001);
  EXPECT_NEAR(iso::vector_sum(0.248, 0.00323, 0.847, 1.4, 1.4, 1.0), 0.916, 0.001);
  EXPECT_NEAR(iso::vector_sum(0.245, 0.0077, 3.735, 1.4, 1.4, 1.0), 3.75, 0.001);
}

}  // namespace
