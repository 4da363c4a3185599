// The analysis end to end: scoring rules, the null calibration of ANOVA (about 5% rejections), a planted
// effect found, and the report files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "app/study/report.h"
#include "app/study/simulated_reader.h"

namespace fdvr::study {
namespace {

// The thesis's design: 7 methods x 20 patients = 140 cases, half of them abnormal.
Study thesis_design() {
  Study s;
  s.name = "thesis-design";
  const auto methods = thesis_methods();
  for (int p = 0; p < 20; ++p)
    for (const MethodCode& m : methods) {
      Case c;
      c.id = "p" + std::to_string(p) + "-" + to_string(m);
      c.method = m;
      c.method_text = to_string(m);
      c.scene_toml = "[volume]\nsource = \"phantom:ct-angiography\"\n";
      c.primary_question = "Abnormal?";
      c.secondary_question = "Mark it.";
      c.abnormal = p % 2 == 0;
      if (c.abnormal) c.mark = ExpertMark{{0, 0, 0}, {0.5, 0.5}};
      c.tolerance_diameter = 0.1;
      s.cases.push_back(c);
    }
  return s;
}

std::vector<TrialRecord> simulate(const Study& s, const SimulationModel& model, int readers, std::uint64_t seed) {
  struct Collect : SessionSink {
    std::vector<TrialRecord> trials;
    void record(const SessionEvent&, const TrialRecord* t) override {
      if (t) trials.push_back(*t);
    }
  } sink;
  for (int r = 0; r < readers; ++r) {
    SessionPlan plan;
    plan.reader_id = "R" + std::to_string(r);
    plan.order = shuffled_case_order(s, seed * 131 + r);
    Session session(s, plan, &sink);
    double clock = 0;
    run_simulated_reader(session, model, seed * 7919 + r, clock);
  }
  return sink.trials;
}

const MeasureData& measure(const std::vector<MeasureData>& all, MeasureId id) {
  for (const auto& m : all)
    if (m.info.id == id) return m;
  throw std::logic_error("no such measure");
}

TEST(Measures, CountsFollowTheThesisRules) {
  TrialRecord base;
  base.reader = "R1";
  base.method = "FF/NCC";
  base.abnormal = true;
  std::vector<TrialRecord> t(5, base);
  t[0].final_answer = Answer::Yes, t[0].marking_correct = true, t[0].normalized_distance = 0.4, t[0].answer_time_s = 3;
  t[1].final_answer = Answer::Yes, t[1].normalized_distance = 1.6, t[1].answer_time_s = 5;  // wrong click
  t[2].final_answer = Answer::No, t[2].answer_time_s = 4;                                   // false negative
  t[3].timeout = Timeout::Primary, t[3].answer_time_s = 15;                                 // primary time-out
  t[4].abnormal = false, t[4].final_answer = Answer::Yes, t[4].answer_time_s = 2;           // false positive
  const auto m = compute_measures(t);
  auto value = [&](MeasureId id) { return measure(m, id).values.at(0).at(0); };
  EXPECT_EQ(value(MeasureId::CorrectAssessment), 2);
  EXPECT_EQ(value(MeasureId::FalsePositives), 1);
  EXPECT_EQ(value(MeasureId::FalseNegatives), 2);          // the "no" and the primary time-out
  EXPECT_EQ(value(MeasureId::CorrectMarking), 1);
  EXPECT_EQ(value(MeasureId::CorrectAssessmentWrongMarking), 1);
  EXPECT_EQ(value(MeasureId::CombinedMissed), 3);          // = abnormal cases - correct markings
  EXPECT_DOUBLE_EQ(value(MeasureId::NormalizedDistance), 1.0);  // mean of 0.4 and 1.6
  EXPECT_DOUBLE_EQ(value(MeasureId::TimeToAnswer), (3 + 5 + 4 + 15 + 2) / 5.0);
  EXPECT_DOUBLE_EQ(value(MeasureId::TimeToAnswerCorrectly), 4.0);
  const auto per_trial = compute_measures(t, ContinuousUnit::Trial);
  EXPECT_EQ(measure(per_trial, MeasureId::TimeToAnswer).values[0].size(), 5u);
}

TEST(Analysis, NoTrueEffectRejectsAboutFivePercent) {
  const Study s = thesis_design();
  SimulationModel model = null_model();
  model.reader_skill_sd = 0;  // independent observations, as one-way ANOVA assumes
  const int seeds = 2000;
  int reject_counts = 0, reject_times = 0, any_bonferroni = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    const auto m = compute_measures(simulate(s, model, 11, std::uint64_t(seed) + 1));
    const auto& correct = measure(m, MeasureId::CorrectAssessment);
    const AnovaTable a = one_way_anova(correct.values);
    reject_counts += a.p < 0.05;
    reject_times += one_way_anova(measure(m, MeasureId::TimeToAnswer).values).p < 0.05;
    for (const auto& c : bonferroni(correct.values, a, pairs_against(0, correct.values))) any_bonferroni += c.significant;
  }
  const double rate = double(reject_counts) / seeds, rate_t = double(reject_times) / seeds;
  std::cout << "null rejection rate: correct assessment " << rate << ", time to answer " << rate_t
            << ", Bonferroni vs reference (family-wise) <= " << double(any_bonferroni) / seeds << "\n";
  EXPECT_GE(rate, 0.035);
  EXPECT_LE(rate, 0.065);
  EXPECT_GE(rate_t, 0.035);
  EXPECT_LE(rate_t, 0.065);
  EXPECT_LE(double(any_bonferroni) / seeds, 0.065);  // family-wise error stays at most alpha
}

TEST(Analysis, PlantedEffectIsFound) {
  const Study s = thesis_design();
  const SimulationModel model = thesis_like_model();
  int found = 0, fn_better = 0, fp_worse = 0;
  const int seeds = 40;
  for (int seed = 0; seed < seeds; ++seed) {
    const Analysis a = analyse(simulate(s, model, 11, 5000 + seed));
    const MeasureResult& ca = a.measures[0];
    ASSERT_EQ(ca.data.info.id, MeasureId::CorrectAssessment);
    found += ca.anova.p < 0.05;
    const MeasureResult& fn = a.measures[2];
    // TFBB/NCC (index 1) misses fewer abnormalities than FF/NCC: "better".
    fn_better += fn.verdict[1] == Verdict::Better;
    // TFBB+DoF/NCC (index 4) has more false positives than the reference: "worse".
    fp_worse += a.measures[1].verdict[4] == Verdict::Worse;
  }
  EXPECT_GE(found, seeds * 9 / 10);
  EXPECT_GE(fn_better, seeds * 8 / 10);
  EXPECT_GE(fp_worse, seeds * 7 / 10);
}

TEST(Report, WritesTablesAndBoxPlots) {
  const Study s = thesis_design();
  AnalysisOptions options;
  options.title = "Simulated";
  const Analysis a = analyse(simulate(s, thesis_like_model(), 11, 3), options);
  const std::string dir = ::testing::TempDir() + "/study_report";
  const ReportFiles f = write_report(a, dir);
  std::ifstream md(f.markdown);
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_THAT(text.str(), ::testing::HasSubstr("| Correct Assessment |"));
  EXPECT_THAT(text.str(), ::testing::HasSubstr("| Columns (between methods) | "));
  EXPECT_THAT(text.str(), ::testing::HasSubstr("TFBB+DoF/YFCO"));
  EXPECT_THAT(text.str(), ::testing::Not(::testing::HasSubstr("nan")));
  std::ifstream html(f.html);
  std::stringstream html_text;
  html_text << html.rdbuf();
  EXPECT_THAT(html_text.str(), ::testing::HasSubstr("Legend: "));  // the colours explained in report.html too
  EXPECT_TRUE(std::ifstream(f.gnuplot_script));
  EXPECT_TRUE(std::ifstream(dir + "/plots/correct_assessment.dat"));
  if (f.pngs.empty()) GTEST_SKIP() << "no PNGs: " << f.gnuplot_note;
  std::ifstream png(dir + "/plots/boxplots.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}

// A partial session (one reader, the cases of one method only) still gets its plots: gnuplot failed on
// the empty x range of a single box.
TEST(Report, APartialSessionStillPlots) {
  Study s = thesis_design();
  std::vector<TrialRecord> all = simulate(s, thesis_like_model(), 1, 5), some;
  for (const TrialRecord& t : all)
    if (t.method == all.front().method) some.push_back(t);
  ASSERT_FALSE(some.empty());
  AnalysisOptions options;
  const Analysis a = analyse(some, options);
  const ReportFiles f = write_report(a, ::testing::TempDir() + "/study_report_partial");
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  EXPECT_EQ(f.gnuplot_note.find("failed"), std::string::npos) << f.gnuplot_note;
  EXPECT_FALSE(f.pngs.empty()) << f.gnuplot_note;
}

// The report says when its data is simulated or its sessions incomplete, in report.md and report.html.
TEST(Report, SaysWhenDataIsSimulatedOrIncomplete) {
  Study s = thesis_design();
  std::vector<TrialRecord> all = simulate(s, thesis_like_model(), 2, 9), kept;
  int r1 = 0;
  for (TrialRecord t : all) {
    if (t.reader == "R1" && ++r1 > 20) continue;  // R1 stopped after 20 cases
    if (t.reader == "R0") t.reader = "sim-001";
    kept.push_back(t);
  }
  AnalysisOptions options;
  options.run_gnuplot = false;
  const ReportFiles f = write_report(analyse(kept, options), ::testing::TempDir() + "/study_report_caveats");
  for (const std::string& file : {f.markdown, f.html}) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_THAT(text.str(), ::testing::HasSubstr("Simulated data: 1 of 2 readers")) << file;
    EXPECT_THAT(text.str(), ::testing::HasSubstr("Incomplete: readers answered between 20 and")) << file;
  }
}

}  // namespace
}  // namespace fdvr::study
