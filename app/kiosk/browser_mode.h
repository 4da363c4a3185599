// The study browser, a kiosk mode: a full-screen list of the store's studies and their series (date, modality,
// description, slice count, receiving n / ready; the patient only where privacy.show_patient allows), each
// series with a thumbnail our renderer makes in the background. Driven by the controls alone:
//   browser.move  (relative)  a knob, jog or dial moves the selection; a 3D mouse's tilt scrolls at a rate
//   browser.open  (trigger)   opens the selected series (preset by browser_model.h's rule; last view restored)
//   browser.back  (trigger)   in the list: back to the open series; over a series: back to the list
//   browser.query (trigger)   the PACS panel: search (date, modality), retrieve, watch it arrive
// and keys (Up/Down, Enter, Escape/Backspace, O from the viewer, Q), the mouse wheel and clicks, and touch taps.
// While the list is shown it takes every control event (the image is behind it).
#pragma once

#include <memory>
#include <string>

#include "browser_catalog.h"
#include "kiosk_mode.h"

namespace fdvr {

// The PACS panel's operations (platform/dicomnet through the kiosk's [pacs] settings); empty: no PACS.
struct PacsQueryRow {
  std::string study_uid, date, modalities, description, patient;
  int instances = 0;
};
struct PacsAccess {
  std::string describe;  // "PACS ORTHANC at 127.0.0.1:4242"
  std::function<std::vector<PacsQueryRow>(const std::string& date_range, const std::string& modality)> find;
  std::function<std::string(const std::string& study_uid)> retrieve;  // into the store; returns a summary
};

struct BrowserOptions {
  std::unique_ptr<StudyCatalog> catalog;
  std::string views_dir;      // per-series last view and lens (SavedState files); "" = not kept
  bool start_shown = true;    // start on the list
  int thumbnail_px = 160;     // thumbnail size rendered in the background
  double refresh_s = 1.0;     // how often the list is read again (arrivals, receiving counts)
  PacsAccess pacs;
};

std::unique_ptr<KioskMode> make_browser_mode(BrowserOptions options);

}  // namespace fdvr
