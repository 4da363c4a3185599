// The statistics against published numbers (thesis figs. 5.9, 5.12, 5.16) and an independent computation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app/study/statistics.h"

namespace fdvr::study {
namespace {

// Groups x readers values whose between-group SS and within-group SS are exactly the given ones.
std::vector<std::vector<double>> data_with_sums_of_squares(int groups, int per_group, double ss_between,
                                                           double ss_within) {
  // Group mean offsets d_g (sum 0), scaled so that n * sum d_g^2 = ss_between.
  std::vector<double> d(groups);
  double sd = 0;
  for (int g = 0; g < groups; ++g) d[g] = g - (groups - 1) / 2.0, sd += d[g] * d[g];
  const double scale_b = std::sqrt(ss_between / (per_group * sd));
  // Within-group deviations e_i (sum 0), the same pattern in each group, scaled to ss_within in total.
  std::vector<double> e(per_group);
  double se = 0;
  for (int i = 0; i < per_group; ++i) e[i] = (i * 7 % per_group) - (per_group - 1) / 2.0, se += e[i] * e[i];
  const double scale_w = std::sqrt(ss_within / (groups * se));
  std::vector<std::vector<double>> out(groups);
  for (int g = 0; g < groups; ++g)
    for (int i = 0; i < per_group; ++i) out[g].push_back(10.0 + scale_b * d[g] + scale_w * e[i]);
  return out;
}

TEST(Anova, ReproducesThesisFigure5_9) {
  // Correct assessment: Columns SS 236 on 6 df, Error SS 335.455 on 70 df -> F 8.21, Prob>F 9.82612e-07.
  const auto groups = data_with_sums_of_squares(7, 11, 236.0, 335.455);
  const AnovaTable t = one_way_anova(groups);
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.ss_between, 236.0, 1e-9);
  EXPECT_NEAR(t.ss_within, 335.455, 1e-9);
  EXPECT_EQ(t.df_between, 6);
  EXPECT_EQ(t.df_within, 70);
  EXPECT_EQ(t.df_total, 76);
  EXPECT_NEAR(t.ms_between, 39.3333, 1e-4);
  EXPECT_NEAR(t.ms_within, 4.7922, 1e-4);
  EXPECT_NEAR(t.f, 8.21, 0.005);
  EXPECT_NEAR(t.p, 9.83e-07, 0.01e-07);
  EXPECT_NEAR(t.p, 9.82612e-07, 0.02e-07);  // the table's own digits (its SS are rounded)
}

TEST(Anova, ReproducesThesisFigures5_12And5_16) {
  const AnovaTable fp = one_way_anova(data_with_sums_of_squares(7, 11, 21.4545, 48.9091));
  EXPECT_NEAR(fp.f, 5.12, 0.005);
  EXPECT_NEAR(fp.p, 0.0002, 0.00005);
  const AnovaTable fn = one_way_anova(data_with_sums_of_squares(7, 11, 264.0, 342.364));
  EXPECT_NEAR(fn.f, 9.0, 0.005);
  EXPECT_NEAR(fn.p, 2.7788e-07, 0.002e-07);
}

TEST(Anova, DegenerateInputsGiveNoNaN) {
  EXPECT_FALSE(one_way_anova({{1, 2, 3}}).valid);                 // one group
  EXPECT_FALSE(one_way_anova({{1}, {2}}).valid);                  // no error df
  const AnovaTable same = one_way_anova({{2, 2}, {2, 2}});
  EXPECT_FALSE(same.valid);
  EXPECT_EQ(same.p, 1.0);
  const AnovaTable exact = one_way_anova({{1, 1}, {3, 3}});       // differ without spread
  EXPECT_TRUE(exact.valid);
  EXPECT_EQ(exact.p, 0.0);
  const AnovaTable with_empty = one_way_anova({{1, 2}, {}, {3, 5}});
  EXPECT_EQ(with_empty.groups, 2);
  EXPECT_EQ(with_empty.df_within, 2);
}

// Student t, computed here without Boost: Simpson's rule on the density, bisection for the quantile.
double t_pdf(double x, double nu) {
  return std::exp(std::lgamma((nu + 1) / 2) - std::lgamma(nu / 2)) / std::sqrt(nu * M_PI) *
         std::pow(1 + x * x / nu, -(nu + 1) / 2);
}
double t_cdf(double x, double nu) {
  const int n = 20000;
  const double h = x / n;
  double s = t_pdf(0, nu) + t_pdf(x, nu);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * t_pdf(i * h, nu);
  return 0.5 + s * h / 3;
}
double t_quantile(double p, double nu) {
  double lo = 0, hi = 50;
  for (int i = 0; i < 100; ++i) {
    const double mid = (lo + hi) / 2;
    (t_cdf(mid, nu) < p ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

TEST(Bonferroni, MatchesHandComputation) {
  // Printed tables: t(0.975, 6) = 2.4469, t(0.995, 70) = 2.6479: checks the hand-side t itself.
  ASSERT_NEAR(t_quantile(0.975, 6), 2.4469, 1e-4);
  ASSERT_NEAR(t_quantile(0.995, 70), 2.6479, 1e-4);

  // Means 2, 5, 8; each group's SS = 2, so SS_within = 6 on 6 df, MS_within = 1.
  const std::vector<std::vector<double>> g = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  const AnovaTable t = one_way_anova(g);
  ASSERT_NEAR(t.ms_within, 1.0, 1e-12);
  const double se = std::sqrt(1.0 * (1.0 / 3 + 1.0 / 3));

  // Family of all 3 pairs: t* = t^-1(1 - 0.05 / 6, 6).
  const double t_all = t_quantile(1 - 0.05 / 6, 6);
  const auto all = bonferroni(g, t, all_pairs(g), 0.05);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].a, 0);
  EXPECT_EQ(all[0].b, 1);
  EXPECT_NEAR(all[0].difference, -3.0, 1e-12);
  EXPECT_NEAR(all[0].lower, -3.0 - t_all * se, 1e-6);
  EXPECT_NEAR(all[0].upper, -3.0 + t_all * se, 1e-6);
  EXPECT_NEAR(all[0].p_adjusted, std::min(1.0, 3 * 2 * (1 - t_cdf(3.0 / se, 6))), 1e-6);
  EXPECT_NEAR(all[1].difference, -6.0, 1e-12);  // (0, 2)

  // Against the reference (group 0): m = 2, a narrower interval.
  const double t_ref = t_quantile(1 - 0.05 / 4, 6);
  const auto ref = bonferroni(g, t, pairs_against(0, g), 0.05);
  ASSERT_EQ(ref.size(), 2u);
  EXPECT_EQ(ref[0].a, 1);
  EXPECT_EQ(ref[0].b, 0);
  EXPECT_NEAR(ref[0].difference, 3.0, 1e-12);
  EXPECT_NEAR(ref[0].upper - ref[0].lower, 2 * t_ref * se, 1e-6);
  EXPECT_LT(t_ref, t_all);
  EXPECT_NEAR(ref[0].p_adjusted, 2 * 2 * (1 - t_cdf(3.0 / se, 6)), 1e-6);
  for (const auto& c : all) EXPECT_EQ(c.significant, c.lower > 0 || c.upper < 0);
}

TEST(Bonferroni, IntervalEdgeIsWhereAdjustedPEqualsAlpha) {
  // Invariant: a difference exactly at t* SE has adjusted p = alpha, so "interval excludes 0" == "p < alpha".
  std::vector<std::vector<double>> g = {{0, 1, 2, 3}, {0, 1, 2, 3}};
  const AnovaTable base = one_way_anova(g);
  const auto c0 = bonferroni(g, base, all_pairs(g), 0.05);
  const double half = (c0[0].upper - c0[0].lower) / 2;
  for (double& x : g[1]) x += half;
  const auto c1 = bonferroni(g, one_way_anova(g), all_pairs(g), 0.05);
  EXPECT_NEAR(c1[0].p_adjusted, 0.05, 1e-9);
}

TEST(Quantile, LinearInterpolation) {
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5}, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(standard_deviation({2, 4, 4, 4, 5, 5, 7, 9}), std::sqrt(32.0 / 7));
}

}  // namespace
}  // namespace fdvr::study
