#include "browser_mode.h"
#include "platform/os/monotonic_clock.h"

#include <GLES3/gl3.h>
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <utility>

#include "app/scene/scene_build.h"
#include "browser_model.h"
#include "kernels/renderer.h"
#include "platform/error.h"
#include "state_file.h"

namespace fdvr {

namespace {

// Renders series thumbnails in a background thread (lowest priority, CPU backend), one at a time, so the
// kiosk's own frames keep the machine.
class ThumbnailWorker {
 public:
  ThumbnailWorker(StudyCatalog& catalog, int px) : catalog_(catalog), px_(px), thread_([this] { run(); }) {}
  ~ThumbnailWorker() {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void want(const CatalogSeries& s) {
    std::lock_guard<std::mutex> l(m_);
    if (asked_.insert(s.uid).second) queue_.push_back(s);
    cv_.notify_all();
  }
  // Finished thumbnails (RGBA8, px x px) since the last call.
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> take() {
    std::lock_guard<std::mutex> l(m_);
    return std::exchange(done_, {});
  }
  int size() const { return px_; }

 private:
  void run() {
    setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 19);
    std::unique_ptr<Renderer> renderer;
    for (;;) {
      CatalogSeries s;
      {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait(l, [&] { return stop_ || !queue_.empty(); });
        if (stop_) return;
        s = queue_.front();
        queue_.pop_front();
      }
      std::vector<std::uint8_t> rgba(size_t(px_) * size_t(px_) * 4, 0);
      try {
        if (!renderer) renderer = make_renderer(Backend::Cpu);
        Volume v = catalog_.load(s.uid, {}, LoadPurpose::Thumbnail);
        Scene scene = scene_for_series(s, v, preset_for_series(s));
        scene.quality.width = scene.quality.height = px_;
        scene.lens.aperture_mm = 0;
        RenderParams p = build_render_params(scene, v);
        renderer->set_volume(v);
        renderer->set_transfer(build_transfer_table(scene, v));
        for (int f = 0; f < 4; ++f) {
          p.frame = uint32_t(f);
          renderer->render(p, f > 0);
        }
        Image img;
        renderer->read_image(img);
        for (size_t i = 0; i < img.pixels.size() && i * 4 + 3 < rgba.size(); ++i) {
          const Vec4& c = img.pixels[i];
          rgba[i * 4 + 0] = std::uint8_t(std::clamp(c.x, 0.f, 1.f) * 255.f + 0.5f);
          rgba[i * 4 + 1] = std::uint8_t(std::clamp(c.y, 0.f, 1.f) * 255.f + 0.5f);
          rgba[i * 4 + 2] = std::uint8_t(std::clamp(c.z, 0.f, 1.f) * 255.f + 0.5f);
          rgba[i * 4 + 3] = 255;
        }
      } catch (const std::exception& e) {
        spdlog::warn("thumbnail of series {}: {}", s.uid, e.what());
      }
      std::lock_guard<std::mutex> l(m_);
      done_.emplace_back(s.uid, std::move(rgba));
    }
  }

  StudyCatalog& catalog_;
  int px_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<CatalogSeries> queue_;
  std::set<std::string> asked_;
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> done_;
  bool stop_ = false;
  std::thread thread_;
};

std::string state_text(const CatalogSeries& s) {
  return s.ready ? "ready" : "receiving " + std::to_string(s.slices);
}

std::string safe_file_name(const std::string& uid) {
  std::string n;
  for (char c : uid) n += (std::isalnum(static_cast<unsigned char>(c)) || c == '.') ? c : '_';
  return n;
}

class BrowserMode : public KioskMode {
 public:
  explicit BrowserMode(BrowserOptions o)
      : opt_(std::move(o)), shown_(opt_.start_shown), thumbs_(*opt_.catalog, opt_.thumbnail_px) {
    refresh();
    spdlog::info("study browser on {}: {} studies", opt_.catalog->describe(), model_.studies().size());
  }
  ~BrowserMode() override {
    if (retrieve_thread_.joinable()) retrieve_thread_.join();
    if (load_thread_.joinable()) load_thread_.join();
    save_view();
    for (auto& [uid, tex] : textures_) glDeleteTextures(1, &tex);
  }

  bool is_mode_control(const std::string& n) const override { return n.rfind("browser.", 0) == 0; }

  bool intercept(const ControlEvent& e) override {
    if (!is_mode_control(e.control)) return shown_;  // the list covers the image: viewer controls wait
    const std::string& c = e.control;
    if (c == "browser.move" && shown_ && !query_shown_) {
      if (e.change == ControlChange::Relative && model_.move(e.value)) dirty_ = true;
    } else if (c == "browser.move" && query_shown_) {
      if (e.change == ControlChange::Relative) move_query(e.value);
    } else if (c == "browser.open" && e.change == ControlChange::Trigger) {
      if (query_shown_) retrieve_selected_query(e.time_ns);
      else if (shown_) open_selected(e.time_ns);
    } else if (c == "browser.back" && e.change == ControlChange::Trigger) {
      back(e.time_ns);
    } else if (c == "browser.query" && e.change == ControlChange::Trigger) {
      toggle_query(e.time_ns);
    } else if (c == "browser.query" && e.change == ControlChange::Absolute) {  // the date filter, and search
      date_choice_ = std::clamp(int(std::lround(e.value)), 0, 3);
      if (!query_shown_) toggle_query(e.time_ns);
      else run_query(e.time_ns);
    }
    return true;
  }

  void observe(const ControlRegistry& controls, std::int64_t) override {
    if (!open_.uid.empty() && !shown_) last_values_ = controls.persisted_values();
  }

  bool on_ui_event(const UiEvent& u, int w, int h) override {
    const bool key = u.type == UiEvent::KeyDown || u.type == UiEvent::KeyRepeat;
    if (!shown_) {
      if (key && u.key == 'O') return back(u.time_ns), true;  // from the viewer to the list
      return false;
    }
    ControlEvent e;
    e.time_ns = u.time_ns;
    e.source = "keys/mouse";
    if (key) {
      if (u.key == keys::Up) e.control = "browser.move", e.change = ControlChange::Relative, e.value = -1;
      else if (u.key == keys::Down) e.control = "browser.move", e.change = ControlChange::Relative, e.value = 1;
      else if (u.key == keys::PageUp) e.control = "browser.move", e.change = ControlChange::Relative, e.value = -5;
      else if (u.key == keys::PageDown) e.control = "browser.move", e.change = ControlChange::Relative, e.value = 5;
      else if (u.key == keys::Enter) e.control = "browser.open", e.change = ControlChange::Trigger;
      else if (u.key == keys::Escape || u.key == keys::Backspace) e.control = "browser.back", e.change = ControlChange::Trigger;
      else if (u.key == 'Q') e.control = "browser.query", e.change = ControlChange::Trigger;
      else if (query_shown_ && u.key == 'D') return cycle_date(), true;
      else if (query_shown_ && u.key == 'M') return cycle_modality(), true;
      else return true;  // other keys do nothing over the list
      return intercept(e);
    }
    if (u.type == UiEvent::Scroll) {
      e.control = "browser.move", e.change = ControlChange::Relative, e.value = u.y > 0 ? -1 : 1;
      return intercept(e);
    }
    if (u.type == UiEvent::ButtonDown && u.key == 0) {  // a click or a tap: select; on the selection: open
      const int row = row_at(u.x, u.y, w, h);
      if (row >= 0 && row == model_.selected_row()) {
        e.control = "browser.open", e.change = ControlChange::Trigger;
        return intercept(e);
      }
      if (model_.select_row(row)) dirty_ = true;
      return true;
    }
    return true;
  }

  void tick(std::int64_t now, bool) override {
    if (now - last_refresh_ns_ > std::int64_t(opt_.refresh_s * 1e9)) refresh(), last_refresh_ns_ = now;
    if (loading_ && load_done_ && !scene_change_) {  // loaded: the viewer takes it (take_volume)
      save_view();  // the series on screen until now, as the reader left it
      scene_change_ = true;
      shown_ = false;
      query_shown_ = false;
      dirty_ = true;
    }
    for (auto& [uid, rgba] : thumbs_.take()) {
      pending_pixels_[uid] = std::move(rgba);
      dirty_ = true;
    }
    if (now < message_until_ns_ || (message_until_ns_ && now >= message_until_ns_)) {
      if (message_until_ns_ && now >= message_until_ns_) message_until_ns_ = 0, dirty_ = true;
    }
  }

  bool has_scene() const override { return !open_.uid.empty(); }
  Scene scene() const override { return scene_; }
  bool take_scene_change() override { return std::exchange(scene_change_, false); }

  bool take_volume(Volume& out) override {
    if (!loading_ || !load_done_) return false;
    loading_ = false;
    load_thread_.join();
    if (load_error_) {  // back to the list, which says why; the kiosk logs it and keeps what it showed
      shown_ = true;
      try {
        std::rethrow_exception(std::exchange(load_error_, nullptr));
      } catch (const std::exception& e) {
        note(std::string("cannot open the series: ") + e.what(), monotonic_now_ns());
        throw;
      }
    }
    open_ = pending_;
    Volume v = std::move(loaded_);
    preset_ = preset_for_series(open_);
    scene_ = scene_for_series(open_, v, preset_);
    opt_.catalog->opened(open_);
    spdlog::info("browser: opened series {} ({} {}, preset {})", open_.uid, open_.modality, open_.description,
                 preset_ == "raw" ? "raw window" : preset_);
    out = std::move(v);
    return true;
  }

  void scene_loaded(ControlRegistry& controls) override {
    last_values_.clear();
    if (opt_.views_dir.empty() || open_.uid.empty()) return;
    try {
      if (auto s = read_state(view_file(open_.uid)); s && s->scene == scene_.origin) {
        controls.restore(s->controls);
        spdlog::info("browser: restored the last view and lens of series {}", open_.uid);
      }
    } catch (const InputError& e) {
      spdlog::warn("{} (starting from the series' default view)", e.what());
    }
  }

  void draw(int w, int h, std::int64_t now) override {
    upload_thumbnails();
    if (shown_) draw_list(w, h, now);
    else draw_banner(w, h);
    dirty_ = false;
    last_draw_ns_ = now;
  }
  bool needs_redraw(std::int64_t now) const override {
    return dirty_ || !pending_pixels_.empty() || (loading_ && now - last_draw_ns_ >= 100000000LL);  // the bar
  }
  double seconds_until_due(std::int64_t) const override {
    if (loading_) return 0.1;
    return shown_ ? std::min(opt_.refresh_s, 0.25) : opt_.refresh_s;
  }
  bool hud_allowed() const override { return true; }
  bool shows_image() const override { return !shown_; }
  bool settled(std::int64_t) const override { return !loading_; }  // a script's `converged` waits for the open

  void describe(std::function<void(const std::string&, const std::string&)> add) const override {
    add("name", "browser");
    add("shown", shown_ ? "list" : "series");
    add("opened_series", open_.uid);
    add("loading_series", loading_ ? pending_.uid : "");
    add("opened_description", open_.description);
    add("opened_preset", preset_);
    if (const CatalogSeries* s = model_.selected()) add("selected_series", s->uid);
  }

 private:
  std::string view_file(const std::string& uid) const { return opt_.views_dir + "/" + safe_file_name(uid) + ".toml"; }

  void save_view() {
    if (opt_.views_dir.empty() || open_.uid.empty() || last_values_.empty()) return;
    try {
      std::filesystem::create_directories(opt_.views_dir);
      write_state_atomic(view_file(open_.uid), {scene_.origin, last_values_});
    } catch (const std::exception& e) {
      spdlog::error("browser: the view of series {} was not saved: {}", open_.uid, e.what());
    }
  }

  void note(const std::string& m, std::int64_t now) {
    message_ = m;
    message_until_ns_ = now + 3000000000LL;
    dirty_ = true;
  }

  void refresh() {
    std::vector<CatalogStudy> st;
    try {
      st = opt_.catalog->studies();
    } catch (const std::exception& e) {
      spdlog::error("browser: {}", e.what());
      return;
    }
    std::string sig;
    for (const CatalogStudy& s : st)
      for (const CatalogSeries& se : s.series) {
        sig += se.uid + ":" + std::to_string(se.slices) + (se.ready ? "r" : "") + ";";
        if (se.ready) thumbs_.want(se);
      }
    if (sig != signature_) {
      signature_ = sig;
      model_.set_studies(std::move(st));
      dirty_ = true;
    }
  }

  void open_selected(std::int64_t now) {
    const CatalogSeries* s = model_.selected();
    if (!s) return note("no series to open", now);
    if (!s->ready) return note("still receiving (" + std::to_string(s->slices) + " slices so far): wait until ready", now);
    if (loading_) return note("still opening the last series: wait for it", now);
    // The series loads in the background while the list stays on screen with a progress bar; the kiosk swaps
    // the volume in once it is complete (tick, take_volume). A 500-slice series takes seconds on the CPU.
    pending_ = *s;
    loading_ = true;
    load_done_ = false;
    load_progress_ = 0;
    load_started_ns_ = now;
    dirty_ = true;
    load_thread_ = std::thread([this, uid = s->uid] {
      try {
        loaded_ = opt_.catalog->load(uid, [this](double f) { load_progress_ = f; });
      } catch (...) {
        load_error_ = std::current_exception();
      }
      load_done_ = true;
    });
  }

  void back(std::int64_t now) {
    if (query_shown_) {
      query_shown_ = false;
      dirty_ = true;
      return;
    }
    if (shown_) {
      if (!open_.uid.empty()) shown_ = false, dirty_ = true;  // back to the series that is open
      else note("open a series first (turn the knob, press the button)", now);
      return;
    }
    save_view();
    refresh();
    shown_ = true;
    dirty_ = true;
  }

  // ---- the PACS panel ----
  void toggle_query(std::int64_t now) {
    if (!opt_.pacs.find) return note("no PACS configured ([pacs] ae_title in the kiosk config)", now);
    if (!shown_) shown_ = true;
    query_shown_ = !query_shown_;
    if (query_shown_) run_query(now);
    dirty_ = true;
  }
  void cycle_date() {
    date_choice_ = (date_choice_ + 1) % 4;
    run_query(monotonic_now_ns());
  }
  void cycle_modality() {
    modality_choice_ = (modality_choice_ + 1) % 3;
    run_query(monotonic_now_ns());
  }
  static std::string dicom_date(int days_back) {
    std::time_t t = std::time(nullptr) - std::time_t(days_back) * 86400;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char b[16];
    std::strftime(b, sizeof b, "%Y%m%d", &tm);
    return b;
  }
  void run_query(std::int64_t now) {
    static const int days[] = {0, 7, 30, -1};
    static const char* mods[] = {"", "CT", "MR"};
    const int d = days[date_choice_];
    const std::string range = d < 0 ? "" : dicom_date(d) + "-" + dicom_date(0);
    try {
      query_rows_ = opt_.pacs.find(range, mods[modality_choice_]);
      query_selected_ = query_rows_.empty() ? -1 : 0;
      note(std::to_string(query_rows_.size()) + " studies on the PACS", now);
    } catch (const std::exception& e) {
      query_rows_.clear();
      note(std::string("PACS query failed: ") + e.what(), now);
    }
  }
  void move_query(double steps) {
    query_fraction_ += steps;
    const int whole = int(std::trunc(query_fraction_));
    query_fraction_ -= whole;
    if (query_rows_.empty()) return;
    query_selected_ = std::clamp(query_selected_ + whole, 0, int(query_rows_.size()) - 1);
    dirty_ = true;
  }
  void retrieve_selected_query(std::int64_t now) {
    if (query_selected_ < 0 || query_selected_ >= int(query_rows_.size())) return;
    const std::string uid = query_rows_[size_t(query_selected_)].study_uid;
    if (retrieving_) return note("a retrieve is still running", now);
    retrieving_ = true;
    note("retrieving... the series appear in the list as they arrive", now);
    if (retrieve_thread_.joinable()) retrieve_thread_.join();
    retrieve_thread_ = std::thread([this, uid] {
      std::string r;
      try {
        r = opt_.pacs.retrieve(uid);
      } catch (const std::exception& e) {
        r = std::string("retrieve failed: ") + e.what();
      }
      spdlog::info("browser: {}", r);
      retrieving_ = false;
      retrieved_ = r;
    });
    query_shown_ = false;
  }

  // ---- drawing ----
  struct Layout {
    float em, W, H, top, row_h, header_h, list_w;
  };
  Layout layout(int w, int h) const {
    Layout l;
    l.W = float(w), l.H = float(h);
    l.em = std::clamp(l.H / 28.f, 16.f, 44.f);  // ~29 px at 800 lines, ~39 at 1080: readable at arm's length
    l.top = l.em * 3.0f;
    l.row_h = l.em * 3.2f;
    l.header_h = l.em * 1.7f;
    l.list_w = l.W * 0.64f;
    return l;
  }
  // y of each row (scrolled so the selection is visible), and the first row shown.
  std::vector<float> row_positions(const Layout& l) const {
    std::vector<float> y;
    float at = 0;
    for (const BrowserRow& r : model_.rows()) y.push_back(at), at += r.header ? l.header_h : l.row_h;
    const float visible = l.H - l.top - l.em * 2.4f;
    float scroll = 0;
    const int sel = model_.selected_row();
    if (sel >= 0) {
      const float bottom = y[size_t(sel)] + l.row_h;
      if (bottom > visible) scroll = bottom - visible + l.em * 0.5f;
    }
    for (float& v : y) v += l.top - scroll;
    return y;
  }
  int row_at(double x, double yy, int w, int h) const {
    const Layout l = layout(w, h);
    if (x > l.list_w) return -1;
    const std::vector<float> y = row_positions(l);
    for (size_t i = 0; i < y.size(); ++i) {
      const float hh = model_.rows()[i].header ? l.header_h : l.row_h;
      if (yy >= y[i] && yy < y[i] + hh) return int(i);
    }
    return -1;
  }

  void upload_thumbnails() {
    const int px = thumbs_.size();
    for (auto& [uid, rgba] : pending_pixels_) {
      GLuint& tex = textures_[uid];
      if (!tex) glGenTextures(1, &tex);
      glBindTexture(GL_TEXTURE_2D, tex);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, px, px, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    }
    pending_pixels_.clear();
  }

  static void text(ImDrawList* dl, float size, float x, float y, ImU32 col, const std::string& s, float max_w = 0) {
    std::string t = s;
    ImFont* f = ImGui::GetFont();
    if (max_w > 0)  // cut with an ellipsis rather than run into the next column
      while (t.size() > 1 && f->CalcTextSizeA(size, 1e9f, 0, t.c_str()).x > max_w) t = t.substr(0, t.size() - 4) + "...";
    dl->AddText(f, size, ImVec2(x, y), col, t.c_str());
  }

  void begin_frame(int w, int h) {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(float(w), float(h));
    io.DeltaTime = 1.f / 60.f;
    io.FontGlobalScale = 1.f;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
  }
  void end_frame(int w, int h) {
    ImGui::Render();
    glViewport(0, 0, w, h);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  void draw_banner(int w, int h) {  // over an open series: which one, and how to get back
    begin_frame(w, h);
    ImDrawList* dl = ImGui::GetForegroundDrawList();
    const Layout l = layout(w, h);
    const std::string line = open_.modality + "  " + (open_.description.empty() ? "(no description)" : open_.description) +
                             "   |   back: list";
    const float tw = ImGui::GetFont()->CalcTextSizeA(l.em * 0.7f, 1e9f, 0, line.c_str()).x;
    dl->AddRectFilled(ImVec2(0.5f * (l.W - tw) - l.em * 0.5f, l.H - l.em * 1.3f),
                      ImVec2(0.5f * (l.W + tw) + l.em * 0.5f, l.H - l.em * 0.2f), IM_COL32(0, 0, 0, 160), l.em * 0.3f);
    text(dl, l.em * 0.7f, 0.5f * (l.W - tw), l.H - l.em * 1.15f, IM_COL32(220, 220, 225, 255), line);
    end_frame(w, h);
  }

  void draw_list(int w, int h, std::int64_t now) {
    begin_frame(w, h);
    ImDrawList* dl = ImGui::GetForegroundDrawList();
    const Layout l = layout(w, h);
    const ImU32 white = IM_COL32(240, 240, 242, 255), dim = IM_COL32(165, 170, 182, 255),
                accent = IM_COL32(255, 205, 80, 255), green = IM_COL32(110, 215, 140, 255);
    dl->AddRectFilled(ImVec2(0, 0), ImVec2(l.W, l.H), IM_COL32(16, 18, 24, 255));
    text(dl, l.em * 1.1f, l.em, l.em * 0.6f, white, "Studies");
    text(dl, l.em * 0.6f, l.em * 6.5f, l.em * 1.05f, dim, opt_.catalog->describe(), l.list_w - l.em * 7.f);

    const std::vector<float> y = row_positions(l);
    dl->PushClipRect(ImVec2(0, l.top - l.em * 0.2f), ImVec2(l.W, l.H - l.em * 2.2f), true);
    if (model_.rows().empty())
      text(dl, l.em, l.em, l.top + l.em, dim, "No studies yet. Send them to this kiosk, or press Q to query the PACS.");
    for (size_t i = 0; i < model_.rows().size(); ++i) {
      const BrowserRow& r = model_.rows()[i];
      const CatalogStudy& st = model_.studies()[size_t(r.study)];
      const float top = y[i];
      if (top > l.H || top + l.row_h < 0) continue;
      if (r.header) {
        std::string line = format_study_date(st.date) + "   " + (st.description.empty() ? "(no study description)" : st.description);
        if (!st.patient.empty()) line += "   " + st.patient;
        text(dl, l.em * 0.8f, l.em, top + l.em * 0.55f, accent, line, l.list_w - 2 * l.em);
        continue;
      }
      const CatalogSeries& s = st.series[size_t(r.series)];
      const bool sel = int(i) == model_.selected_row();
      const float x0 = l.em * 0.5f, x1 = l.list_w - l.em * 0.3f, y0 = top + l.em * 0.1f, y1 = top + l.row_h - l.em * 0.1f;
      dl->AddRectFilled(ImVec2(x0, y0), ImVec2(x1, y1), sel ? IM_COL32(52, 70, 110, 255) : IM_COL32(30, 33, 42, 255), l.em * 0.25f);
      if (sel) dl->AddRect(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(120, 170, 255, 255), l.em * 0.25f, 0, 3.f);
      const float th = y1 - y0 - l.em * 0.3f, tx = x0 + l.em * 0.15f, ty = y0 + l.em * 0.15f;
      auto it = textures_.find(s.uid);
      if (it != textures_.end()) dl->AddImage(ImTextureID(std::intptr_t(it->second)), ImVec2(tx, ty), ImVec2(tx + th, ty + th));
      else dl->AddRectFilled(ImVec2(tx, ty), ImVec2(tx + th, ty + th), IM_COL32(45, 48, 58, 255));
      const float cx = tx + th + l.em * 0.5f, cw = x1 - cx - l.em * 0.3f;
      const std::string title = (s.modality.empty() ? "?" : s.modality) + "  " +
                                (s.description.empty() ? "(no series description)" : s.description);
      text(dl, l.em * 0.85f, cx, y0 + l.em * 0.35f, white, title, cw);
      char line[160];
      std::snprintf(line, sizeof line, "series %d   %d slices   ", s.number, s.slices);
      text(dl, l.em * 0.68f, cx, y0 + l.em * 1.6f, dim, line);
      const float lw = ImGui::GetFont()->CalcTextSizeA(l.em * 0.68f, 1e9f, 0, line).x;
      text(dl, l.em * 0.68f, cx + lw, y0 + l.em * 1.6f, s.ready ? green : accent, state_text(s));
    }
    dl->PopClipRect();

    // The selected series, larger, with what opening it will do.
    if (const CatalogSeries* s = model_.selected()) {
      const float px0 = l.list_w + l.em * 0.8f, pw = l.W - px0 - l.em * 0.8f, side = std::min(pw, l.H * 0.45f);
      auto it = textures_.find(s->uid);
      if (it != textures_.end())
        dl->AddImage(ImTextureID(std::intptr_t(it->second)), ImVec2(px0, l.top), ImVec2(px0 + side, l.top + side));
      else
        dl->AddRectFilled(ImVec2(px0, l.top), ImVec2(px0 + side, l.top + side), IM_COL32(30, 33, 42, 255));
      float ty = l.top + side + l.em * 0.6f;
      const std::string p = preset_for_series(*s);
      text(dl, l.em * 0.75f, px0, ty, white, "Preset: " + (p == "raw" ? std::string("raw window") : p), pw);
      ty += l.em * 1.1f;
      text(dl, l.em * 0.75f, px0, ty, dim, s->body_part.empty() ? "body part: not given" : "body part: " + s->body_part, pw);
      ty += l.em * 1.1f;
      if (std::filesystem::exists(view_file(s->uid)) && !opt_.views_dir.empty())
        text(dl, l.em * 0.75f, px0, ty, green, "last view and lens kept", pw);
    }
    if (query_shown_) draw_query(dl, l);
    if (loading_) draw_loading(dl, l, now);
    // Footer: what the controls do here; a message for a few seconds.
    dl->AddRectFilled(ImVec2(0, l.H - l.em * 2.0f), ImVec2(l.W, l.H), IM_COL32(8, 9, 12, 255));
    const std::string help = now < message_until_ns_ ? message_
                                                      : "Turn: move    Press: open    Back: return    Q: PACS";
    text(dl, l.em * 0.75f, l.em, l.H - l.em * 1.45f, now < message_until_ns_ ? accent : dim, help, l.W - 2 * l.em);
    end_frame(w, h);
  }

  // The series being opened: its name, a bar of the fraction loaded and the seconds so far.
  void draw_loading(ImDrawList* dl, const Layout& l, std::int64_t now) {
    const float x0 = l.W * 0.2f, x1 = l.W * 0.8f, y0 = l.H * 0.5f - l.em * 2.2f, y1 = l.H * 0.5f + l.em * 2.2f;
    dl->AddRectFilled(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(24, 28, 38, 250), l.em * 0.3f);
    dl->AddRect(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(120, 170, 255, 255), l.em * 0.3f, 0, 2.f);
    const std::string what = (pending_.modality.empty() ? "?" : pending_.modality) + "  " +
                             (pending_.description.empty() ? "(no series description)" : pending_.description);
    text(dl, l.em * 0.85f, x0 + l.em, y0 + l.em * 0.5f, IM_COL32(240, 240, 242, 255), "Opening " + what,
         x1 - x0 - 2 * l.em);
    const double f = std::clamp(double(load_progress_), 0.0, 1.0);
    const float bx0 = x0 + l.em, bx1 = x1 - l.em, by0 = y0 + l.em * 1.9f, by1 = by0 + l.em * 0.8f;
    dl->AddRectFilled(ImVec2(bx0, by0), ImVec2(bx1, by1), IM_COL32(45, 48, 58, 255), l.em * 0.2f);
    dl->AddRectFilled(ImVec2(bx0, by0), ImVec2(bx0 + float(f) * (bx1 - bx0), by1), IM_COL32(110, 215, 140, 255),
                      l.em * 0.2f);
    char line[96];
    std::snprintf(line, sizeof line, "%d%%   %.1f s   %d slices", int(std::lround(f * 100)),
                  double(now - load_started_ns_) * 1e-9, pending_.slices);
    text(dl, l.em * 0.65f, bx0, by1 + l.em * 0.35f, IM_COL32(165, 170, 182, 255), line);
  }

  void draw_query(ImDrawList* dl, const Layout& l) {
    static const char* dates[] = {"today", "last 7 days", "last 30 days", "any date"};
    static const char* mods[] = {"any modality", "CT", "MR"};
    const float x0 = l.W * 0.1f, x1 = l.W * 0.9f, y0 = l.top, y1 = l.H - l.em * 2.4f;
    dl->AddRectFilled(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(24, 28, 38, 250), l.em * 0.3f);
    dl->AddRect(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(120, 170, 255, 255), l.em * 0.3f, 0, 2.f);
    text(dl, l.em * 0.9f, x0 + l.em, y0 + l.em * 0.5f, IM_COL32(240, 240, 242, 255),
         "PACS: " + std::string(dates[date_choice_]) + ", " + mods[modality_choice_] + "   (D date, M modality)",
         x1 - x0 - 2 * l.em);
    text(dl, l.em * 0.6f, x0 + l.em, y0 + l.em * 1.7f, IM_COL32(165, 170, 182, 255), opt_.pacs.describe, x1 - x0 - 2 * l.em);
    float y = y0 + l.em * 3.f;
    for (size_t i = 0; i < query_rows_.size() && y < y1 - l.em * 1.4f; ++i, y += l.em * 1.4f) {
      const PacsQueryRow& r = query_rows_[i];
      if (int(i) == query_selected_)
        dl->AddRectFilled(ImVec2(x0 + l.em * 0.5f, y - l.em * 0.15f), ImVec2(x1 - l.em * 0.5f, y + l.em * 1.15f),
                          IM_COL32(52, 70, 110, 255), l.em * 0.2f);
      text(dl, l.em * 0.75f, x0 + l.em, y, IM_COL32(240, 240, 242, 255),
           format_study_date(r.date) + "   " + r.modalities + "   " + r.description +
               (r.instances ? "   " + std::to_string(r.instances) + " images" : "") + (r.patient.empty() ? "" : "   " + r.patient),
           x1 - x0 - 2 * l.em);
    }
    text(dl, l.em * 0.65f, x0 + l.em, y1 - l.em * 1.1f, IM_COL32(165, 170, 182, 255),
         "Turn: choose    Press: retrieve (it appears in the list as it arrives)    Back: close", x1 - x0 - 2 * l.em);
  }

  BrowserOptions opt_;
  BrowserModel model_;
  bool shown_, query_shown_ = false, dirty_ = true, scene_change_ = false, loading_ = false;
  CatalogSeries open_;
  // The series being opened in the background (open_selected): its volume or error once load_done_.
  CatalogSeries pending_;
  std::thread load_thread_;
  std::atomic<bool> load_done_{false};
  std::atomic<double> load_progress_{0};
  Volume loaded_;
  std::exception_ptr load_error_;
  std::int64_t load_started_ns_ = 0, last_draw_ns_ = 0;
  std::string preset_;
  Scene scene_;
  std::map<std::string, double> last_values_;
  ThumbnailWorker thumbs_;
  std::map<std::string, std::vector<std::uint8_t>> pending_pixels_;
  std::map<std::string, GLuint> textures_;
  std::string signature_;
  std::int64_t last_refresh_ns_ = 0;
  std::string message_;
  std::int64_t message_until_ns_ = 0;
  // PACS panel.
  int date_choice_ = 1, modality_choice_ = 0, query_selected_ = -1;
  double query_fraction_ = 0;
  std::vector<PacsQueryRow> query_rows_;
  std::atomic<bool> retrieving_{false};
  std::string retrieved_;  // the last retrieve's summary (written by its thread before retrieving_ clears)
  std::thread retrieve_thread_;
};

}  // namespace

std::unique_ptr<KioskMode> make_browser_mode(BrowserOptions options) {
  if (!options.catalog) throw InputError("the study browser needs a catalog (store.folder)");
  return std::make_unique<BrowserMode>(std::move(options));
}

}  // namespace fdvr
