// focusdvr-study-simulate: runs simulated readers through a study into a study database, exactly as the
// kiosk would (same Session, same store). For demo reports and for planning how many readers a study needs.
#include <CLI/CLI.hpp>

#include <iostream>

#include "app/study/simulated_reader.h"
#include "app/study/study_db.h"
#include "platform/error.h"

using namespace fdvr::study;

int main(int argc, char** argv) {
  CLI::App app{"Run simulated readers through a focusdvr reader study"};
  std::string study_path, db_path, model_name = "thesis-like", durability = "normal";
  int readers = 11;
  std::uint64_t seed = 1;
  app.add_option("study", study_path, "study file (.toml)")->required();
  app.add_option("--db", db_path, "study database to write (created if missing)")->required();
  app.add_option("--readers", readers, "number of simulated readers")->check(CLI::Range(1, 10000));
  app.add_option("--seed", seed, "first seed (reader i uses seed + i)");
  app.add_option("--model", model_name, "thesis-like (effects like the thesis found) or null (no effect)")
      ->check(CLI::IsMember({"thesis-like", "null"}));
  app.add_option("--durability", durability, "full, normal or off (SQLite synchronous)")
      ->check(CLI::IsMember({"full", "normal", "off"}));
  CLI11_PARSE(app, argc, argv);
  try {
    const Study study = load_study(study_path);
    StudyDb db(db_path, durability == "full" ? Durability::Full : durability == "normal" ? Durability::Normal : Durability::Off);
    const SimulationModel model = model_name == "null" ? null_model() : thesis_like_model();
    for (int r = 0; r < readers; ++r) {
      char id[32];
      std::snprintf(id, sizeof id, "sim-%03d", r + 1);
      OpenedSession opened = db.open_session(study, id, seed + std::uint64_t(r) * 7919);
      auto sink = db.recorder(opened);
      Session session(study, opened.plan, sink.get());
      double clock = 0;
      const int n = run_simulated_reader(session, model, seed * 1000003ull + std::uint64_t(r), clock);
      std::cout << id << " (" << opened.pseudonym << "): " << n << " cases" << (opened.resumed ? " (resumed)" : "") << "\n";
    }
    return 0;
  } catch (const fdvr::InputError& e) {
    std::cerr << "focusdvr-study-simulate: " << e.what() << "\n";
    return 2;
  }
}
