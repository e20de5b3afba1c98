// Replay of recordings: frames written by the real recorder (hal/sim/recorder.hpp) from the
// simulator's frame source come back bit-exactly; the camera model survives the round trip;
// range falls back to range_mm, validity to the range, amplitude may be absent; corrupt and
// missing frame files give flagged frames with messages that name the file and the problem;
// open-time problems are exceptions; pacing, loop, index gaps and the ring behave like the
// simulator source; the empty-cell frames come first, once, unpaced; dequeue/enqueue allocate
// nothing. Recordings of vigil-sim itself and files
// written by numpy and OpenCV are read by the ReplayVigilSim and ReplayNumpyOpenCv tests, which
// CTest runs with the recording prepared (tests/hal/replay/CMakeLists.txt).
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in replay_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hal/posix/manual_clock.hpp"
#include "hal/replay/replay_frame_source.hpp"
#include "hal/sim/recorder.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "shared/pipeline/colour_background.hpp"
#include "shared/pipeline/depth_background.hpp"
#include "tests/hal/sim/sim_test_util.hpp"

namespace vigil::replay {
namespace {

namespace fs = std::filesystem;
using cam::FrameFileKind;

// The demo workcell, its colour cameras made 160x120 so that the debug build renders them fast
// (the 640x480 round trip is ReplayVigilSim's).
sim::Scenario small_demo() {
  sim::Scenario s = sim::load_scenario(fs::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml");
  for (sim::CameraSpec& c : s.cameras) {
    if (c.type != cam::SensorType::kColour) continue;
    c.intrinsics.width = 160;
    c.intrinsics.height = 120;
    c.intrinsics.fx = c.intrinsics.fy = 80.0;
    c.intrinsics.cx = 79.5;
    c.intrinsics.cy = 59.5;
  }
  return s;
}

// One recorded frame, as it went into the recorder.
struct Recorded {
  std::vector<float> range, amplitude;
  std::vector<std::uint8_t> valid, bayer;
};

// Records `frames` frames of each camera (the simulator source, pacing off) with the real
// recorder into dir, after `background` frames of the empty cell (declared in the sidecar);
// returns what was recorded per camera.
std::vector<std::vector<Recorded>> record(const fs::path& dir, const std::vector<std::string>& ids,
                                          int frames, bool truth = false, int background = 0) {
  sim::World world(small_demo());
  posix::ManualClock clock;
  std::vector<std::unique_ptr<sim::SimFrameSource>> sources;
  std::vector<sim::RecordedCamera> cams;
  sim::SimSourceOptions o;
  o.pacing = false;
  o.background_frames = background;
  for (const std::string& id : ids) {
    sources.push_back(std::make_unique<sim::SimFrameSource>(world, id, clock, o));
    const sim::CameraSpec& spec = world.scenario().cameras[sources.back()->camera_index()];
    cams.push_back({id, sources.back()->camera(), spec.level,
                    static_cast<std::uint16_t>(sources.back()->camera_index() + 1),
                    static_cast<std::uint64_t>(background)});
  }
  sim::RecorderOptions ro;
  ro.truth = truth;
  ro.seed = world.scenario().seed;
  const sim::Scenario& sc = world.scenario();
  ro.workcell = sim::RecordedWorkcell{sc.monitored_volume, sc.robot.urdf, sc.robot.base_to_world,
                                      sc.guarded_volumes};
  sim::Recorder recorder(dir, cams, ro);
  std::vector<std::vector<Recorded>> out(ids.size());
  for (int k = 0; k < background + frames; ++k) {
    for (std::size_t c = 0; c < ids.size(); ++c) {
      sim::SimFrameSource& s = *sources[c];
      const hal::CaptureResult r = s.dequeue(0);
      EXPECT_EQ(r.status, hal::CaptureStatus::kOk);
      hal::Frame& f = *r.frame;
      Recorded rec;
      std::vector<std::uint16_t> t(s.truth(f).begin(), s.truth(f).end());
      const double t_s = static_cast<double>(f.sequence) / s.info().fps;  // t = index / fps
      if (f.kind == hal::FrameKind::kDepth) {
        rec.range.assign(f.range_m.begin(), f.range_m.end());
        rec.amplitude.assign(f.amplitude.begin(), f.amplitude.end());
        rec.valid.assign(f.confidence.begin(), f.confidence.end());
        recorder.write_depth(c, f.sequence, t_s,
                             {f.width, f.height, rec.range, rec.amplitude, rec.valid, t});
      } else {
        rec.bayer.assign(f.bayer.begin(), f.bayer.end());
        recorder.write_colour(c, f.sequence, t_s, {f.width, f.height, rec.bayer, t});
      }
      out[c].push_back(std::move(rec));
      s.enqueue(f);
    }
  }
  recorder.finish();
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Removes a file kind from a sidecar: its line in `files` and its entry in every frame. (Plain
// string search: std::regex trips GCC 12's -Wmaybe-uninitialized in the sanitizer build.)
void drop_kind(const fs::path& yaml, const std::string& kind) {
  std::string s = slurp(yaml);
  const auto is_token = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.';
  };
  // Erases every occurrence of `lead` followed by a token (or, with to_eol, the rest of the line),
  // keeping `keep` characters of lead.
  const auto erase_all = [&](const std::string& lead, std::size_t keep, bool to_eol) {
    for (std::size_t at = s.find(lead); at != std::string::npos; at = s.find(lead, at + keep)) {
      std::size_t end = at + lead.size();
      if (to_eol) {
        end = std::min(s.find('\n', end), s.size());
      } else {
        while (end < s.size() && is_token(s[end]))
          ++end;
      }
      s.erase(at + keep, end - at - keep);
    }
  };
  erase_all("\n  " + kind + ": {", 0, true);
  erase_all(", " + kind + ": ", 0, false);
  // "{kind: token, " -> "{": the entry and its separator.
  for (std::size_t at = s.find("{" + kind + ": "); at != std::string::npos;
       at = s.find("{" + kind + ": ", at + 1)) {
    std::size_t end = at + kind.size() + 3;
    while (end < s.size() && is_token(s[end]))
      ++end;
    if (s.compare(end, 2, ", ") == 0) s.erase(at + 1, end + 2 - at - 1);
  }
  spit(yaml, s);
}

ReplayOptions unpaced() {
  ReplayOptions o;
  o.pacing = false;
  o.start_ns = 0;
  return o;
}

// The frame as the recording says it: range bit-exact where valid (NaN where not), confidence
// 255/0 as the valid plane, amplitude bit-exact.
void expect_depth_equals(const hal::Frame& f, const Recorded& r) {
  ASSERT_EQ(f.range_m.size(), r.range.size());
  for (std::size_t i = 0; i < r.range.size(); ++i) {
    if (r.valid[i] != 0) {
      ASSERT_EQ(std::memcmp(&f.range_m[i], &r.range[i], 4), 0) << "pixel " << i;
      ASSERT_EQ(f.confidence[i], 255) << "pixel " << i;
    } else {
      ASSERT_TRUE(std::isnan(f.range_m[i])) << "pixel " << i;  // the recorder writes NaN
      ASSERT_EQ(f.confidence[i], 0) << "pixel " << i;
    }
  }
  ASSERT_EQ(f.amplitude.size(), r.amplitude.size());
  EXPECT_EQ(std::memcmp(f.amplitude.data(), r.amplitude.data(), 4 * r.amplitude.size()), 0);
}

TEST(Replay, PmdRecordingComesBackBitExactly) {
  sim::test_util::TempDir dir("vigil_replay_");
  const auto rec = record(dir.path(), {"pmd1"}, 4, true);
  posix::ManualClock clock;
  ReplayFrameSource src((dir.path() / "pmd1/camera.yaml").string(), clock, unpaced());
  EXPECT_EQ(src.info().backend, "replay");
  EXPECT_EQ(src.info().kind, hal::FrameKind::kDepth);
  EXPECT_EQ(src.info().width, 160);
  EXPECT_EQ(src.info().fps, 10.0);
  EXPECT_TRUE(src.has_amplitude());
  EXPECT_TRUE(src.camera().complete);
  EXPECT_TRUE(src.camera().has_kind(FrameFileKind::kTruth));  // recorded, not replayed
  // The camera model survives the round trip bit-exactly.
  sim::World world(small_demo());
  const cam::CameraModel& want = world.cameras()[0];
  const cam::CameraModel& got = src.camera().model;
  EXPECT_EQ(got.type, want.type);
  EXPECT_EQ(std::memcmp(&got.intrinsics, &want.intrinsics, sizeof want.intrinsics), 0);
  EXPECT_TRUE(got.camera_to_world.matrix() == want.camera_to_world.matrix());
  EXPECT_EQ(got.near_m, want.near_m);
  EXPECT_EQ(got.far_m, want.far_m);
  EXPECT_EQ(got.max_range_m, want.max_range_m);
  EXPECT_EQ(got.fps, want.fps);
  EXPECT_EQ(src.camera().level, world.scenario().cameras[0].level);
  EXPECT_EQ(src.camera().node_id, 1);
  // So does the cell: everything vigil-cam needs besides the frames.
  ASSERT_TRUE(src.camera().workcell);
  const cam::Workcell& cell = *src.camera().workcell;
  EXPECT_EQ(cell.monitored_volume.min, world.scenario().monitored_volume.min);
  EXPECT_EQ(cell.monitored_volume.max, world.scenario().monitored_volume.max);
  EXPECT_EQ(cell.robot_urdf, world.scenario().robot.urdf.string());
  EXPECT_TRUE(cell.robot_base.matrix() == world.scenario().robot.base_to_world.matrix());

  for (std::uint64_t k = 0; k < 4; ++k) {
    const hal::CaptureResult r = src.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, k);
    EXPECT_EQ(r.frame->capture_ns, k * 100'000'000u);
    EXPECT_EQ(r.frame->flags, 0u);
    expect_depth_equals(*r.frame, rec[0][k]);
    src.enqueue(*r.frame);
  }
  EXPECT_EQ(src.dequeue(0).status, hal::CaptureStatus::kEnd);
  EXPECT_EQ(src.stats().captured, 4u);
  EXPECT_EQ(src.stats().corrupt, 0u);
  EXPECT_EQ(src.last_error(), "");
}

TEST(Replay, ColourRecordingComesBackBitExactly) {
  sim::test_util::TempDir dir("vigil_replay_");
  const auto rec = record(dir.path(), {"col2"}, 3);
  posix::ManualClock clock;
  ReplayFrameSource src((dir.path() / "col2/camera.yaml").string(), clock, unpaced());
  EXPECT_EQ(src.info().kind, hal::FrameKind::kBayer);
  EXPECT_EQ(src.info().fps, 30.0);
  for (std::uint64_t k = 0; k < 3; ++k) {
    const hal::CaptureResult r = src.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->pattern, hal::BayerPattern::kRggb);
    EXPECT_TRUE(std::equal(r.frame->bayer.begin(), r.frame->bayer.end(), rec[0][k].bayer.begin(),
                           rec[0][k].bayer.end()));
    // t is written with 9 decimals: the capture time keeps the nanosecond.
    EXPECT_EQ(r.frame->capture_ns,
              static_cast<std::uint64_t>(std::llround(static_cast<double>(k) / 30.0 * 1e9)));
    src.enqueue(*r.frame);
  }
  EXPECT_EQ(src.dequeue(0).status, hal::CaptureStatus::kEnd);
}

TEST(Replay, RangeFromMillimetresAndValidityFromRange) {
  sim::test_util::TempDir dir("vigil_replay_");
  const auto rec = record(dir.path(), {"pmd1"}, 1);
  const fs::path yaml = dir.path() / "pmd1/camera.yaml";
  drop_kind(yaml, "range_m");
  drop_kind(yaml, "valid");
  drop_kind(yaml, "amplitude");
  posix::ManualClock clock;
  ReplayFrameSource src(yaml.string(), clock, unpaced());
  EXPECT_FALSE(src.has_amplitude());
  const hal::CaptureResult r = src.dequeue(0);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_TRUE(r.frame->amplitude.empty());  // not measured, not made up
  const Recorded& want = rec[0][0];
  int valid = 0;
  for (std::size_t i = 0; i < want.range.size(); ++i) {
    if (want.valid[i] != 0) {
      ++valid;
      ASSERT_EQ(r.frame->confidence[i], 255) << i;
      ASSERT_NEAR(r.frame->range_m[i], want.range[i], 0.0005 + 1e-6) << i;  // rounded to 1 mm
    } else {
      ASSERT_EQ(r.frame->confidence[i], 0) << i;
      ASSERT_EQ(r.frame->range_m[i], 0.0f) << i;  // 0 mm: invalid
    }
  }
  EXPECT_GT(valid, 10000);
}

TEST(Replay, CorruptAndMissingFilesGiveFlaggedFramesNamingTheFile) {
  sim::test_util::TempDir dir("vigil_replay_");
  const auto rec = record(dir.path(), {"pmd1", "col1"}, 8);
  const fs::path pmd = dir.path() / "pmd1";
  const fs::path col = dir.path() / "col1";
  auto name = [](const char* stem, int k, const char* ext) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s_%06d.%s", stem, k, ext);
    return std::string(buf);
  };
  // 1: truncated .npy; 2: valid PGM with maxval 1000; 3: bad .npy magic; 4: wrong shape;
  // 5: amplitude missing; 6: a valid value that is neither 0 nor 255; 0 and 7 intact.
  std::string s = slurp(pmd / name("range_m", 1, "npy"));
  spit(pmd / name("range_m", 1, "npy"), s.substr(0, s.size() - 100));
  s = slurp(pmd / name("valid", 2, "pgm"));
  s.replace(s.find("\n255\n"), 5, "\n1000\n");
  spit(pmd / name("valid", 2, "pgm"), s);
  s = slurp(pmd / name("range_m", 3, "npy"));
  s[1] = 'X';
  spit(pmd / name("range_m", 3, "npy"), s);
  std::vector<float> narrow(120 * 150, 1.0f);
  sim::write_npy(pmd / name("range_m", 4, "npy"), 120, 150, narrow);
  fs::remove(pmd / name("amplitude", 5, "npy"));
  s = slurp(pmd / name("valid", 6, "pgm"));
  s[s.size() - (120 * 160 - (117 * 160 + 153))] = 17;  // row 117, column 153
  spit(pmd / name("valid", 6, "pgm"), s);
  // colour: 1 truncated PGM, 2 a P2 file, 4 missing.
  s = slurp(col / name("bayer", 1, "pgm"));
  spit(col / name("bayer", 1, "pgm"), s.substr(0, s.size() - 1000));
  spit(col / name("bayer", 2, "pgm"), "P2\n160 120\n255\n0 0 0\n");
  fs::remove(col / name("bayer", 4, "pgm"));

  const std::string d = pmd.string() + "/";
  const std::string expected[8] = {
      "",
      d + "range_m_000001.npy: truncated: 76700 of 76800 data bytes",
      d + "valid_000002.pgm: maxval 1000 != 255 (8-bit image expected)",
      d + "range_m_000003.npy: not a .npy file: bad magic (expected \\x93NUMPY)",
      d + "range_m_000004.npy: shape (120, 150) != (120, 160)",
      d + "amplitude_000005.npy: cannot open: No such file or directory",
      d + "valid_000006.pgm: value 17 at pixel (153, 117), expected 0 (invalid) or 255 (valid)",
      ""};
  posix::ManualClock clock;
  ReplayFrameSource src((pmd / "camera.yaml").string(), clock, unpaced());
  std::uint64_t corrupt = 0;
  for (int k = 0; k < 8; ++k) {
    const hal::CaptureResult r = src.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk) << k;
    const hal::Frame& f = *r.frame;
    EXPECT_EQ(f.sequence, static_cast<std::uint64_t>(k));
    if (expected[k].empty()) {
      EXPECT_EQ(f.flags, 0u) << k;
      expect_depth_equals(f, rec[0][static_cast<std::size_t>(k)]);
    } else {
      ++corrupt;
      EXPECT_EQ(f.flags, hal::frame_flag::kCorrupt) << k;
      EXPECT_EQ(src.last_error(), expected[k]) << k;
      EXPECT_EQ(src.stats().corrupt, corrupt);
      // Nothing of it may pass for a measurement.
      EXPECT_TRUE(
          std::all_of(f.confidence.begin(), f.confidence.end(), [](auto c) { return c == 0; }));
      EXPECT_TRUE(
          std::all_of(f.range_m.begin(), f.range_m.end(), [](float v) { return std::isnan(v); }));
    }
    src.enqueue(*r.frame);
  }
  EXPECT_EQ(src.stats().captured, 8u);
  EXPECT_EQ(src.dequeue(0).status, hal::CaptureStatus::kEnd);

  const std::string c = col.string() + "/";
  ReplayFrameSource colour((col / "camera.yaml").string(), clock, unpaced());
  const std::string colour_expected[5] = {
      "", c + "bayer_000001.pgm: truncated: 18200 of 19200 sample bytes",
      c + "bayer_000002.pgm: not a binary PGM: magic 'P2', expected 'P5'", "",
      c + "bayer_000004.pgm: cannot open: No such file or directory"};
  for (int k = 0; k < 5; ++k) {
    const hal::CaptureResult r = colour.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk) << k;
    const bool bad = !colour_expected[k].empty();
    EXPECT_EQ(r.frame->flags, bad ? hal::frame_flag::kCorrupt : 0u) << k;
    if (bad) {
      EXPECT_EQ(colour.last_error(), colour_expected[k]);
    } else {
      EXPECT_TRUE(std::equal(r.frame->bayer.begin(), r.frame->bayer.end(),
                             rec[1][static_cast<std::size_t>(k)].bayer.begin()));
    }
    colour.enqueue(*r.frame);
  }
  EXPECT_EQ(colour.stats().corrupt, 3u);
}

std::string open_error(const fs::path& yaml) {
  posix::ManualClock clock;
  try {
    ReplayFrameSource src(yaml.string(), clock);
  } catch (const config::Error& e) {
    return e.what();
  }
  return "(opened)";
}

TEST(Replay, OpenProblemsAreExceptionsNamingTheFile) {
  sim::test_util::TempDir dir("vigil_replay_");
  record(dir.path(), {"pmd1", "col1"}, 1);
  const fs::path pmd = dir.path() / "pmd1/camera.yaml";
  const fs::path col = dir.path() / "col1/camera.yaml";

  EXPECT_EQ(
      open_error(dir.path() / "nope/camera.yaml"),
      (dir.path() / "nope/camera.yaml").string() + ": cannot open file: No such file or directory");
  const std::string original = slurp(pmd);
  spit(pmd, original + "frames: [\n");
  EXPECT_NE(open_error(pmd).find(pmd.string() + ":"), std::string::npos);
  EXPECT_NE(open_error(pmd).find("YAML syntax error"), std::string::npos) << open_error(pmd);

  // A frame referencing a kind the camera type lacks.
  std::string s = original;
  s.replace(s.find("files: {range_mm:"), 17, "files: {bayer: bayer_000000.pgm, range_mm:");
  spit(pmd, s);
  EXPECT_NE(open_error(pmd).find("frames[0].files.bayer: a pmd camera records no bayer files"),
            std::string::npos)
      << open_error(pmd);

  // Frames without the kinds replay needs.
  spit(pmd, original);
  drop_kind(pmd, "range_m");
  drop_kind(pmd, "range_mm");
  EXPECT_EQ(
      open_error(pmd),
      pmd.string() + ": files: a pmd recording needs range_m or range_mm files to be replayed");

  // A live camera's file: nothing to replay.
  s = slurp(col);
  s = s.substr(0, s.find("files:"));
  spit(col, s);
  EXPECT_EQ(open_error(col),
            col.string() + ": frames: lists no frames: nothing to replay (a live camera's file?)");

  posix::ManualClock clock;
  ReplayOptions o;
  o.ring_size = 0;
  spit(pmd, original);
  EXPECT_THROW(ReplayFrameSource(pmd.string(), clock, o), std::invalid_argument);
}

TEST(Replay, PacingLoopAndIndexGaps) {
  sim::test_util::TempDir dir("vigil_replay_");
  record(dir.path(), {"pmd1"}, 3);
  const fs::path yaml = dir.path() / "pmd1/camera.yaml";
  posix::ManualClock clock(0);
  ReplayOptions o;
  o.loop = true;
  o.start_ns = 2'000'000'000;
  ReplayFrameSource src(yaml.string(), clock, o);
  // Loop period: 0.2 s recorded + one frame period 0.1 s.
  for (std::uint64_t k = 0; k < 7; ++k) {
    const hal::CaptureResult r = src.dequeue(10'000'000'000);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, k);
    EXPECT_EQ(r.frame->capture_ns, 2'000'000'000u + k * 100'000'000u);
    EXPECT_EQ(clock.now_ns(), r.frame->capture_ns);  // paced: slept until its time
    EXPECT_EQ(r.frame->flags, 0u);
    src.enqueue(*r.frame);
  }
  EXPECT_EQ(src.dequeue(50'000'000).status, hal::CaptureStatus::kTimeout);
  clock.set(src.capture_ns(12) + 5);  // stalled: 7..11 dropped
  hal::CaptureResult r = src.dequeue(0);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 12u);
  EXPECT_EQ(r.frame->flags, hal::frame_flag::kAfterDrop);
  EXPECT_EQ(src.stats().dropped, 5u);
  src.enqueue(*r.frame);

  // Recorded indices 0, 5, 6: a gap in the recording is flagged too.
  std::string s = slurp(yaml);
  s.replace(s.find("{index: 1,"), 10, "{index: 5,");
  s.replace(s.find("{index: 2,"), 10, "{index: 6,");
  spit(yaml, s);
  ReplayFrameSource gap(yaml.string(), clock, unpaced());
  const std::uint32_t flags[3] = {0, hal::frame_flag::kAfterDrop, 0};
  const std::uint64_t seqs[3] = {0, 5, 6};
  for (int k = 0; k < 3; ++k) {
    r = gap.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, seqs[k]);
    EXPECT_EQ(r.frame->flags, flags[k]);
    gap.enqueue(*r.frame);
  }
  EXPECT_EQ(gap.stats().dropped, 0u);  // not dropped here: missing from the recording
}

// The empty-cell frames (background_frames in the sidecar) come first, once, at once (not
// paced: start-up), bit-exact as recorded; the cell in operation is paced and looped without
// them, its sequence numbers and times continuing from the recording's.
TEST(Replay, EmptyCellFramesComeFirstOnceAndUnpaced) {
  sim::test_util::TempDir dir("vigil_replay_");
  const auto recorded = record(dir.path(), {"pmd1"}, 3, false, 2);
  const fs::path yaml = dir.path() / "pmd1/camera.yaml";
  EXPECT_NE(slurp(yaml).find("\nbackground_frames: 2"), std::string::npos);
  posix::ManualClock clock(0);
  ReplayOptions o;
  o.loop = true;
  o.start_ns = 2'000'000'000;
  ReplayFrameSource src(yaml.string(), clock, o);
  EXPECT_EQ(src.background_frames(), 2u);
  for (std::uint64_t k = 0; k < 2; ++k) {
    const hal::CaptureResult r = src.dequeue(0);  // due at 2.0 s, 2.1 s: delivered now
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, k);
    EXPECT_EQ(r.frame->flags, 0u);
    EXPECT_EQ(clock.now_ns(), 0u);
    expect_depth_equals(*r.frame, recorded[0][k]);
    src.enqueue(*r.frame);
  }
  // Recorded frames 2, 3, 4, then frames 2, 3, 4 again (loop period 0.2 s + 0.1 s).
  for (std::uint64_t k = 2; k < 9; ++k) {
    const hal::CaptureResult r = src.dequeue(10'000'000'000);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, k);
    EXPECT_EQ(r.frame->capture_ns, 2'000'000'000u + k * 100'000'000u);
    EXPECT_EQ(clock.now_ns(), r.frame->capture_ns);  // paced
    EXPECT_EQ(r.frame->flags, 0u);
    expect_depth_equals(*r.frame, recorded[0][2 + (k - 2) % 3]);
    src.enqueue(*r.frame);
  }
  EXPECT_EQ(src.stats().dropped, 0u);

  // A sidecar claiming more empty-cell frames than it lists is refused, naming file and key.
  std::string s = slurp(yaml);
  s.replace(s.find("background_frames: 2"), 20, "background_frames: 9");
  spit(yaml, s);
  try {
    ReplayFrameSource bad(yaml.string(), clock, unpaced());
    ADD_FAILURE() << "accepted 9 empty-cell frames of 5";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("background_frames"), std::string::npos) << e.what();
  }
}

TEST(Replay, RingRunsOutAndRejectsForeignFrames) {
  sim::test_util::TempDir dir("vigil_replay_");
  record(dir.path(), {"pmd1"}, 3);
  posix::ManualClock clock;
  ReplayOptions o = unpaced();
  o.ring_size = 2;
  ReplayFrameSource src((dir.path() / "pmd1/camera.yaml").string(), clock, o);
  const hal::CaptureResult a = src.dequeue(0);
  const hal::CaptureResult b = src.dequeue(0);
  ASSERT_EQ(b.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(src.dequeue(0).status, hal::CaptureStatus::kNoBuffer);
  hal::Frame copy = *a.frame;
  src.enqueue(copy);
  EXPECT_EQ(src.usage_errors(), 1u);
  src.enqueue(*a.frame);
  const hal::CaptureResult c = src.dequeue(0);
  ASSERT_EQ(c.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(c.frame->sequence, 2u);
}

void expect_no_allocations(const char* id) {
  sim::test_util::TempDir dir("vigil_replay_");
  record(dir.path(), {id}, 4);
  const fs::path cam_dir = dir.path() / id;
  // One corrupt frame in the loop: formatting its message allocates nothing either.
  for (const auto& e : fs::directory_iterator(cam_dir)) {
    const std::string n = e.path().filename().string();
    if (n.find("_000002.") != std::string::npos && n.find("amplitude") == std::string::npos) {
      fs::resize_file(e.path(), 40);
    }
  }
  posix::ManualClock clock;
  ReplayOptions o;
  o.loop = true;
  ReplayFrameSource src((cam_dir / "camera.yaml").string(), clock, o);
  const vigil::test::AllocationScope scope;
  int ok = 0;
  for (int k = 0; k < 200; ++k) {
    const hal::CaptureResult r = src.dequeue(1'000'000'000);
    if (r.status != hal::CaptureStatus::kOk) break;
    ++ok;
    src.enqueue(*r.frame);
  }
  EXPECT_EQ(scope.count(), 0) << id;
  EXPECT_EQ(ok, 200);
  EXPECT_EQ(src.stats().corrupt, 50u);
  EXPECT_NE(src.last_error().find("_000002."), std::string_view::npos) << src.last_error();
}

TEST(Replay, PmdDequeueEnqueueAllocateNothing) {
  expect_no_allocations("pmd2");
}

TEST(Replay, ColourDequeueEnqueueAllocateNothing) {
  expect_no_allocations("col1");
}

// --- recordings made by other writers (CTest provides them; skipped when run alone) -----------

// vigil-sim --record of the demo (full-size cameras): each camera's replay equals the frames the
// simulator source renders live for the same scenario.
TEST(ReplayVigilSim, RecordingEqualsTheLiveSimulator) {
  const char* dir = std::getenv("VIGIL_REPLAY_VIGIL_SIM_DIR");
  if (dir == nullptr) GTEST_SKIP() << "run through CTest (replay_vigil_sim_recording)";
  sim::World world(sim::load_scenario(fs::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml"));
  posix::ManualClock clock;
  for (const char* id : {"pmd1", "col2"}) {
    ReplayFrameSource replay((fs::path(dir) / id / "camera.yaml").string(), clock, unpaced());
    // vigil-sim records the empty cell first, as many frames as the camera's pipeline learns
    // from, rendered as the live source renders its background frames.
    const int background = std::string(id) == "pmd1" ? pipeline::DepthLearnParams{}.frames
                                                     : pipeline::ColourLearnParams{}.frames;
    EXPECT_EQ(replay.background_frames(), static_cast<std::uint64_t>(background)) << id;
    sim::SimSourceOptions so;
    so.pacing = false;
    so.background_frames = static_cast<int>(replay.background_frames());
    sim::SimFrameSource live(world, id, clock, so);
    EXPECT_TRUE(replay.camera().complete);
    EXPECT_EQ(replay.camera().node_id, live.camera_index() + 1);
    ASSERT_TRUE(replay.camera().workcell);
    EXPECT_EQ(replay.camera().workcell->robot_urdf, world.scenario().robot.urdf.string());
    int frames = 0;
    for (;;) {
      const hal::CaptureResult r = replay.dequeue(0);
      if (r.status == hal::CaptureStatus::kEnd) break;
      ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
      const hal::CaptureResult l = live.dequeue(0);
      ASSERT_EQ(l.status, hal::CaptureStatus::kOk);
      const hal::Frame& a = *r.frame;
      const hal::Frame& b = *l.frame;
      EXPECT_EQ(a.flags, 0u) << replay.last_error();
      EXPECT_EQ(a.sequence, b.sequence);
      if (a.kind == hal::FrameKind::kDepth) {
        for (std::size_t i = 0; i < a.range_m.size(); ++i) {
          ASSERT_EQ(a.confidence[i], b.confidence[i]) << id << " pixel " << i;
          if (b.confidence[i] != 0) {
            ASSERT_EQ(a.range_m[i], b.range_m[i]) << id << " pixel " << i;
          }
        }
        EXPECT_EQ(std::memcmp(a.amplitude.data(), b.amplitude.data(), 4 * a.amplitude.size()), 0);
      } else {
        EXPECT_TRUE(std::equal(a.bayer.begin(), a.bayer.end(), b.bayer.begin(), b.bayer.end()));
      }
      replay.enqueue(*r.frame);
      live.enqueue(*l.frame);
      ++frames;
    }
    EXPECT_GE(frames, background + 2) << id;
  }
}

// Files written by numpy (np.save) and OpenCV (cv2.imwrite) from formulas that the test
// recomputes (tests/hal/replay/write_numpy_recording.py).
TEST(ReplayNumpyOpenCv, IndependentWritersAreRead) {
  const char* dir = std::getenv("VIGIL_REPLAY_NUMPY_DIR");
  if (dir == nullptr) GTEST_SKIP() << "run through CTest (replay_numpy_opencv)";
  posix::ManualClock clock;
  for (const char* id : {"pmd_npy", "pmd_mm"}) {
    ReplayFrameSource src((fs::path(dir) / id / "camera.yaml").string(), clock, unpaced());
    const bool npy = std::string(id) == "pmd_npy";
    for (int k = 0; k < 2; ++k) {
      const hal::CaptureResult r = src.dequeue(0);
      ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
      const hal::Frame& f = *r.frame;
      ASSERT_EQ(f.flags, 0u) << src.last_error();
      for (int y = 0; y < 120; ++y) {
        for (int x = 0; x < 160; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * 160 + x;
          const bool valid = (x + y + k) % 7 != 0;
          const float range = 0.5f + 0.01f * static_cast<float>(x) + 0.02f * static_cast<float>(y) +
                              0.1f * static_cast<float>(k);
          ASSERT_EQ(f.confidence[i], valid ? 255 : 0) << id << " " << x << "," << y;
          if (!valid) continue;
          if (npy) {
            ASSERT_EQ(f.range_m[i], range) << x << "," << y;
            ASSERT_EQ(f.amplitude[i], static_cast<float>(x) / 160.0f) << x << "," << y;
          } else {
            ASSERT_NEAR(f.range_m[i], range, 0.0005 + 1e-6) << x << "," << y;
          }
        }
      }
      src.enqueue(*r.frame);
    }
  }
  ReplayFrameSource colour((fs::path(dir) / "col" / "camera.yaml").string(), clock, unpaced());
  const hal::CaptureResult r = colour.dequeue(0);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  ASSERT_EQ(r.frame->flags, 0u) << colour.last_error();
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      ASSERT_EQ(r.frame->bayer[static_cast<std::size_t>(y) * 640 + x], (7 * x + 3 * y) % 256);
    }
  }
}

}  // namespace
}  // namespace vigil::replay
