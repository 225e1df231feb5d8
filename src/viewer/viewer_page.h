#pragma once
// viewer.html: one self-contained page (three.js bundled in) that plays a group dance with its
// music from the file system. See docs/viewer.md.
#include <cstdint>
#include <string>
#include <vector>

namespace troupe::viewer {

// What the page shows. Arrays are C-order. Joints are Troupe's Z-up metres (floor in x-y); the
// page draws a point (x, y, z) at three.js's Y-up (x, z, -y).
struct ViewerScene {
  std::string title = "Troupe";
  int dancers = 0;  // C
  int frames = 0;   // T
  double fps = 30.0;
  std::vector<int> parents;         // J entries, -1 for the root (SMPL's 24 for Troupe's motion)
  std::vector<float> joints;        // (C, T, J, 3) joint positions
  std::vector<uint8_t> contacts;    // (C, T, 4), non-zero = that foot is on the floor; empty = none shown
  std::vector<int> contact_joints = {7, 8, 10, 11};  // the joints contacts refer to (SMPL's feet)
  std::string audio_file;           // music beside viewer.html, as a relative URL ("music.wav"), or
  std::string audio_wav;            // the bytes of a WAV file to embed instead (larger page)
  double min_distance = 0.5;        // root pairs closer than this on the floor (metres) are highlighted
  // Parts of the dance `troupe edit` regenerated: those dancers over frames [first, end).
  struct EditedSpan {
    std::vector<int> dancers;
    int first_frame = 0, end_frame = 0;
  };
  std::vector<EditedSpan> edits;
};

// Throws troupe::Error("viewer scene: <problem>") for shapes that disagree, non-finite joints, a
// bad parent index or both kinds of audio.
void validate(const ViewerScene& scene);

// The whole page; validates the scene first.
std::string viewer_html(const ViewerScene& scene);

// Writes viewer_html(scene) to `path` atomically (never a half-written page under that name).
void write_viewer(const std::string& path, const ViewerScene& scene);

}  // namespace troupe::viewer
