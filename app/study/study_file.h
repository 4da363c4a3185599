// The study file: metadata and cases, as TOML (format in app/study/README.md). Parsing is strict: an
// unknown key or an out-of-range value throws fdvr::InputError naming the file, the case and the key.
// The scene of a case is kept as opaque TOML text (or a path): the scene loader belongs to the renderer.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "app/study/method_code.h"

namespace fdvr::study {

enum class TrialType { Still, Interactive };
enum class ToleranceUnit { Screen, Millimetres };

// A point in the image, normalized: (0,0) top-left, (1,1) bottom-right of the rendered image.
struct ScreenPoint {
  double u = 0.0, v = 0.0;
};
using PatientPoint = std::array<double, 3>;  // patient space, mm

struct ExpertMark {
  PatientPoint patient_mm{};
  ScreenPoint screen;
};

// An arrow drawn over the image pointing at the vessel in question (thesis fig. 5.1); screen units.
struct Arrow {
  ScreenPoint from, to;
};

struct Case {
  std::string id;
  std::string method_text;  // as written, e.g. "TFBB+DoF/RFBO+"
  MethodCode method;
  // Exactly one of these is set: the scene table itself (as TOML text) or a path to a scene .toml file,
  // relative to the study file's folder.
  std::string scene_toml;
  std::string scene_file;
  std::string primary_question;
  std::string secondary_question;
  bool abnormal = false;
  std::optional<ExpertMark> mark;  // required when abnormal
  double tolerance_diameter = 0.1;
  ToleranceUnit tolerance_unit = ToleranceUnit::Screen;
  double time_limit_s = 15.0;
  std::optional<Arrow> arrow;
  TrialType trial = TrialType::Still;
  bool rocking = false;  // interactive trials: the view rocks (motion parallax) from the start; logged as camera.rock
};

struct Study {
  std::string name;
  std::string description;
  double default_time_limit_s = 15.0;
  // Width / height of the rendered study image: screen distances are measured in units of the image's
  // shorter side, so a tolerance of 0.1 is the same size horizontally and vertically.
  double image_aspect = 1.0;
  // 0: no forced break (the untimed primary-question screen is the rest, as in the thesis);
  // N > 0: a rest screen after every N cases, left by the reader.
  int rest_every = 0;
  std::vector<Case> cases;

  const Case* find(const std::string& id) const;
  Case* find(const std::string& id);
};

// `origin` names the source in messages (usually the file path).
Study parse_study(const std::string& toml_text, const std::string& origin);
Study load_study(const std::string& path);

// The TOML text that parse_study reads back to an equal study.
std::string to_toml(const Study& study);

// Writes the study next to `path` and renames it over `path`, so a crash never leaves half a file.
void save_study_atomic(const Study& study, const std::string& path);

// Distance between two screen points in units of the image's shorter side.
double screen_distance(const ScreenPoint& a, const ScreenPoint& b, double image_aspect);

const char* to_string(TrialType t);
const char* to_string(ToleranceUnit u);

}  // namespace fdvr::study
