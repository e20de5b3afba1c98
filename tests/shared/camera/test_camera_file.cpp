// Camera description files: the sidecars vigil-sim --record writes (verbatim copies below) load
// into the camera model the simulator used, bit-exactly; a live camera's file (no frames, an
// iidc block) loads; and every check names file, line, key and reason. The round trip through
// the real recorder is tested in tests/hal/replay (it needs hal/sim).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "shared/camera/camera_file.hpp"

namespace vigil::cam {
namespace {

// As hal/sim/recorder.cpp writes it for the demo's pmd1 (vigil-sim --frames 2 --record-truth).
const std::string kPmd =
    R"yaml(# Vigil simulated camera recording; layout and formats: hal/sim/RECORDING.md
format_version: 1
id: pmd1
type: pmd
level: 3
width: 160
height: 120
fps: 10
intrinsics: {fx: 219.7981935563698, fy: 219.7981935563698, cx: 79.5, cy: 59.5}
camera_matrix: [[219.7981935563698, 0, 79.5], [0, 219.7981935563698, 59.5], [0, 0, 1]]
distortion: [0, 0, 0, 0, 0]  # OpenCV order k1 k2 p1 p2 k3
# world = camera_to_world * camera; camera axes as OpenCV (x right, y down, z forward),
# world z up; row-major 4x4
camera_to_world:
  - [-0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]
  - [0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]
  - [0, -0.7871449637362101, -0.6167680326222497, 2.85]
  - [0, 0, 0, 1]
near_m: 0.1
far_m: 7.5
units: {length: m, time: s, angle: rad}
files:  # per-frame file kinds; names in frames[].files
  range_mm: {format: pgm, dtype: uint16, unit: mm, invalid: 0, quantity: "radial range, focal point to surface along the pixel ray"}
  valid: {format: pgm, dtype: uint8, valid: 255, invalid: 0}
  range_m: {format: npy, dtype: float32, unit: m, invalid: "NaN", quantity: "radial range"}
  amplitude: {format: npy, dtype: float32, unit: "1 (normalised 0..1)"}
  truth: {format: pgm, dtype: uint16, quantity: "ground-truth id per pixel"}
truth_ids: {0: none, 1: background, 2: robot, 3: "person", 4: "box"}
frames:  # t = index / fps
  - {index: 0, t: 0.000000000, files: {range_mm: range_mm_000000.pgm, valid: valid_000000.pgm, range_m: range_m_000000.npy, amplitude: amplitude_000000.npy, truth: truth_000000.pgm}}
  - {index: 1, t: 0.100000000, files: {range_mm: range_mm_000001.pgm, valid: valid_000001.pgm, range_m: range_m_000001.npy, amplitude: amplitude_000001.npy, truth: truth_000001.pgm}}
frame_count: 2  # written last: complete
)yaml";

const std::string kColour =
    R"yaml(# Vigil simulated camera recording; layout and formats: hal/sim/RECORDING.md
format_version: 1
id: col1
type: colour
level: 3
width: 640
height: 480
fps: 30
intrinsics: {fx: 320.00000000000006, fy: 320.00000000000006, cx: 319.5, cy: 239.5}
camera_matrix: [[320.00000000000006, 0, 319.5], [0, 320.00000000000006, 239.5], [0, 0, 1]]
distortion: [0, 0, 0, 0, 0]  # OpenCV order k1 k2 p1 p2 k3
camera_to_world:
  - [0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]
  - [0.7071067811865475, -0.43612085828627845, 0.5565955416347133, -1.85]
  - [-0, -0.7871449637362101, -0.6167680326222497, 2.85]
  - [0, 0, 0, 1]
near_m: 0.1
far_m: 10
units: {length: m, time: s, angle: rad}
bayer_pattern: RGGB
files:  # per-frame file kinds; names in frames[].files
  bayer: {format: pgm, dtype: uint8, pattern: RGGB, quantity: "raw mosaic, row 0 R G R G ..., row 1 G B G B ..."}
frames:  # t = index / fps
  - {index: 0, t: 0.000000000, files: {bayer: bayer_000000.pgm}}
  - {index: 1, t: 0.033333333, files: {bayer: bayer_000001.pgm}}
)yaml";

// A live IIDC colour camera: no files, no frames; the iidc block is the IIDC backend's.
const std::string kLive = R"yaml(format_version: 1
id: cam7
type: colour
level: 5
width: 640
height: 480
fps: 15
intrinsics: {fx: 331.5, fy: 330.9, cx: 322.1, cy: 241.7}
distortion: [-0.05, 0.01, 0.0002, -0.0001, 0]
camera_to_world:
  - [1, 0, 0, 0.5]
  - [0, -1, 0, 0.25]
  - [0, 0, -1, 3]
  - [0, 0, 0, 1]
near_m: 0.2
far_m: 8
bayer_pattern: GRBG
iidc: {guid: "0x00b09d0100a1b2c3", mode: FORMAT7_0}
)yaml";

std::string with(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "fixture lacks '" << from << "'";
    return text;
  }
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return -1;
  int line = 1;
  for (std::size_t i = 0; i < at; ++i)
    line += text[i] == '\n';
  return line;
}

// The message parse_camera_file gives for `text` (failing the test if it loads).
std::string error_of(const std::string& text) {
  try {
    parse_camera_file(text, "rec/pmd1/camera.yaml", "rec/pmd1");
  } catch (const config::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded:\n" << text;
  return {};
}

// The message for `text` read as cams/cam7.yaml with relative paths from `dir`; "(loaded)"
// when it loads.
std::string cam7_error(const std::string& text, const std::string& dir) {
  try {
    parse_camera_file(text, "cams/cam7.yaml", dir);
  } catch (const config::Error& e) {
    return e.what();
  }
  return "(loaded)";
}

// "rec/pmd1/camera.yaml:<line of marker>: <rest>"
std::string at_line(const std::string& text, const std::string& marker, const std::string& rest) {
  return "rec/pmd1/camera.yaml:" + std::to_string(line_of(text, marker)) + ": " + rest;
}

TEST(CameraFile, RecorderPmdSidecarIsTheSimulatorsModel) {
  const CameraFile c = parse_camera_file(kPmd, "rec/pmd1/camera.yaml", "rec/pmd1");
  // The demo's pmd1: the PMD preset looking from (1.85, 1.85, 2.85) at (0, 0, 0.8).
  const CameraModel want = pmd_vision_19k(look_at({1.85, 1.85, 2.85}, {0, 0, 0.8}));
  EXPECT_EQ(c.id, "pmd1");
  EXPECT_EQ(c.path, "rec/pmd1/camera.yaml");
  EXPECT_EQ(c.directory, "rec/pmd1");
  EXPECT_EQ(c.level, 3);
  EXPECT_EQ(c.model.type, SensorType::kPmd);
  EXPECT_EQ(c.model.intrinsics.width, 160);
  EXPECT_EQ(c.model.intrinsics.height, 120);
  EXPECT_EQ(c.model.intrinsics.fx, want.intrinsics.fx);  // bit-exact: round-trip digits
  EXPECT_EQ(c.model.intrinsics.fy, want.intrinsics.fy);
  EXPECT_EQ(c.model.intrinsics.cx, want.intrinsics.cx);
  EXPECT_EQ(c.model.intrinsics.cy, want.intrinsics.cy);
  EXPECT_EQ(c.model.intrinsics.k1, 0.0);
  EXPECT_TRUE(c.model.camera_to_world.matrix() == want.camera_to_world.matrix());
  EXPECT_EQ(c.model.near_m, want.near_m);
  EXPECT_EQ(c.model.far_m, want.far_m);
  EXPECT_EQ(c.model.max_range_m, want.max_range_m);  // the sensor's, from the preset
  EXPECT_EQ(c.model.fps, 10.0);
  EXPECT_TRUE(c.complete);
  EXPECT_FALSE(c.iidc);
  for (const FrameFileKind k :
       {FrameFileKind::kRangeMm, FrameFileKind::kValid, FrameFileKind::kRangeM,
        FrameFileKind::kAmplitude, FrameFileKind::kTruth}) {
    EXPECT_TRUE(c.has_kind(k)) << to_string(k);
  }
  EXPECT_FALSE(c.has_kind(FrameFileKind::kBayer));
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.frames[1].index, 1u);
  EXPECT_EQ(c.frames[1].t_s, 0.1);
  EXPECT_EQ(c.frames[1].file(FrameFileKind::kRangeM), "range_m_000001.npy");
  EXPECT_EQ(c.file_path(c.frames[0], FrameFileKind::kValid), "rec/pmd1/valid_000000.pgm");
  EXPECT_EQ(c.frames[0].file(FrameFileKind::kBayer), "");
}

TEST(CameraFile, RecorderColourSidecar) {
  const CameraFile c = parse_camera_file(kColour, "col1/camera.yaml", "");
  EXPECT_EQ(c.model.type, SensorType::kColour);
  EXPECT_EQ(c.model.intrinsics.width, 640);
  EXPECT_EQ(c.model.fps, 30.0);
  EXPECT_EQ(c.model.far_m, 10.0);
  EXPECT_EQ(c.bayer_pattern, wire::BayerPattern::kRggb);
  EXPECT_EQ(c.directory, ".");
  EXPECT_TRUE(c.has_kind(FrameFileKind::kBayer));
  EXPECT_FALSE(c.has_kind(FrameFileKind::kTruth));
  EXPECT_FALSE(c.complete);  // no frame_count: the recording was cut short
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.file_path(c.frames[1], FrameFileKind::kBayer), "./bayer_000001.pgm");
}

TEST(CameraFile, LiveCameraWithIidcBlock) {
  const CameraFile c = parse_camera_file(kLive, "cams/cam7.yaml", "cams");
  EXPECT_TRUE(c.frames.empty());
  EXPECT_FALSE(c.complete);
  EXPECT_EQ(c.bayer_pattern, wire::BayerPattern::kGrbg);
  EXPECT_EQ(c.model.intrinsics.k1, -0.05);
  EXPECT_EQ(c.model.intrinsics.p1, 0.0002);
  EXPECT_EQ(c.model.fps, 15.0);
  EXPECT_EQ(c.model.camera_to_world.translation().z(), 3.0);
  ASSERT_TRUE(c.iidc);
  EXPECT_EQ(c.iidc->get("guid").as_string(), "0x00b09d0100a1b2c3");
  EXPECT_EQ(c.iidc->path(), "iidc");  // the IIDC backend's errors get the key path too
}

TEST(CameraFile, WorkcellAndNodeId) {
  const std::string text = kLive + R"yaml(node_id: 12
workcell:
  monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}
  robot_urdf: ../shared/robot/urdf/staubli_rx160.urdf
  robot_base:
    - [0, -1, 0, 0.5]
    - [1, 0, 0, 0]
    - [0, 0, 1, 0.25]
    - [0, 0, 0, 1]
)yaml";
  const std::string dir = std::string(VIGIL_SOURCE_DIR) + "/boards";
  const CameraFile c = parse_camera_file(text, "cams/cam7.yaml", dir);
  EXPECT_EQ(c.node_id, 12);
  ASSERT_TRUE(c.workcell);
  EXPECT_EQ(c.workcell->monitored_volume.min, geo::Vec3(-2, -2, 0));
  EXPECT_EQ(c.workcell->monitored_volume.max, geo::Vec3(2, 2, 3));
  EXPECT_EQ(c.workcell->robot_urdf,
            std::string(VIGIL_SOURCE_DIR) + "/shared/robot/urdf/staubli_rx160.urdf");
  EXPECT_EQ(c.workcell->robot_base.translation(), geo::Vec3(0.5, 0, 0.25));
  EXPECT_EQ(c.workcell->robot_base.linear()(1, 0), 1.0);
  // Without them: node 1, no workcell (the firmware then refuses the file, saying why).
  const CameraFile bare = parse_camera_file(kLive, "cams/cam7.yaml", "cams");
  EXPECT_EQ(bare.node_id, 1);
  EXPECT_FALSE(bare.workcell);

  auto error = [&](const std::string& t) { return cam7_error(t, dir); };
  const std::string missing = with(text, "staubli_rx160.urdf", "nope.urdf");
  EXPECT_EQ(error(missing), "cams/cam7.yaml:" + std::to_string(line_of(missing, "robot_urdf")) +
                                ": workcell.robot_urdf: URDF file not found: " +
                                std::string(VIGIL_SOURCE_DIR) + "/shared/robot/urdf/nope.urdf");
  const std::string flat = with(text, "max: [2, 2, 3]", "max: [2, 2, 0]");
  EXPECT_EQ(error(flat), "cams/cam7.yaml:" + std::to_string(line_of(flat, "monitored_volume")) +
                             ": workcell.monitored_volume.max: must exceed min on every axis (z: "
                             "max 0 <= min 0)");
  const std::string skew = with(text, "[0, -1, 0, 0.5]", "[0, -1, 0.1, 0.5]");
  EXPECT_NE(error(skew).find("workcell.robot_base: rows 0..2 are not a rotation"),
            std::string::npos)
      << error(skew);
  const std::string node = with(text, "node_id: 12", "node_id: 0");
  EXPECT_EQ(error(node), "cams/cam7.yaml:" + std::to_string(line_of(node, "node_id")) +
                             ": node_id: must be in [1, 65534], got 0");
}

// Guarded volumes (fixed guarding the fusion does not count as unknown): optional boxes inside
// the monitored volume; every bad one is named with its line.
TEST(CameraFile, WorkcellGuardedVolumes) {
  const std::string text = kLive + R"yaml(workcell:
  monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}
  robot_urdf: ../shared/robot/urdf/staubli_rx160.urdf
  guarded_volumes:
    - {min: [-0.5, -0.5, 0], max: [0.5, 0.5, 0.4]}
    - {min: [1, 1, 0], max: [2, 2, 1]}
)yaml";
  const std::string dir = std::string(VIGIL_SOURCE_DIR) + "/boards";
  const CameraFile c = parse_camera_file(text, "cams/cam7.yaml", dir);
  ASSERT_TRUE(c.workcell);
  ASSERT_EQ(c.workcell->guarded_volumes.size(), 2u);
  EXPECT_EQ(c.workcell->guarded_volumes[0].min, geo::Vec3(-0.5, -0.5, 0));
  EXPECT_EQ(c.workcell->guarded_volumes[1].max, geo::Vec3(2, 2, 1));
  auto error = [&](const std::string& t) { return cam7_error(t, dir); };
  const std::string outside = with(text, "max: [2, 2, 1]", "max: [2.5, 2, 1]");
  EXPECT_EQ(error(outside), "cams/cam7.yaml:" + std::to_string(line_of(outside, "[2.5, 2, 1]")) +
                                ": workcell.guarded_volumes[1]: must lie inside the monitored "
                                "volume");
  const std::string flat = with(text, "max: [0.5, 0.5, 0.4]", "max: [0.5, -0.5, 0.4]");
  EXPECT_EQ(error(flat), "cams/cam7.yaml:" + std::to_string(line_of(flat, "[0.5, -0.5, 0.4]")) +
                             ": workcell.guarded_volumes[0].max: must exceed min on every axis "
                             "(y: max -0.5 <= min -0.5)");
  const std::string key = with(text, "{min: [1, 1, 0],", "{mn: [1, 1, 0],");
  EXPECT_NE(error(key).find("workcell.guarded_volumes[1]"), std::string::npos) << error(key);
  std::string many = text;
  for (int i = 0; i < 7; ++i)
    many += "    - {min: [1, 1, 0], max: [2, 2, 1]}\n";
  EXPECT_NE(error(many).find("workcell.guarded_volumes"), std::string::npos) << error(many);
  EXPECT_NE(error(many), "(loaded)");
}

TEST(CameraFile, MissingFileIsNamed) {
  try {
    load_camera_file("/nonexistent/rec/pmd1/camera.yaml");
    FAIL();
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rec/pmd1/camera.yaml: cannot open file"),
              std::string::npos)
        << e.what();
  }
}

struct BadCase {
  const char* name;
  std::string text;
  std::string marker;  // text on the line the error must name ("" = no line)
  std::string rest;    // "key: reason" after the line
};

TEST(CameraFile, EveryCheckNamesFileLineKeyAndReason) {
  const std::string rot_row =
      "  - [-0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]";
  const BadCase cases[] = {
      {"typo", with(kPmd, "height: 120", "heigth: 120"),
       "heigth:", "heigth: unknown key (did you mean 'height'?)"},
      {"type", with(kPmd, "type: pmd", "type: tof"), "type: tof",
       "type: expected one of pmd, colour; got 'tof'"},
      {"version", with(kPmd, "format_version: 1", "format_version: 3"), "format_version",
       "format_version: unsupported format version 3 (this build reads version 1)"},
      {"level", with(kPmd, "level: 3", "level: 6"), "level:", "level: must be in [0, 5], got 6"},
      {"not orthonormal", with(kPmd, rot_row, "  - [-0.7071, 0.4361, -0.5566, 1.85]"),
       "camera_to_world:",
       "camera_to_world: rows 0..2 are not a rotation: |R R^T - I| = 2.282e-05 > 1e-06 (not a "
       "rigid transform"},
      {"reflection",
       with(kPmd, rot_row,
            "  - [0.7071067811865475, -0.43612085828627845, 0.5565955416347133, 1.85]"),
       "camera_to_world:",
       "camera_to_world: the rotation is a reflection (det R = -1), not a rigid transform"},
      {"last row", with(kPmd, "  - [0, 0, 0, 1]", "  - [0, 0, 1, 1]"), "  - [0, 0, 1, 1]",
       "camera_to_world[3]: the last row of a rigid transform must be [0, 0, 0, 1], got [0, 0, 1, "
       "1]"},
      {"millimetres", with(kPmd, "-0.5565955416347133, 1.85]", "-0.5565955416347133, 1850]"),
       "1850]", "camera_to_world[0][3]: translation must be in [-100, 100] m, got 1850"},
      {"camera matrix", with(kPmd, "[0, 219.7981935563698, 59.5]", "[0, 219.7981935563698, 60.5]"),
       "60.5]", "camera_matrix[1][2]: 60.5 does not match intrinsics.cy = 59.5"},
      {"principal point", with(kPmd, "cx: 79.5, cy", "cx: 179.5, cy"),
       "intrinsics:", "intrinsics.cx: principal point x 179.5 lies outside the image width 160"},
      {"fps", with(kPmd, "fps: 10", "fps: 30"), "fps: 30",
       "fps: must be <= 10 (the pmd sensor's maximum), got 30"},
      {"far", with(kPmd, "far_m: 7.5", "far_m: 0.05"), "far_m",
       "far_m: must exceed near_m 0.1, got 0.05"},
      {"units", with(kPmd, "length: m,", "length: mm,"),
       "units:", "units.length: must be 'm' (Vigil files use SI units only), got 'mm'"},
      {"pattern on pmd", with(kPmd, "units:", "bayer_pattern: RGGB\nunits:"), "bayer_pattern",
       "bayer_pattern: a pmd camera has no Bayer pattern"},
      {"kind of the other type",
       with(kPmd, "  truth: {", "  bayer: {format: pgm, dtype: uint8}\n  truth: {"), "  bayer: {",
       "files.bayer: a pmd camera records no bayer files (its kinds: range_mm, valid, "
       "range_m, amplitude, truth)"},
      {"kind format", with(kPmd, "range_m: {format: npy", "range_m: {format: pgm"), "  range_m: {",
       "files.range_m.format: must be npy for range_m files, got 'pgm'"},
      {"frame kind of the other type",
       with(kColour, "{bayer: bayer_000001.pgm}", "{bayer: bayer_000001.pgm, range_m: r.npy}"),
       "index: 1",
       "frames[1].files.range_m: a colour camera records no range_m files (its kinds: "
       "bayer, truth)"},
      {"frame kind undeclared",
       with(kColour, "{bayer: bayer_000001.pgm}", "{bayer: bayer_000001.pgm, truth: t.pgm}"),
       "index: 1", "frames[1].files.truth: kind truth is not declared in files"},
      {"frame lacks a kind", with(kPmd, " amplitude: amplitude_000001.npy,", ""), "index: 1",
       "frames[1].files: missing amplitude (declared in files: every frame has every declared "
       "kind)"},
      {"frame file outside the folder",
       with(kColour, "bayer: bayer_000001.pgm}", "bayer: ../x/bayer_000001.pgm}"), "index: 1",
       "frames[1].files.bayer: must be a file name in the camera's folder (no '/'), got "
       "'../x/bayer_000001.pgm'"},
      {"index order", with(kPmd, "{index: 1,", "{index: 0,"), "t: 0.100000000",
       "frames[1].index: frame indices must increase: 0 does not follow 0"},
      {"time order", with(kPmd, "t: 0.100000000", "t: 0.000000000"), "{index: 1,",
       "frames[1].t: frame times must increase strictly: 0 does not follow 0"},
      {"frame_count", with(kPmd, "frame_count: 2", "frame_count: 3"), "frame_count",
       "frame_count: says 3 frames, the file lists 2"},
      {"frames without files",
       with(kColour,
            "files:  # per-frame file kinds; names in frames[].files\n  bayer: {format: pgm, "
            "dtype: uint8, pattern: RGGB, quantity: \"raw mosaic, row 0 R G R G ..., row 1 G B G B "
            "...\"}\n",
            ""),
       "frames:", "frames: frames need the files section that declares their file kinds"},
      {"pattern mismatch", with(kColour, "bayer_pattern: RGGB", "bayer_pattern: BGGR"),
       "pattern: RGGB", "files.bayer.pattern: 'RGGB' differs from bayer_pattern 'BGGR'"},
      {"id", with(kPmd, "id: pmd1", "id: pmd/1"), "id: pmd/1",
       "id: 'pmd/1' is not a valid camera id"},
  };
  for (const BadCase& c : cases) {
    const std::string msg = error_of(c.text);
    const std::string want = at_line(c.text, c.marker, c.rest);
    EXPECT_EQ(msg.substr(0, want.size()), want) << c.name << "\n  got:  " << msg;
  }
  const std::string iidc = with(kLive, "iidc: {guid: \"0x00b09d0100a1b2c3\", mode: FORMAT7_0}",
                                "iidc: 0x00b09d0100a1b2c3");
  EXPECT_EQ(error_of(iidc), at_line(iidc, "iidc:", "iidc: expected a mapping (guid, mode, ...)"));
  EXPECT_EQ(error_of(with(kPmd, "near_m: 0.1\n", "")),
            "rec/pmd1/camera.yaml: near_m: missing required key");
}

}  // namespace
}  // namespace vigil::cam
