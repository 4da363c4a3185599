// The reader study (study_mode.h) as a kiosk mode. Built only with the study library; the build picks
// study_kiosk_mode.cpp or study_kiosk_mode_none.cpp (which refuses --study with the reason) once.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kiosk_mode.h"
#include "study_pick.h"

namespace fdvr {

struct StudyLaunch {
  std::string study_path;
  std::string reader_id;
  bool author = false;
  bool keyboard = true;
  std::vector<std::string> scene_overrides;
  std::string fallback_scene_text, fallback_scene_origin;
  std::function<StudyPick(double u, double v)> pick;  // surface point under an image point
  std::function<Scene()> current_scene;               // the view as the controls have it
};

// InputError for a bad study file or case scene (before the display opens), or when this build has no study.
std::unique_ptr<KioskMode> make_study_mode(const StudyLaunch& launch);

}  // namespace fdvr
