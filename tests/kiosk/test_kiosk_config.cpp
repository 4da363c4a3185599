#include <gtest/gtest.h>

#include "app/kiosk/kiosk_config.h"
#include "app/kiosk/state_file.h"
#include "platform/error.h"

#include <cstdio>
#include <fstream>
#include <unistd.h>

namespace fdvr {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_kiosk_config(text, "kiosk.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(KioskConfig, ShippedConfigIsValidAndMatchesTheDefaults) {
  KioskConfig c = load_kiosk_config(std::string(FOCUSDVR_SOURCE_DIR) + "/config/kiosk/kiosk.toml");
  KioskConfig d;
  EXPECT_EQ(c.display, d.display);
  EXPECT_EQ(c.display_options.width, d.display_options.width);
  EXPECT_EQ(c.target_frame_ms, d.target_frame_ms);
  EXPECT_EQ(c.refine_frames, d.refine_frames);
  EXPECT_EQ(c.hud_font_px, d.hud_font_px);
  EXPECT_FALSE(c.show_patient) << "patient identifiers must be off unless a deployment turns them on";
  EXPECT_EQ(c.show_patient, d.show_patient);
}

TEST(KioskConfig, ValuesAreRead) {
  KioskConfig c = parse_kiosk_config(
      "[display]\nmode = \"headless\"\nwidth = 640\nkms_mode = \"1920x1080@60\"\n"
      "[render]\ntarget_frame_ms = 20\n[state]\nfile = \"s.toml\"\n[privacy]\nshow_patient = true\n",
      "k.toml");
  EXPECT_TRUE(c.show_patient);
  EXPECT_EQ(c.display, "headless");
  EXPECT_EQ(c.display_options.width, 640);
  EXPECT_EQ(c.target_frame_ms, 20);
  EXPECT_EQ(c.state_file, "s.toml");
}

TEST(KioskConfig, ErrorsNameTheKey) {
  EXPECT_NE(error_of("[display]\nmode = \"tv\"\n").find("display.mode"), std::string::npos);
  EXPECT_NE(error_of("[display]\nwidht = 640\n").find("display.widht"), std::string::npos);
  EXPECT_NE(error_of("[render]\ntarget_frame_ms = -3\n").find("render.target_frame_ms"), std::string::npos);
  EXPECT_NE(error_of("[render]\nrefine_frames = \"many\"\n").find("render.refine_frames"), std::string::npos);
  EXPECT_NE(error_of("[displya]\nmode = \"kms\"\n").find("displya"), std::string::npos);
  EXPECT_NE(error_of("[display]\nkms_mode = \"huge\"\n").find("display.kms_mode"), std::string::npos);
  EXPECT_NE(error_of("[idle]\ndemo_after_min = 5\n").find("idle.demo_script"), std::string::npos);
  EXPECT_NE(error_of("[hud\nvisible = true\n").find("kiosk.toml:1"), std::string::npos);  // TOML syntax
}

// [store], [dicom], [pacs], [import]: the intake. The shipped file states the defaults.
TEST(KioskConfig, IntakeSectionsAreReadAndStrictlyChecked) {
  const KioskConfig shipped = load_kiosk_config(std::string(FOCUSDVR_SOURCE_DIR) + "/config/kiosk/kiosk.toml");
  const KioskConfig none = parse_kiosk_config("", "k.toml");
  EXPECT_EQ(shipped.intake.transfer_syntaxes, none.intake.transfer_syntaxes);
  EXPECT_EQ(shipped.intake.ae_title, "FOCUSDVR");
  EXPECT_FALSE(shipped.intake.listen);
  EXPECT_TRUE(shipped.intake.store_folder.empty());
  EXPECT_EQ(none.intake.transfer_syntaxes.size(), 8u);  // uncompressed and every lossless syntax

  const KioskConfig c = parse_kiosk_config(
      "[store]\nfolder = \"/var/lib/focusdvr/studies\"\nquota_mb = 2000\nsettle_s = 5\n"
      "[dicom]\nlisten = true\nae_title = \"READ1\"\nport = 4006\nallowed_calling_aes = [\"PACS\", \"CD_IMPORT\"]\n"
      "transfer_syntaxes = [\"explicit-little\", \"jpeg2000\"]\n[pacs]\nae_title = \"PACS\"\nhost = \"10.0.0.5\"\n"
      "port = 104\n[import]\nwatch_folder = \"/srv/drop\"\n",
      "k.toml");
  EXPECT_EQ(c.intake.store_folder, "/var/lib/focusdvr/studies");
  EXPECT_EQ(c.intake.quota_mb, 2000);
  EXPECT_EQ(c.intake.settle_s, 5);
  EXPECT_TRUE(c.intake.listen);
  EXPECT_EQ(c.intake.ae_title, "READ1");
  EXPECT_EQ(c.intake.port, 4006);
  EXPECT_EQ(c.intake.allowed_calling_aes, (std::vector<std::string>{"PACS", "CD_IMPORT"}));
  EXPECT_EQ(c.intake.transfer_syntaxes, (std::vector<std::string>{"explicit-little", "jpeg2000"}));
  EXPECT_EQ(c.intake.pacs_host, "10.0.0.5");
  EXPECT_EQ(c.intake.watch_folder, "/srv/drop");

  auto has = [](const std::string& text, const std::string& want) {
    return error_of(text).find(want) != std::string::npos;
  };
  EXPECT_TRUE(has("[dicom]\nae_title = \"THIS-AE-TITLE-IS-TOO-LONG\"\n", "dicom.ae_title"));
  EXPECT_TRUE(has("[dicom]\nae_title = \"A\\\\B\"\n", "dicom.ae_title"));
  EXPECT_TRUE(has("[dicom]\nport = 0\n", "dicom.port"));
  EXPECT_TRUE(has("[dicom]\ntransfer_syntaxes = [\"jpeg-xl\"]\n", "unknown transfer syntax \"jpeg-xl\""));
  EXPECT_TRUE(has("[dicom]\ntransfer_syntaxes = []\n", "dicom.transfer_syntaxes"));
  EXPECT_TRUE(has("[dicom]\nallowed_calling_aes = [\"\"]\n", "dicom.allowed_calling_aes"));
  EXPECT_TRUE(has("[dicom]\nallowed_calling_aes = \"PACS\"\n", "dicom.allowed_calling_aes"));
  EXPECT_TRUE(has("[store]\nfolder = \"/s\"\n[dicom]\nlisten = true\n", "dicom.allowed_calling_aes"));
  EXPECT_TRUE(has("[dicom]\nlisten = true\nallowed_calling_aes = [\"*\"]\n", "store.folder"));
  EXPECT_TRUE(has("[store]\nquota_mb = -1\n", "store.quota_mb"));
  EXPECT_TRUE(has("[pacs]\nport = 70000\n", "pacs.port"));
  EXPECT_TRUE(has("[pacs]\naetitle = \"X\"\n", "pacs.aetitle"));  // misspelt key
}

TEST(StateFile, AtomicWriteRoundTripsAndLeavesNoTemporary) {
  const std::string path = ::testing::TempDir() + "/kiosk_state_" + std::to_string(getpid()) + ".toml";
  SavedState s{"scene.toml", {{"camera.yaw", 42.5}, {"aperture", 3}}};
  write_state_atomic(path, s);
  auto r = read_state(path);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->scene, "scene.toml");
  EXPECT_EQ(r->controls.at("camera.yaw"), 42.5);
  EXPECT_EQ(r->controls.at("aperture"), 3);
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  std::ofstream(path) << "controls = [[[";
  EXPECT_THROW(read_state(path), InputError);
  std::remove(path.c_str());
  EXPECT_FALSE(read_state(path).has_value());
}

TEST(StateFile, SaverDebounces) {
  const std::string path = ::testing::TempDir() + "/kiosk_saver_" + std::to_string(getpid()) + ".toml";
  const std::int64_t ms = 1000000;
  StateSaver saver(path, 500 * ms);
  SavedState s{"x", {{"aperture", 1}}};
  saver.changed(0);
  EXPECT_FALSE(saver.maybe_save(100 * ms, s));
  saver.changed(300 * ms);
  EXPECT_FALSE(saver.maybe_save(700 * ms, s));  // still within 500 ms of the last change
  EXPECT_TRUE(saver.maybe_save(800 * ms, s));
  EXPECT_FALSE(saver.maybe_save(2000 * ms, s));  // nothing new
  for (int i = 0; i < 50; ++i) saver.changed(2000 * ms + i * 100 * ms);  // a knob turning for 5 s
  EXPECT_LE(saver.writes(), 1u);
  EXPECT_TRUE(saver.maybe_save(4100 * ms, s));  // but not starved: written after 4x the debounce
  std::remove(path.c_str());
}

}  // namespace
}  // namespace fdvr
