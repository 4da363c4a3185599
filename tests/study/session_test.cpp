// The session state machine, scripted: answers, clicks, time-outs (thesis 5.2.1.3), a change of answer,
// control events, rests, and the seeded order.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "app/study/session.h"
#include "app/study/study_file.h"
#include "platform/error.h"

namespace fdvr::study {

// Shared with the storage tests: a small study with normal and abnormal, still and interactive cases.
Study scripted_study(int rest_every = 0) {
  std::string text = "[study]\nname = \"scripted\"\ntime_limit_s = 10\nrest_every = " + std::to_string(rest_every) + "\n";
  const char* methods[] = {"FF/NCC", "TFBB/NCC", "TFBB+DoF/RFBO+", "TFBB/YFCO", "TFBB+DoF/NCC", "FF/NCC"};
  for (int i = 0; i < 6; ++i) {
    const bool abnormal = i % 3 != 2;
    text += "[[case]]\nid = \"c" + std::to_string(i) + "\"\nmethod = \"" + methods[i] +
            "\"\nprimary = \"Stenosis?\"\nsecondary = \"Click it.\"\n";
    text += std::string("abnormal = ") + (abnormal ? "true" : "false") + "\n";
    text += std::string("trial = \"") + (i == 4 ? "interactive" : "still") + "\"\n";
    if (abnormal) text += "mark = { patient_mm = [10, 20, 30], screen = [0.5, 0.5] }\n";
    text += i == 3 ? "tolerance = { diameter = 8, unit = \"mm\" }\n" : "tolerance = { diameter = 0.2 }\n";
    text += "[case.scene.volume]\nsource = \"phantom:ct-angiography\"\n";
  }
  return parse_study(text, "scripted");
}

namespace {

struct MemorySink : SessionSink {
  std::vector<SessionEvent> events;
  std::vector<TrialRecord> trials;
  void record(const SessionEvent& e, const TrialRecord* t) override {
    events.push_back(e);
    if (t) trials.push_back(*t);
  }
};

SessionPlan plan_in_file_order(const Study& s) {
  SessionPlan p;
  p.reader_id = "reader-x";
  for (const Case& c : s.cases) p.order.push_back(c.id);
  return p;
}

TEST(Order, SeededShuffleIsReproducibleAndAPermutation) {
  const Study s = scripted_study();
  const auto a = shuffled_case_order(s, 42), b = shuffled_case_order(s, 42);
  EXPECT_EQ(a, b);
  std::set<std::string> ids(a.begin(), a.end());
  EXPECT_EQ(ids.size(), s.cases.size());
  int differing = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) differing += shuffled_case_order(s, seed) != a;
  EXPECT_GE(differing, 15);  // 720 orders: seeds rarely agree
  // Every case reaches every position over many seeds (no position bias).
  std::vector<std::set<std::string>> at(s.cases.size());
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    const auto o = shuffled_case_order(s, seed);
    for (std::size_t i = 0; i < o.size(); ++i) at[i].insert(o[i]);
  }
  for (const auto& pos : at) EXPECT_EQ(pos.size(), s.cases.size());
}

TEST(Session, ScriptedSessionProducesExpectedRecords) {
  const Study s = scripted_study();
  MemorySink sink;
  Session session(s, plan_in_file_order(s), &sink);
  EXPECT_EQ(session.phase(), Phase::Question);

  // c0 (abnormal, screen tolerance 0.2): answers before "show image" are ignored; then yes and a click
  // 0.05 from the mark (normalized distance 0.5).
  EXPECT_FALSE(session.answer(true, 0.5));
  EXPECT_EQ(session.time_left(0.5), 10.0);  // timer not started
  EXPECT_TRUE(session.show_image(1.0));
  EXPECT_FALSE(session.show_image(1.1));    // double press
  EXPECT_DOUBLE_EQ(session.time_left(3.0), 8.0);
  EXPECT_TRUE(session.answer(true, 3.0));
  EXPECT_EQ(session.phase(), Phase::Marking);
  EXPECT_FALSE(session.answer(true, 3.2));  // already yes
  EXPECT_TRUE(session.click({0.55, 0.5}, PatientPoint{1, 2, 3}, 4.0));

  // c1 (abnormal): yes, then the answer is changed to no before the time runs out.
  EXPECT_EQ(session.current_case()->id, "c1");
  session.show_image(10.0);
  session.answer(true, 12.0);
  EXPECT_TRUE(session.answer(false, 13.5));

  // c2 (normal): no time-out, correct "no".
  session.show_image(20.0);
  session.answer(false, 22.0);

  // c3 (abnormal, mm tolerance 8): yes, then the time runs out before the click (secondary time-out);
  // the late click is refused and the time-out is logged at the deadline.
  session.show_image(30.0);
  session.answer(true, 32.0);
  EXPECT_FALSE(session.click({0.5, 0.5}, PatientPoint{10, 20, 30}, 40.5));

  // c4 (abnormal, interactive): control changes are logged; time runs out undecided (primary time-out).
  session.show_image(50.0);
  EXPECT_TRUE(session.control_event("focus_distance", 3.5, 51.0));
  EXPECT_TRUE(session.control_event("aperture", -1.0, 52.0));
  EXPECT_FALSE(session.tick(59.9));
  EXPECT_TRUE(session.tick(60.0));

  // c5 (normal, still): control changes are refused (frozen image); a false positive with a click.
  session.show_image(70.0);
  EXPECT_FALSE(session.control_event("focus_distance", 1.0, 71.0));
  session.answer(true, 72.0);
  EXPECT_FALSE(session.click({1.5, 0.5}, std::nullopt, 72.5));  // off the image
  session.click({0.1, 0.1}, std::nullopt, 73.0);
  EXPECT_EQ(session.phase(), Phase::Finished);
  EXPECT_FALSE(session.show_image(80.0));

  ASSERT_EQ(sink.trials.size(), 6u);
  const TrialRecord& t0 = sink.trials[0];
  EXPECT_EQ(t0.case_id, "c0");
  EXPECT_EQ(t0.reader, "reader-x");
  EXPECT_EQ(t0.final_answer, Answer::Yes);
  EXPECT_DOUBLE_EQ(t0.answer_time_s, 2.0);
  ASSERT_TRUE(t0.click);
  EXPECT_DOUBLE_EQ(t0.click->t_s, 3.0);
  EXPECT_NEAR(*t0.normalized_distance, 0.5, 1e-12);
  EXPECT_TRUE(t0.marking_correct);
  EXPECT_EQ(t0.timeout, Timeout::None);

  const TrialRecord& t1 = sink.trials[1];
  EXPECT_EQ(t1.first_answer, Answer::Yes);
  EXPECT_EQ(t1.final_answer, Answer::No);
  EXPECT_TRUE(t1.answer_changed);
  EXPECT_DOUBLE_EQ(t1.answer_time_s, 3.5);  // the final answer's time
  EXPECT_FALSE(t1.marking_correct);

  const TrialRecord& t2 = sink.trials[2];
  EXPECT_EQ(t2.final_answer, Answer::No);
  EXPECT_FALSE(t2.abnormal);

  const TrialRecord& t3 = sink.trials[3];
  EXPECT_EQ(t3.timeout, Timeout::Secondary);
  EXPECT_EQ(t3.final_answer, Answer::Yes);  // the answer stands
  EXPECT_FALSE(t3.click);
  EXPECT_FALSE(t3.marking_correct);        // ... the marking is wrong

  const TrialRecord& t4 = sink.trials[4];
  EXPECT_EQ(t4.timeout, Timeout::Primary);
  EXPECT_EQ(t4.final_answer, Answer::None);
  EXPECT_DOUBLE_EQ(t4.answer_time_s, 10.0);
  EXPECT_EQ(t4.control_events, 2);
  EXPECT_EQ(t4.trial, TrialType::Interactive);

  const TrialRecord& t5 = sink.trials[5];
  EXPECT_EQ(t5.final_answer, Answer::Yes);
  EXPECT_FALSE(t5.abnormal);
  EXPECT_FALSE(t5.normalized_distance);  // normal case: no mark to measure against
  EXPECT_FALSE(t5.marking_correct);

  // The event log, in order; the secondary time-out is stamped at the deadline (30 + 10).
  auto count = [&](SessionEvent::Kind k) {
    return std::count_if(sink.events.begin(), sink.events.end(), [&](const SessionEvent& e) { return e.kind == k; });
  };
  EXPECT_EQ(count(SessionEvent::ShowImage), 6);
  EXPECT_EQ(count(SessionEvent::TimedOut), 2);
  EXPECT_EQ(count(SessionEvent::ControlChanged), 2);
  EXPECT_EQ(count(SessionEvent::ClickGiven), 2);
  for (const SessionEvent& e : sink.events)
    if (e.kind == SessionEvent::TimedOut && e.text == "secondary") {
      EXPECT_DOUBLE_EQ(e.t, 40.0);
      EXPECT_DOUBLE_EQ(e.t_rel, 10.0);
      EXPECT_EQ(e.case_id, "c3");
    }
  const auto ctrl = std::find_if(sink.events.begin(), sink.events.end(),
                                 [](const SessionEvent& e) { return e.kind == SessionEvent::ControlChanged; });
  EXPECT_EQ(ctrl->text, "focus_distance");
  EXPECT_DOUBLE_EQ(ctrl->value, 3.5);
  EXPECT_DOUBLE_EQ(ctrl->t_rel, 1.0);
}

TEST(Session, MillimetreToleranceUsesThePatientPoint) {
  const Study s = scripted_study();
  MemorySink sink;
  SessionPlan plan;
  plan.reader_id = "r";
  plan.order = {"c3", "c0"};
  Session session(s, plan, &sink);
  session.show_image(0);
  session.answer(true, 1);
  session.click({0.9, 0.9}, PatientPoint{13, 24, 30}, 2);  // 5 mm from the mark, radius 4 mm
  ASSERT_EQ(sink.trials.size(), 1u);
  EXPECT_NEAR(*sink.trials[0].click_distance, 5.0, 1e-12);
  EXPECT_NEAR(*sink.trials[0].normalized_distance, 1.25, 1e-12);
  EXPECT_FALSE(sink.trials[0].marking_correct);
  session.show_image(3);
  session.answer(true, 4);
  session.click({0.5, 0.5}, std::nullopt, 5);  // screen tolerance: the background click counts
  EXPECT_TRUE(sink.trials[1].marking_correct);
}

TEST(Session, TimeGoingBackwardsIsIgnored) {
  const Study s = scripted_study();
  Session session(s, plan_in_file_order(s), nullptr);
  session.show_image(5.0);
  EXPECT_FALSE(session.answer(true, 4.0));
  EXPECT_EQ(session.phase(), Phase::Viewing);
}

TEST(Session, RestsEveryNCasesAndResumesFromCompleted) {
  const Study s = scripted_study(2);
  MemorySink sink;
  SessionPlan plan = plan_in_file_order(s);
  plan.completed = {"c0"};  // resumed: c0 was answered in an earlier run
  Session session(s, plan, &sink);
  EXPECT_EQ(session.current_case()->id, "c1");
  EXPECT_EQ(session.cases_done(), 1);
  session.show_image(0);
  session.answer(false, 1);
  EXPECT_EQ(session.phase(), Phase::Rest);  // 2 cases done
  EXPECT_EQ(session.current_case(), nullptr);
  EXPECT_FALSE(session.show_image(2));
  EXPECT_TRUE(session.end_rest(30));
  EXPECT_EQ(session.current_case()->id, "c2");
  EXPECT_EQ(sink.events.back().kind, SessionEvent::RestEnded);
}

TEST(Session, RefusesPlansWithUnknownCases) {
  const Study s = scripted_study();
  SessionPlan plan;
  plan.order = {"c0", "gone"};
  EXPECT_THROW(Session(s, plan, nullptr), InputError);
}

}  // namespace
}  // namespace fdvr::study
