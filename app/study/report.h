// The analysis of a study (thesis 5.3) and its report: per measure the ANOVA table, group summaries,
// Bonferroni comparisons, box plots (gnuplot), and the table 5.2 summary as markdown and HTML.
#pragma once

#include <string>
#include <vector>

#include "app/study/measures.h"
#include "app/study/statistics.h"

namespace fdvr::study {

// Which Bonferroni family decides the table 5.2 verdicts. AllPairs (m = k(k-1)/2) is what the thesis's
// Matlab multcompare did; AgainstReference (m = k-1) is the planned many-to-one comparison, more powerful.
enum class SummaryFamily { AllPairs, AgainstReference };

struct AnalysisOptions {
  double alpha = 0.05;
  ContinuousUnit unit = ContinuousUnit::ReaderMean;
  SummaryFamily family = SummaryFamily::AllPairs;
  std::string title = "Reader study";
  bool run_gnuplot = true;
  int simulated_readers = 0;  // known from the database (its reader IDs; trials carry pseudonyms)
};

enum class Verdict { Better, NoDifference, Worse, NotTested };

struct MeasureResult {
  MeasureData data;
  AnovaTable anova;
  int reference = -1;                    // index of FF/NCC in data.methods, -1 when absent
  std::vector<Comparison> vs_reference;  // family m = k-1
  std::vector<Comparison> among_all;     // family m = k(k-1)/2
  std::vector<Verdict> verdict;          // per method, against the reference (NotTested for the reference)
};

struct Analysis {
  std::vector<MeasureResult> measures;
  std::vector<std::string> methods;
  int readers = 0, trials = 0;
  int simulated_readers = 0;                       // reader IDs "sim-..." (focusdvr-study-simulate)
  int fewest_cases = 0, most_cases = 0;            // cases answered per reader: unequal = incomplete sessions
  AnalysisOptions options;
};

Analysis analyse(const std::vector<TrialRecord>& trials, const AnalysisOptions& options = {});

struct ReportFiles {
  std::string markdown, html, measures_csv, comparisons_csv, gnuplot_script;
  std::vector<std::string> pngs;  // empty when gnuplot did not run
  std::string gnuplot_note;       // why no PNG, if so
};

// Writes report.md, report.html, measures.csv, comparisons.csv and plots/ (data, boxplots.gp, PNGs).
ReportFiles write_report(const Analysis& analysis, const std::string& out_dir);

// The markdown text alone (tests read it).
std::string markdown_report(const Analysis& analysis, const std::vector<std::string>& pngs);

const char* symbol(Verdict v);  // ✓ ● ✗ as in table 5.2

}  // namespace fdvr::study
