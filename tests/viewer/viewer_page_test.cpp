// viewer.html from C++: the embedded scene parses as JSON and its base64 arrays decode back to the
// scene's numbers; text cannot break out of the page; bad scenes are refused.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "viewer/base64.h"
#include "viewer/viewer_page.h"

namespace troupe::viewer {
namespace {

// A decoder written independently of the encoder under test.
std::string base64_decode(const std::string& text) {
  std::string bytes;
  uint32_t bits = 0;
  int count = 0;
  for (char ch : text) {
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* at = std::strchr(alphabet, ch);
    if (ch == '=' || !at) break;
    bits = (bits << 6) | static_cast<uint32_t>(at - alphabet);
    if ((count += 6) >= 8) bytes.push_back(static_cast<char>((bits >> (count -= 8)) & 0xff));
  }
  return bytes;
}

ViewerScene small_scene() {
  ViewerScene scene;
  scene.title = "two </script> & \"friends\"";
  scene.dancers = 2;
  scene.frames = 3;
  scene.fps = 30;
  scene.parents = {-1, 0, 1};
  scene.contact_joints = {1, 2, 1, 2};
  for (int i = 0; i < 2 * 3 * 3 * 3; ++i) scene.joints.push_back(0.125f * i - 1.5f);
  for (int i = 0; i < 2 * 3 * 4; ++i) scene.contacts.push_back(i % 3 == 0);
  scene.audio_file = "music.wav";
  scene.min_distance = 0.4;
  return scene;
}

nlohmann::json embedded_scene(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"troupe-scene\">";
  const size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  const size_t start = begin + open.size();
  return nlohmann::json::parse(page.substr(start, page.find("</script>", start) - start));
}

TEST(ViewerPage, SceneRoundTripsThroughTheEmbeddedJson) {
  const ViewerScene scene = small_scene();
  const nlohmann::json json = embedded_scene(viewer_html(scene));
  EXPECT_EQ(json["dancers"], 2);
  EXPECT_EQ(json["frames"], 3);
  EXPECT_EQ(json["fps"], 30.0);
  EXPECT_EQ(json["up"], "z");
  EXPECT_EQ(json["title"], scene.title);
  EXPECT_EQ(json["parents"].get<std::vector<int>>(), scene.parents);
  EXPECT_EQ(json["contact_joints"].get<std::vector<int>>(), scene.contact_joints);
  EXPECT_EQ(json["min_distance"], 0.4);
  EXPECT_EQ(json["audio_src"], "music.wav");
  EXPECT_EQ(json["colors"].size(), 2u);
  EXPECT_NE(json["colors"][0], json["colors"][1]);

  const std::string joint_bytes = base64_decode(json["joints"]);
  ASSERT_EQ(joint_bytes.size(), scene.joints.size() * sizeof(float));
  std::vector<float> joints(scene.joints.size());
  std::memcpy(joints.data(), joint_bytes.data(), joint_bytes.size());
  EXPECT_EQ(joints, scene.joints);
  const std::string contacts = base64_decode(json["contacts"]);
  EXPECT_EQ(std::vector<uint8_t>(contacts.begin(), contacts.end()), scene.contacts);
}

TEST(ViewerPage, TextCannotEndTheScriptOrTheTitle) {
  const std::string page = viewer_html(small_scene());
  EXPECT_NE(page.find("<title>two &lt;/script&gt; &amp; &quot;friends&quot;</title>"), std::string::npos);
  const std::string open = "id=\"troupe-scene\">";
  const size_t start = page.find(open) + open.size();
  const std::string json = page.substr(start, page.find("</script>", start) - start);
  EXPECT_EQ(json.find('<'), std::string::npos);
  EXPECT_EQ(page.find("__TROUPE_"), std::string::npos);
}

TEST(ViewerPage, EmbeddedAudioBecomesADataUrl) {
  ViewerScene scene = small_scene();
  scene.audio_file.clear();
  scene.audio_wav = std::string("RIFF\0\0\0\0WAVE", 12);
  const nlohmann::json json = embedded_scene(viewer_html(scene));
  EXPECT_EQ(json["audio_src"], "data:audio/wav;base64," + base64_encode(scene.audio_wav.data(), 12));
}

TEST(ViewerPage, Base64MatchesRfc4648Vectors) {
  for (const auto& [plain, encoded] : std::vector<std::pair<std::string, std::string>>{
           {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"foobar", "Zm9vYmFy"}})
    EXPECT_EQ(base64_encode(plain.data(), plain.size()), encoded) << plain;
}

TEST(ViewerPage, RefusesScenesThatDoNotAddUp) {
  auto expect_refused = [](ViewerScene scene, const std::string& words) {
    try {
      viewer_html(scene);
      ADD_FAILURE() << "accepted a scene with " << words;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  ViewerScene short_joints = small_scene();
  short_joints.joints.pop_back();
  expect_refused(short_joints, "joints hold");
  ViewerScene nan = small_scene();
  nan.joints[4] = std::nanf("");
  expect_refused(nan, "NaN");
  ViewerScene bad_parent = small_scene();
  bad_parent.parents = {-1, 2, 0};
  expect_refused(bad_parent, "parent of joint 1");
  ViewerScene both_audio = small_scene();
  both_audio.audio_wav = "RIFF";
  expect_refused(both_audio, "not both");
  ViewerScene bad_contacts = small_scene();
  bad_contacts.contacts.resize(5);
  expect_refused(bad_contacts, "contacts");
}

TEST(ViewerPage, WriteLeavesNoFileWhenTheSceneIsBad) {
  const auto dir = std::filesystem::temp_directory_path() / "troupe_viewer_page_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "viewer.html").string();
  std::filesystem::remove(path);
  ViewerScene bad = small_scene();
  bad.frames = 4;
  EXPECT_THROW(write_viewer(path, bad), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
  write_viewer(path, small_scene());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), viewer_html(small_scene()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace troupe::viewer
