#include "app/study/report.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "platform/error.h"
#include "platform/os/atomic_file.h"

namespace fdvr::study {
namespace {

std::string num(double v, int digits = 6) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

void make_dir(const std::string& dir) {
  if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST)
    throw InputError(dir + ": cannot create the output folder: " + std::strerror(errno));
}

void write_file(const std::string& path, const std::string& text) { write_file_atomic(path, text, "the report"); }

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The comparison of method i with the reference, as "method minus reference".
const Comparison* find_vs(const std::vector<Comparison>& cs, int i, int ref, double& diff, double& lo, double& hi) {
  for (const Comparison& c : cs) {
    if (c.a == i && c.b == ref) {
      diff = c.difference, lo = c.lower, hi = c.upper;
      return &c;
    }
    if (c.a == ref && c.b == i) {
      diff = -c.difference, lo = -c.upper, hi = -c.lower;
      return &c;
    }
  }
  return nullptr;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

const char* verdict_word(Verdict v) {
  switch (v) {
    case Verdict::Better: return "better";
    case Verdict::Worse: return "worse";
    case Verdict::NoDifference: return "no difference";
    case Verdict::NotTested: return "not tested";
  }
  return "?";
}

const char* unit_label(const MeasureResult& r, ContinuousUnit unit) {
  if (r.data.info.is_count) return "count per reader";
  if (r.data.info.id == MeasureId::NormalizedDistance)
    return unit == ContinuousUnit::Trial ? "distance / tolerance radius, per click" : "mean distance / tolerance radius, per reader";
  return unit == ContinuousUnit::Trial ? "seconds, per trial" : "mean seconds, per reader";
}

}  // namespace

const char* symbol(Verdict v) {
  switch (v) {
    case Verdict::Better: return "✓";
    case Verdict::Worse: return "✗";
    case Verdict::NoDifference: return "●";
    case Verdict::NotTested: return "–";
  }
  return "?";
}

Analysis analyse(const std::vector<TrialRecord>& trials, const AnalysisOptions& options) {
  Analysis a;
  a.options = options;
  a.trials = int(trials.size());
  std::set<std::string> readers;
  std::map<std::string, int> per_reader;
  for (const auto& t : trials) readers.insert(t.reader), ++per_reader[t.reader];
  a.readers = int(readers.size());
  for (const auto& [id, n] : per_reader) {
    a.simulated_readers += id.rfind("sim-", 0) == 0;  // not yet pseudonymized (tests, in-memory sessions)
    a.fewest_cases = a.fewest_cases == 0 ? n : std::min(a.fewest_cases, n);
    a.most_cases = std::max(a.most_cases, n);
  }
  a.simulated_readers = std::max(a.simulated_readers, options.simulated_readers);
  a.methods = ordered_methods(trials);
  for (MeasureData& d : compute_measures(trials, options.unit)) {
    MeasureResult r;
    r.data = std::move(d);
    r.anova = one_way_anova(r.data.values);
    for (std::size_t i = 0; i < r.data.methods.size(); ++i)
      if (r.data.methods[i] == "FF/NCC") r.reference = int(i);
    if (r.anova.df_within >= 1 && r.anova.ms_within >= 0) {
      if (r.reference >= 0) r.vs_reference = bonferroni(r.data.values, r.anova, pairs_against(r.reference, r.data.values), options.alpha);
      r.among_all = bonferroni(r.data.values, r.anova, all_pairs(r.data.values), options.alpha);
    }
    r.verdict.assign(r.data.methods.size(), Verdict::NotTested);
    const auto& family = options.family == SummaryFamily::AllPairs ? r.among_all : r.vs_reference;
    for (int i = 0; i < int(r.data.methods.size()); ++i) {
      if (i == r.reference || r.reference < 0 || r.data.values[i].empty()) continue;
      double diff = 0, lo = 0, hi = 0;
      const Comparison* c = find_vs(family, i, r.reference, diff, lo, hi);
      if (!r.anova.valid) {
        r.verdict[i] = r.anova.why_invalid == "every value is the same" ? Verdict::NoDifference : Verdict::NotTested;
        continue;
      }
      if (!c) continue;
      // ANOVA first, then the pairwise test, as the thesis did (5.3).
      if (r.anova.p >= options.alpha || !c->significant) {
        r.verdict[i] = Verdict::NoDifference;
      } else {
        r.verdict[i] = (diff > 0) == r.data.info.higher_is_better ? Verdict::Better : Verdict::Worse;
      }
    }
    a.measures.push_back(std::move(r));
  }
  return a;
}

// What the numbers are not: simulated readers, sessions of unequal length (some not finished).
std::string data_caveats(const Analysis& a, bool html) {
  std::string out;
  auto line = [&](const std::string& s) { out += html ? "<p><b>" + html_escape(s) + "</b></p>\n" : "**" + s + "**\n\n"; };
  if (a.simulated_readers > 0)
    line("Simulated data: " + std::to_string(a.simulated_readers) + " of " + std::to_string(a.readers) +
         " readers are simulated (focusdvr-study-simulate), not people.");
  if (a.fewest_cases != a.most_cases)
    line("Incomplete: readers answered between " + std::to_string(a.fewest_cases) + " and " +
         std::to_string(a.most_cases) + " cases; some sessions are not finished.");
  return out;
}

std::string markdown_report(const Analysis& a, const std::vector<std::string>& pngs) {
  std::ostringstream md;
  const auto& o = a.options;
  md << "# " << o.title << "\n\n";
  md << a.readers << " readers, " << a.trials << " trials, " << a.methods.size() << " methods. One-way ANOVA per "
     << "measure (alpha " << num(o.alpha) << "), then Bonferroni-corrected comparisons ("
     << (o.family == SummaryFamily::AllPairs ? "family of all pairs, as Matlab's multcompare in the thesis"
                                             : "family of comparisons against the reference")
     << "). Counts are per reader per method; distances and times are "
     << (o.unit == ContinuousUnit::Trial ? "per trial (as the thesis's tables)" : "per-reader means") << ".\n\n";

  md << data_caveats(a, false);
  md << "## Summary against the reference FF/NCC (table 5.2)\n\n";
  md << "✓ significantly better, ● no significant difference, ✗ significantly worse, – not tested.\n\n";
  md << "| Test |";
  const MeasureResult* any = a.measures.empty() ? nullptr : &a.measures.front();
  if (any)
    for (std::size_t i = 0; i < any->data.methods.size(); ++i)
      if (int(i) != any->reference) md << " " << any->data.methods[i] << " |";
  md << "\n|---|";
  if (any)
    for (std::size_t i = 0; i < any->data.methods.size(); ++i)
      if (int(i) != any->reference) md << ":-:|";
  md << "\n";
  for (const MeasureResult& r : a.measures) {
    md << "| " << r.data.info.title << " |";
    for (std::size_t i = 0; i < r.data.methods.size(); ++i)
      if (int(i) != r.reference) md << " " << symbol(r.verdict[i]) << " |";
    md << "\n";
  }
  if (any && any->reference < 0) md << "\nNo trial used the reference FF/NCC: nothing was compared against it.\n";
  if (!pngs.empty()) md << "\n![Box plots of the nine measures](plots/boxplots.png)\n";

  for (const MeasureResult& r : a.measures) {
    const AnovaTable& t = r.anova;
    md << "\n## " << r.data.info.title << "\n\n";
    md << "Values: " << unit_label(r, o.unit) << "; " << (r.data.info.higher_is_better ? "higher" : "lower")
       << " is better.\n\n";
    md << "| Source | SS | df | MS | F | Prob>F |\n|---|--:|--:|--:|--:|--:|\n";
    if (t.valid) {
      md << "| Columns (between methods) | " << num(t.ss_between) << " | " << t.df_between << " | " << num(t.ms_between) << " | "
         << num(t.f, 3) << " | " << num(t.p) << " |\n";
      md << "| Error (within methods) | " << num(t.ss_within) << " | " << t.df_within << " | " << num(t.ms_within) << " | | |\n";
      md << "| Total | " << num(t.ss_total) << " | " << t.df_total << " | | | |\n";
    } else {
      md << "| (not computed: " << t.why_invalid << ") | | | | | |\n";
    }
    md << "\n| Method | n | mean | sd | median |\n|---|--:|--:|--:|--:|\n";
    for (std::size_t i = 0; i < r.data.methods.size(); ++i) {
      const auto& v = r.data.values[i];
      md << "| " << r.data.methods[i] << " | " << v.size() << " | " << (v.empty() ? "–" : num(mean(v), 4)) << " | "
         << (v.size() < 2 ? "–" : num(standard_deviation(v), 4)) << " | " << (v.empty() ? "–" : num(quantile(v, 0.5), 4))
         << " |\n";
    }
    if (!r.vs_reference.empty()) {
      md << "\nAgainst FF/NCC (method minus reference, " << num(100 * (1 - o.alpha), 3)
         << "% simultaneous Bonferroni intervals; m = " << r.vs_reference.size()
         << " comparisons with the reference, and within the family of all pairs). The verdict uses the "
         << (o.family == SummaryFamily::AllPairs ? "all-pairs" : "reference") << " family and needs the ANOVA's p < alpha:\n\n";
      md << "| Method | difference | interval | adjusted p | all-pairs interval (m = " << r.among_all.size()
         << ") | all-pairs p | verdict |\n|---|--:|:-:|--:|:-:|--:|:-:|\n";
      for (const Comparison& c : r.vs_reference) {
        double d = 0, lo = 0, hi = 0;
        const Comparison* all = find_vs(r.among_all, c.a, r.reference, d, lo, hi);
        md << "| " << r.data.methods[c.a] << " | " << num(c.difference, 4) << " | [" << num(c.lower, 4) << ", "
           << num(c.upper, 4) << "] | " << num(c.p_adjusted, 3) << " | ";
        if (all) md << "[" << num(lo, 4) << ", " << num(hi, 4) << "] | " << num(all->p_adjusted, 3);
        else md << "– | –";
        md << " | " << verdict_word(r.verdict[c.a]) << " |\n";
      }
    }
    std::size_t sig = 0;
    for (const Comparison& c : r.among_all) sig += c.significant;
    if (!r.among_all.empty())
      md << "\nAmong all methods (m = " << r.among_all.size() << "): " << sig
         << " significant pair(s); every pair is in comparisons.csv.\n";
  }
  return md.str();
}

namespace {

std::string html_report(const Analysis& a, const std::vector<std::string>& pngs) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << html_escape(a.options.title)
    << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #999;padding:4px 8px;text-align:center}td.better{background:#b6e3b6}"
       "td.worse{background:#f2b3b3}td.none{background:#ddd}td.untested{background:#fff}th.row{text-align:left}"
       "</style></head><body>\n";
  h << "<h1>" << html_escape(a.options.title) << "</h1>\n<p>" << a.readers << " readers, " << a.trials << " trials, "
    << a.methods.size() << " methods; alpha " << num(a.options.alpha) << ", Bonferroni ("
    << (a.options.family == SummaryFamily::AllPairs ? "all pairs" : "against the reference") << ").</p>\n";
  h << data_caveats(a, true);
  h << "<h2>Compared to the reference FF/NCC (table 5.2)</h2>\n"
       "<p>Legend: <span class=\"better\" style=\"background:#b6e3b6;padding:2px 6px\">significantly better</span> "
       "<span style=\"background:#ddd;padding:2px 6px\">no significant difference</span> "
       "<span style=\"background:#f2b3b3;padding:2px 6px\">significantly worse</span> "
       "<span style=\"border:1px solid #999;padding:2px 6px\">not tested</span></p>\n<table><tr><th>Test</th>";
  const MeasureResult* any = a.measures.empty() ? nullptr : &a.measures.front();
  if (any)
    for (std::size_t i = 0; i < any->data.methods.size(); ++i)
      if (int(i) != any->reference) h << "<th>" << html_escape(any->data.methods[i]) << "</th>";
  h << "</tr>\n";
  for (const MeasureResult& r : a.measures) {
    h << "<tr><th class=\"row\">" << html_escape(r.data.info.title) << "</th>";
    for (std::size_t i = 0; i < r.data.methods.size(); ++i) {
      if (int(i) == r.reference) continue;
      const Verdict v = r.verdict[i];
      const char* cls = v == Verdict::Better ? "better" : v == Verdict::Worse ? "worse" : v == Verdict::NoDifference ? "none" : "untested";
      h << "<td class=\"" << cls << "\" title=\"" << verdict_word(v) << "\">" << symbol(v) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
  for (const MeasureResult& r : a.measures) {
    const AnovaTable& t = r.anova;
    h << "<h2>" << html_escape(r.data.info.title) << "</h2>\n";
    for (const std::string& p : pngs)
      if (p.find(std::string("/") + r.data.info.key + ".png") != std::string::npos)
        h << "<img src=\"plots/" << r.data.info.key << ".png\" alt=\"box plot\"><br>\n";
    h << "<table><tr><th>Source</th><th>SS</th><th>df</th><th>MS</th><th>F</th><th>Prob&gt;F</th></tr>\n";
    if (t.valid) {
      h << "<tr><td>Columns (between methods)</td><td>" << num(t.ss_between) << "</td><td>" << t.df_between << "</td><td>"
        << num(t.ms_between) << "</td><td>" << num(t.f, 3) << "</td><td>" << num(t.p) << "</td></tr>\n";
      h << "<tr><td>Error (within methods)</td><td>" << num(t.ss_within) << "</td><td>" << t.df_within << "</td><td>"
        << num(t.ms_within) << "</td><td></td><td></td></tr>\n";
      h << "<tr><td>Total</td><td>" << num(t.ss_total) << "</td><td>" << t.df_total << "</td><td></td><td></td><td></td></tr>\n";
    } else {
      h << "<tr><td colspan=\"6\">not computed: " << html_escape(t.why_invalid) << "</td></tr>\n";
    }
    h << "</table>\n";
    if (!r.vs_reference.empty()) {
      h << "<table><tr><th>Method</th><th>mean</th><th>minus FF/NCC</th><th>interval</th><th>adjusted p</th></tr>\n";
      for (const Comparison& c : r.vs_reference)
        h << "<tr><td>" << html_escape(r.data.methods[c.a]) << "</td><td>" << num(mean(r.data.values[c.a]), 4)
          << "</td><td>" << num(c.difference, 4) << "</td><td>[" << num(c.lower, 4) << ", " << num(c.upper, 4)
          << "]</td><td>" << num(c.p_adjusted, 3) << "</td></tr>\n";
      h << "</table>\n";
    }
  }
  h << "</body></html>\n";
  return h.str();
}

std::string gnuplot_script(const Analysis& a) {
  std::ostringstream g;
  g << "# Box plots of the study's nine measures; written by focusdvr-study-analyze. Run: gnuplot boxplots.gp\n"
       "# Boxes: quartiles; whiskers: 1.5 IQR; points: outliers (Matlab's boxplot, as in the thesis).\n"
       "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { term_name = 'pngcairo' } else { term_name = 'png' }\n"
       "set style data boxplot\nset style boxplot outliers pointtype 7 range 1.5\nset pointsize 0.6\n"
       "set style fill solid 0.35 border -1\nset boxwidth 0.55\nset key off\nset grid ytics\n"
       "set xtics nomirror rotate by 30 right font ',8'\nset border 3\nset ytics nomirror\n"
       "set offsets 0.5, 0.5, graph 0.05, graph 0.05\n";
  auto plot = [&](const MeasureResult& r, bool labels) {
    g << "set title \"" << r.data.info.title << "\"\n";
    g << "set ylabel \"" << unit_label(r, a.options.unit) << "\"\n";  // the unit, also on the page of nine
    g << "set xlabel \"" << (labels ? "method (one box per method: quartiles, whiskers 1.5 IQR)" : "") << "\"\n";
    // The boxes sit at x = 1, 2, ... per method with data; an explicit range, because one method alone
    // (a partial session) gives gnuplot an empty x range ("x range is invalid") and the script stopped.
    std::size_t k = 0;
    for (const auto& v : r.data.values) k += !v.empty();
    g << "set xrange [0.4:" << num(double(std::max<std::size_t>(k, 1)) + 0.6) << "]\n";
    g << "plot '" << r.data.info.key << ".dat' using (1.0):2:(0.5):1 lc rgb '#4a7ab5'\n";
  };
  for (const MeasureResult& r : a.measures) {
    if (r.anova.n == 0) continue;
    g << "\nif (term_name eq 'pngcairo') { set terminal pngcairo size 720,480 font ',10' } else { set terminal png size 720,480 }\n";
    g << "set output '" << r.data.info.key << ".png'\n";
    plot(r, true);
  }
  g << "\n# All nine on one page, for the README.\n"
       "if (term_name eq 'pngcairo') { set terminal pngcairo size 1500,1150 font ',9' } else { set terminal png size 1500,1150 }\n"
       "set output 'boxplots.png'\nset multiplot layout 3,3\n";
  for (const MeasureResult& r : a.measures) {
    if (r.anova.n == 0) {
      g << "set multiplot next\n";
      continue;
    }
    plot(r, false);
  }
  g << "unset multiplot\nset output\n";
  return g.str();
}

}  // namespace

ReportFiles write_report(const Analysis& a, const std::string& out_dir) {
  make_dir(out_dir);
  const std::string plots = out_dir + "/plots";
  make_dir(plots);
  ReportFiles f;

  std::ostringstream csv;
  csv << "measure,method,reader,value\n";
  for (const MeasureResult& r : a.measures) {
    std::ostringstream dat;
    dat << "# method value (" << r.data.info.title << ")\n";
    for (std::size_t m = 0; m < r.data.methods.size(); ++m)
      for (std::size_t i = 0; i < r.data.values[m].size(); ++i) {
        csv << r.data.info.key << ',' << r.data.methods[m] << ',' << r.data.labels[m][i] << ','
            << num(r.data.values[m][i], 10) << "\n";
        dat << '"' << r.data.methods[m] << "\" " << num(r.data.values[m][i], 10) << "\n";
      }
    write_file(plots + "/" + r.data.info.key + ".dat", dat.str());
  }
  f.measures_csv = out_dir + "/measures.csv";
  write_file(f.measures_csv, csv.str());

  std::ostringstream cmp;
  cmp << "measure,family,method_a,method_b,difference,lower,upper,p_adjusted,significant\n";
  for (const MeasureResult& r : a.measures) {
    for (const auto* fam : {&r.vs_reference, &r.among_all})
      for (const Comparison& c : *fam)
        cmp << r.data.info.key << ',' << (fam == &r.vs_reference ? "reference" : "all") << ','
            << r.data.methods[c.a] << ',' << r.data.methods[c.b] << ',' << num(c.difference, 10) << ','
            << num(c.lower, 10) << ',' << num(c.upper, 10) << ',' << num(c.p_adjusted, 10) << ','
            << (c.significant ? 1 : 0) << "\n";
  }
  f.comparisons_csv = out_dir + "/comparisons.csv";
  write_file(f.comparisons_csv, cmp.str());

  f.gnuplot_script = plots + "/boxplots.gp";
  write_file(f.gnuplot_script, gnuplot_script(a));
  if (!a.options.run_gnuplot) {
    f.gnuplot_note = "gnuplot was not run (as asked); run: cd " + plots + " && gnuplot boxplots.gp";
  } else if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    f.gnuplot_note = "gnuplot is not installed (apt-get install gnuplot-nox): the script " + f.gnuplot_script +
                     " and its data are written, the PNGs are not";
  } else {
    const std::string cmd = "cd " + shell_quote(plots) + " && gnuplot boxplots.gp 2>gnuplot.log";
    if (std::system(cmd.c_str()) != 0) {
      f.gnuplot_note = "gnuplot failed; see " + plots + "/gnuplot.log";
    } else {
      for (const MeasureResult& r : a.measures) {
        const std::string png = plots + "/" + r.data.info.key + ".png";
        if (std::ifstream(png)) f.pngs.push_back(png);
      }
      if (std::ifstream(plots + "/boxplots.png")) f.pngs.push_back(plots + "/boxplots.png");
    }
  }
  f.markdown = out_dir + "/report.md";
  write_file(f.markdown, markdown_report(a, f.pngs));
  f.html = out_dir + "/report.html";
  write_file(f.html, html_report(a, f.pngs));
  return f;
}

}  // namespace fdvr::study
