#include "app/study/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace fdvr::study {

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

double standard_deviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t lo = std::size_t(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

AnovaTable one_way_anova(const std::vector<std::vector<double>>& groups) {
  AnovaTable t;
  double sum = 0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    ++t.groups;
    t.n += int(g.size());
    for (double x : g) sum += x;
  }
  const double grand = t.n ? sum / t.n : 0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    const double m = mean(g);
    t.ss_between += double(g.size()) * (m - grand) * (m - grand);
    for (double x : g) t.ss_within += (x - m) * (x - m);
  }
  t.ss_total = t.ss_between + t.ss_within;
  t.df_between = t.groups - 1;
  t.df_within = t.n - t.groups;
  t.df_total = t.n - 1;
  if (t.groups < 2) {
    t.why_invalid = "fewer than two methods have values";
    return t;
  }
  if (t.df_within < 1) {
    t.why_invalid = "no error degrees of freedom (one value per method)";
    return t;
  }
  t.ms_between = t.ss_between / t.df_between;
  t.ms_within = t.ss_within / t.df_within;
  // Relative to the data's scale: sums of squares of identical values come out as rounding noise.
  const double scale = std::max(1.0, std::fabs(grand)) * std::max(1.0, std::fabs(grand)) * t.n;
  const double eps = 1e-12 * scale;
  if (t.ss_within <= eps) {
    if (t.ss_between <= eps) {
      t.why_invalid = "every value is the same";
      return t;
    }
    t.valid = true;
    t.f = std::numeric_limits<double>::infinity();
    t.p = 0;
    return t;
  }
  t.valid = true;
  t.f = t.ms_between / t.ms_within;
  boost::math::fisher_f_distribution<double> dist(t.df_between, t.df_within);
  t.p = boost::math::cdf(boost::math::complement(dist, t.f));
  return t;
}

std::vector<std::pair<int, int>> pairs_against(int reference, const std::vector<std::vector<double>>& groups) {
  std::vector<std::pair<int, int>> out;
  if (reference < 0 || reference >= int(groups.size()) || groups[reference].empty()) return out;
  for (int i = 0; i < int(groups.size()); ++i)
    if (i != reference && !groups[i].empty()) out.push_back({i, reference});
  return out;
}

std::vector<std::pair<int, int>> all_pairs(const std::vector<std::vector<double>>& groups) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < int(groups.size()); ++i)
    for (int j = i + 1; j < int(groups.size()); ++j)
      if (!groups[i].empty() && !groups[j].empty()) out.push_back({i, j});
  return out;
}

std::vector<Comparison> bonferroni(const std::vector<std::vector<double>>& groups, const AnovaTable& table,
                                   const std::vector<std::pair<int, int>>& pairs, double alpha) {
  std::vector<Comparison> out;
  if (pairs.empty() || table.df_within < 1) return out;
  const double m = double(pairs.size());
  boost::math::students_t_distribution<double> t_dist(table.df_within);
  const double t_crit = boost::math::quantile(t_dist, 1.0 - alpha / (2.0 * m));
  for (const auto& [a, b] : pairs) {
    Comparison c;
    c.a = a;
    c.b = b;
    c.difference = mean(groups[a]) - mean(groups[b]);
    const double se = std::sqrt(table.ms_within * (1.0 / double(groups[a].size()) + 1.0 / double(groups[b].size())));
    if (se > 0) {
      c.lower = c.difference - t_crit * se;
      c.upper = c.difference + t_crit * se;
      const double p_one = boost::math::cdf(boost::math::complement(t_dist, std::fabs(c.difference) / se));
      c.p_adjusted = std::min(1.0, m * 2.0 * p_one);
    } else {  // no spread at all: any difference is certain, none is nothing
      c.lower = c.upper = c.difference;
      c.p_adjusted = c.difference != 0 ? 0.0 : 1.0;
    }
    c.significant = c.p_adjusted < alpha;
    out.push_back(c);
  }
  return out;
}

}  // namespace fdvr::study
