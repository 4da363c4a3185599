// focusdvr-study-analyze: the thesis's analysis (5.3) of a reader study database or a trials.csv export.
#include <CLI/CLI.hpp>

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <iostream>

#include <sqlite3.h>

#include "app/study/report.h"
#include "app/study/study_db.h"
#include "platform/error.h"

using namespace fdvr::study;

int main(int argc, char** argv) {
  CLI::App app{"Analyse a focusdvr reader study: the nine measures of the thesis's table 5.2, one-way ANOVA, "
               "Bonferroni comparisons, box plots and the summary table"};
  std::string input, out_dir, study_name, family = "all", title, trial_type = "all";
  AnalysisOptions options;
  bool per_trial = false, no_plots = false, export_csv = false;
  app.add_option("input", input,
                 "study database (.db, SQLite), a study file (.toml: its results database beside it) or a trials.csv export")
      ->required();
  app.add_option("--out", out_dir, "folder for report.md, report.html, CSVs and plots/")->required();
  app.add_option("--study", study_name, "which study of the database (needed when it holds several)");
  app.add_option("--alpha", options.alpha, "significance level")->check(CLI::Range(1e-6, 0.5));
  app.add_flag("--per-trial", per_trial,
               "distances and times: one value per trial, as the thesis's tables, instead of per-reader means");
  app.add_option("--family", family, "Bonferroni family deciding the summary: all (all pairs, as the thesis) or reference")
      ->check(CLI::IsMember({"all", "reference"}));
  app.add_option("--title", title, "report title");
  app.add_option("--trials", trial_type, "which trials: all, still or interactive")
      ->check(CLI::IsMember({"all", "still", "interactive"}));
  app.add_flag("--no-plots", no_plots, "write the gnuplot script and data, do not run gnuplot");
  app.add_flag("--export-csv", export_csv, "also write trials.csv and events.csv (pseudonymized) from a database");
  CLI11_PARSE(app, argc, argv);

  try {
    options.unit = per_trial ? ContinuousUnit::Trial : ContinuousUnit::ReaderMean;
    options.family = family == "all" ? SummaryFamily::AllPairs : SummaryFamily::AgainstReference;
    options.run_gnuplot = !no_plots;
    std::vector<TrialRecord> trials;
    if (input.size() > 5 && input.compare(input.size() - 5, 5, ".toml") == 0) {
      // A study file: its results are in the database beside it, under the study's name.
      const Study study = load_study(input);
      const std::string db_path = default_database_path(input);
      if (!is_sqlite_file(db_path))
        throw fdvr::InputError(input + ": no results database " + db_path + " beside the study file (pass the database itself)");
      if (study_name.empty()) study_name = study.name;
      input = db_path;
    }
    if (is_sqlite_file(input)) {
      StudyDb db(input, Durability::Normal);
      if (study_name.empty()) {
        std::vector<std::string> names;
        sqlite3_stmt* s = nullptr;
        sqlite3_prepare_v2(db.handle(), "SELECT DISTINCT study FROM sessions ORDER BY study", -1, &s, nullptr);
        while (sqlite3_step(s) == SQLITE_ROW) names.push_back(reinterpret_cast<const char*>(sqlite3_column_text(s, 0)));
        sqlite3_finalize(s);
        if (names.size() > 1) {
          std::string list;
          for (const auto& n : names) list += " '" + n + "'";
          throw fdvr::InputError(input + " holds several studies (" + list + " ): choose one with --study");
        }
        if (!names.empty()) study_name = names.front();
      }
      trials = db.trials(study_name);
      {  // focusdvr-study-simulate names its readers sim-NNN: the report must say the data is simulated
        sqlite3_stmt* q = nullptr;
        sqlite3_prepare_v2(db.handle(), "SELECT COUNT(*) FROM sessions WHERE study = ? AND reader_id LIKE 'sim-%'", -1, &q,
                           nullptr);
        sqlite3_bind_text(q, 1, study_name.c_str(), -1, SQLITE_TRANSIENT);
        if (sqlite3_step(q) == SQLITE_ROW) options.simulated_readers = sqlite3_column_int(q, 0);
        sqlite3_finalize(q);
      }
      if (export_csv) {
        // The export goes next to the report; make sure the folder exists first.
        if (::mkdir(out_dir.c_str(), 0777) != 0 && errno != EEXIST)
          throw fdvr::InputError(out_dir + ": cannot create the output folder");
        db.export_csv(out_dir);
      }
    } else {
      trials = read_trials_csv(input);
    }
    if (trial_type != "all") {
      const TrialType keep = trial_type == "still" ? TrialType::Still : TrialType::Interactive;
      std::vector<TrialRecord> kept;
      for (const auto& t : trials)
        if (t.trial == keep) kept.push_back(t);
      trials.swap(kept);
    }
    if (trials.empty()) throw fdvr::InputError(input + ": no completed trials" + (study_name.empty() ? "" : " in study '" + study_name + "'"));
    options.title = !title.empty() ? title : "Reader study" + (study_name.empty() ? std::string() : ": " + study_name);
    const Analysis analysis = analyse(trials, options);
    const ReportFiles files = write_report(analysis, out_dir);
    std::cout << "wrote " << files.markdown << " and " << files.html << " (" << analysis.readers << " readers, "
              << analysis.trials << " trials)\n";
    if (!files.gnuplot_note.empty()) std::cout << "note: " << files.gnuplot_note << "\n";
    return 0;
  } catch (const fdvr::InputError& e) {
    std::cerr << "focusdvr-study-analyze: " << e.what() << "\n";
    return 2;
  }
}
