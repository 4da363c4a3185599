// One-way ANOVA and Bonferroni-corrected pairwise comparisons (thesis 5.3), on Boost.Math distributions.
//
// ANOVA over k non-empty groups, N values: SS_between = sum_g n_g (mean_g - mean)^2 on k-1 df,
// SS_within = sum_g sum_i (x_gi - mean_g)^2 on N-k df, F = MS_between / MS_within, p = P(F_{k-1,N-k} > F).
//
// Pairwise comparison of groups a and b in a family of m comparisons (the t-based intervals that Matlab's
// multcompare gives with "bonferroni", which the thesis used):
//   d = mean_a - mean_b,  SE = sqrt(MS_within (1/n_a + 1/n_b)),  t* = t^{-1}_{N-k}(1 - alpha / (2 m)),
//   interval d +- t* SE,  adjusted p = min(1, m * 2 P(T_{N-k} > |d| / SE)),  significant iff p < alpha
//   (equivalently: the interval excludes 0).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace fdvr::study {

struct AnovaTable {
  bool valid = false;      // false: fewer than 2 groups, no error df, or every value equal
  std::string why_invalid;
  int groups = 0;          // non-empty groups
  int n = 0;
  double ss_between = 0, ss_within = 0, ss_total = 0;
  int df_between = 0, df_within = 0, df_total = 0;
  double ms_between = 0, ms_within = 0;
  double f = 0, p = 1;     // p = 1 when not valid; F = +inf (p = 0) when the groups differ without spread
};

AnovaTable one_way_anova(const std::vector<std::vector<double>>& groups);

struct Comparison {
  int a = 0, b = 0;        // group indices
  double difference = 0;   // mean_a - mean_b
  double lower = 0, upper = 0;
  double p_adjusted = 1;
  bool significant = false;
};

// Pairs (i, reference) for every other non-empty group i, in group order.
std::vector<std::pair<int, int>> pairs_against(int reference, const std::vector<std::vector<double>>& groups);
// All pairs (i, j), i < j, of non-empty groups.
std::vector<std::pair<int, int>> all_pairs(const std::vector<std::vector<double>>& groups);

// The family is `pairs`, so m = pairs.size(). Needs a valid table (or one with ms_within > 0).
std::vector<Comparison> bonferroni(const std::vector<std::vector<double>>& groups, const AnovaTable& table,
                                   const std::vector<std::pair<int, int>>& pairs, double alpha = 0.05);

double mean(const std::vector<double>& v);
double standard_deviation(const std::vector<double>& v);  // sample (n - 1)
// Linear-interpolated quantile (q in [0,1]) of the values, as gnuplot and Matlab's boxplot use for boxes.
double quantile(std::vector<double> v, double q);

}  // namespace fdvr::study
