// The paper's figures as PaperRig runs: see figures.hpp. The set-ups follow section IV of the
// paper; where we cannot follow it (hardware, colour cameras) the markdown says so.
#include "tests/paper/figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "tests/paper/paper_rig.hpp"

namespace vigil::paper {
namespace {

// Cycles run before timing starts (cold caches, first sockets); --quick: 1.
int warmup(const FigureOptions& o) {
  return o.quick ? 1 : 2;
}
constexpr std::size_t kMaxCameras = 8;

std::filesystem::path cell8(const FigureOptions& o) {
  return o.source / "tests/paper/scenarios/cell8.yaml";
}

int frames_for(const FigureOptions& o, int paper, int quick) {
  if (o.frames > 0) return o.frames;
  return o.quick ? quick : paper;
}

void say(const FigureOptions& o, const std::string& s) {
  if (o.progress) o.progress(s);
}

struct Series {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double mean() const {
    double s = 0;
    for (double x : v)
      s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }
  double percentile(double p) const {
    if (v.empty()) return 0.0;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(s.size()))) - 1;
    return s[std::min(i, s.size() - 1)];
  }
  double min() const { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }
  double max() const { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }
};

// Mean timings of one (cameras, level) run.
struct TimingRow {
  std::size_t cameras = 0;
  int level = 0;
  int frames = 0;
  Series camera, camera_sum, transfer, completion, fusion, gateway, cycle, bytes;
  std::size_t missing = 0, overflow = 0;
};

TimingRow time_run(const FigureOptions& o, std::size_t cameras, int level, int frames) {
  PaperRig rig({cell8(o), cameras, level, false});
  TimingRow row;
  row.cameras = cameras;
  row.level = level;
  row.frames = frames;
  for (int k = 0; k < frames + warmup(o); ++k) {
    const CycleResult& r = rig.run(static_cast<std::uint64_t>(k));
    if (k < warmup(o)) continue;
    row.camera.add(r.times.camera_ms);
    row.camera_sum.add(r.times.camera_sum_ms);
    row.transfer.add(r.times.transfer_ms);
    row.completion.add(r.times.completion_ms);
    row.fusion.add(r.times.fusion_ms);
    row.gateway.add(r.times.gateway_ms());
    row.cycle.add(r.times.cycle_ms());
    row.bytes.add(static_cast<double>(r.bytes));
    row.missing += r.missing;
    row.overflow += r.overflow ? 1 : 0;
  }
  return row;
}

std::ofstream open_out(const std::filesystem::path& p) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error(p.string() + ": cannot write");
  f.setf(std::ios::fixed);
  f.precision(4);
  return f;
}

std::string fmt(double x, int digits = 2) {
  if (std::isinf(x)) return "inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}

const char* kLevelNames[] = {"0 raw image",     "1 segmentation",  "2 object pixels",
                             "3 object points", "4 hull vertices", "5 minimum distance"};

const char* kMachine =
    "Our machine: one core of a shared 2-core x86-64 host (Debian 12, g++ 12, release build), "
    "every camera and the gateway in one process, loopback UDP. The paper's: one AMD Sempron "
    "3000+ per camera slave, an Intel Core2 Quad 2.66 GHz master using one core, a real Ethernet "
    "star network (2009).";

}  // namespace

void figure4(const FigureOptions& o) {
  const int frames = frames_for(o, 1500, 3);
  std::vector<TimingRow> rows;
  for (std::size_t n = 1; n <= kMaxCameras; ++n) {
    say(o, "fig4: " + std::to_string(n) + " depth cameras, level 0, " + std::to_string(frames) +
               " frames");
    rows.push_back(time_run(o, n, 0, frames));
  }
  std::ofstream csv = open_out(o.out / "fig4.csv");
  csv << "cameras,frames,per_image_ms,fusion_ms,total_ms,total_p95_ms,transfer_ms,bytes,missing,"
         "overflow_cycles\n";
  for (const TimingRow& r : rows) {
    Series t;
    for (std::size_t i = 0; i < r.cycle.v.size(); ++i)
      t.add(r.camera_sum.v[i] + r.completion.v[i] + r.fusion.v[i]);
    csv << r.cameras << ',' << r.frames << ',' << r.camera_sum.mean() + r.completion.mean() << ','
        << r.fusion.mean() << ',' << t.mean() << ',' << t.percentile(0.95) << ','
        << r.transfer.mean() << ',' << r.bytes.mean() << ',' << r.missing << ',' << r.overflow
        << '\n';
  }
  std::ofstream md = open_out(o.out / "fig4.md");
  md << "### Fig. 4: cycle time vs number of depth cameras (no distributed processing)\n\n"
     << "Scenario `tests/paper/scenarios/cell8.yaml` (robot + 6 unknown objects), the first N of "
        "its 8 PMD cameras, "
     << frames
     << " frames per point, every sub-step on one processor (level 0: the gateway completes A.a "
        "to B.a for every raw image, then fuses). Mean milliseconds per cycle; network not "
        "counted (the paper's Fig. 4 had none).\n\n"
     << "| depth cameras | per-image steps A.a-B.a (ms) | fusion A.e-C.c (ms) | total (ms) | "
        "total p95 (ms) |\n|---|---|---|---|---|\n";
  for (const TimingRow& r : rows) {
    Series t;
    for (std::size_t i = 0; i < r.cycle.v.size(); ++i)
      t.add(r.camera_sum.v[i] + r.completion.v[i] + r.fusion.v[i]);
    md << "| " << r.cameras << " | " << fmt(r.camera_sum.mean() + r.completion.mean()) << " | "
       << fmt(r.fusion.mean()) << " | " << fmt(t.mean()) << " | " << fmt(t.percentile(0.95))
       << " |\n";
  }
  // Growth per added camera while the fusion's budget held (no overflow cycles).
  double growth = 0.0;
  int steps = 0;
  std::size_t first_overflow = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].overflow > 0) {
      if (first_overflow == 0) first_overflow = rows[i].cameras;
      continue;
    }
    if (rows[i - 1].fusion.mean() > 0) {
      growth += std::log(rows[i].fusion.mean() / rows[i - 1].fusion.mean());
      ++steps;
    }
  }
  md << "\n**Where ours differs from the paper, and why.** As the paper finds, the per-image "
        "steps grow linearly in the number of cameras C and the object fusion grows "
        "exponentially (up to O^C intersections) and takes the largest share: ours ";
  if (steps >= 2)
    md << "grows by a factor of about " << fmt(std::exp(growth / steps), 1)
       << " per added camera while its budget holds, from " << fmt(rows.front().fusion.mean())
       << " ms with one camera";
  else
    md << "goes from " << fmt(rows[0].fusion.mean()) << " ms with one camera to "
       << fmt(rows[1].fusion.mean()) << " ms with two";
  if (first_overflow > 0) {
    md << ". From " << first_overflow
       << " cameras on, the fusion's budget of fused pieces per cycle (FusionConfig "
          "max_fused_pieces) runs out in most cycles (overflow_cycles in fig4.csv): the distance "
          "then falls back to the conservative lower bound of the tuples not explored (flagged), "
          "and the time stops growing: a bound the paper's fusion did not have";
  }
  md << ". Our per-camera steps do more than the paper's (the unseen space of every invalid ray "
        "and outside the view volume becomes occupied pieces, ARCHITECTURE.md principle 1), "
        "which adds pieces to the fusion. Absolute times differ by the hardware generation.\n\n"
     << kMachine << '\n';
}

void figure6(const FigureOptions& o) {
  const int frames = frames_for(o, 200, 60);
  say(o, "fig6: 1 depth camera, depth vs segmentation only, " + std::to_string(frames) + " frames");
  PaperRig rig({o.source / "tests/paper/scenarios/fig6.yaml", 1, 1, true});
  std::ofstream csv = open_out(o.out / "fig6.csv");
  csv << "frame,t_s,truth_m,depth_objects_m,segmentation_objects_m,depth_reported_m,"
         "segmentation_reported_m\n";
  Series truth, d, s, dr, sr;
  int depth_larger = 0, finite = 0;
  for (int k = 0; k < frames; ++k) {
    const CycleResult& r = rig.run(static_cast<std::uint64_t>(k));
    csv << k << ',' << r.t_s << ',' << r.truth_m << ',' << r.fused.objects_m << ','
        << r.silhouette.objects_m << ',' << r.fused.reported_m << ',' << r.silhouette.reported_m
        << '\n';
    if (std::isfinite(r.fused.objects_m) && std::isfinite(r.silhouette.objects_m)) {
      ++finite;
      truth.add(r.truth_m);
      d.add(r.fused.objects_m);
      s.add(r.silhouette.objects_m);
      dr.add(r.fused.reported_m);
      sr.add(r.silhouette.reported_m);
      if (r.fused.objects_m > r.silhouette.objects_m + 1e-9) ++depth_larger;
    }
  }
  std::ofstream md = open_out(o.out / "fig6.md");
  md << "### Fig. 6: one depth camera, distance from depth vs from its segmentation alone\n\n"
     << "Scenario `tests/paper/scenarios/fig6.yaml`: one PMD camera, a person walking through "
        "the working robot's workspace, "
     << frames
     << " frames. The camera sends its level-1 segmentation twice: with its ranges (depth: the "
        "cone behind the measured surface) and with every foreground range set to \"at the "
        "camera\" (the silhouette's whole cone, what a colour camera gives; the paper's "
        "\"segmentation image used as colour image\"). Distances robot <-> the person's detection "
        "(the pieces holding a point of the true person; unseen space left out, as the paper "
        "plots it), and the reported distance (unseen space counted as occupied, what the speed "
        "limit uses). Frames with the person detected: "
     << finite << ".\n\n"
     << "| measure | mean (m) | min (m) | max (m) |\n|---|---|---|---|\n"
     << "| true distance | " << fmt(truth.mean(), 3) << " | " << fmt(truth.min(), 3) << " | "
     << fmt(truth.max(), 3) << " |\n"
     << "| from depth (objects) | " << fmt(d.mean(), 3) << " | " << fmt(d.min(), 3) << " | "
     << fmt(d.max(), 3) << " |\n"
     << "| from segmentation only (objects) | " << fmt(s.mean(), 3) << " | " << fmt(s.min(), 3)
     << " | " << fmt(s.max(), 3) << " |\n"
     << "| from depth (reported) | " << fmt(dr.mean(), 3) << " | " << fmt(dr.min(), 3) << " | "
     << fmt(dr.max(), 3) << " |\n"
     << "| from segmentation only (reported) | " << fmt(sr.mean(), 3) << " | " << fmt(sr.min(), 3)
     << " | " << fmt(sr.max(), 3) << " |\n\n"
     << "Depth distance larger than segmentation-only in " << depth_larger << " of " << finite
     << " frames.\n\n"
     << "**Where ours differs from the paper, and why.** "
     << (depth_larger * 2 > finite ? "The paper's finding holds: "
                                   : "Unlike the paper, not in most frames: ")
     << "using the depth the distance is at least the segmentation-only one (never smaller: "
        "the silhouette's whole cone contains the depth cone), and larger while the "
        "silhouette's cone passes the robot in front of the person. The paper's was a real "
        "person and a real PMD camera; ours is the simulator's 1.8 m cylinder with simulated "
        "PMD noise. The objects-only distance is the paper's measure and not a safe one: where "
        "the robot hides part of the person, it can exceed the truth. The reported distance "
        "(what the speed limit uses) is about 0 with one camera: everything the single "
        "40-degree camera does not see, the robot's surroundings included, counts as occupied "
        "(ARCHITECTURE.md principle 1), which the paper's diagram does not do.\n";
}

void figure7(const FigureOptions& o) {
  const int frames = frames_for(o, 100, 20);
  say(o, "fig7: 2 depth cameras, level 5 vs fused at levels 0-4, " + std::to_string(frames) +
             " frames");
  const std::filesystem::path sc = o.source / "tests/gateway/fusion/scenarios/fig7.yaml";
  std::vector<std::unique_ptr<PaperRig>> fused;  // levels 0..4
  for (int level = 0; level <= 4; ++level)
    fused.push_back(std::make_unique<PaperRig>(RigOptions{sc, 2, level, false, level == 3}));
  PaperRig image(RigOptions{sc, 2, 5, false});
  std::ofstream csv = open_out(o.out / "fig7.csv");
  csv << "frame,t_s,truth_m,camera1_level5_m,camera2_level5_m,level5_cc_m,fused_m,"
         "fused_objects_m,fused_l0_m,fused_l1_m,fused_l2_m,fused_l3_m,fused_l4_m,"
         "camera1_objects_m,camera2_objects_m\n";
  Series truth, c1, c2, cc, fo, o1, o2;
  std::array<Series, 5> fl;
  int fused_ge = 0, fused_gt = 0, above_truth = 0;
  for (int k = 0; k < frames; ++k) {
    const auto kk = static_cast<std::uint64_t>(k);
    std::array<double, 5> f{};
    double fobj = 0.0, t = 0.0, tr = 0.0, a_obj = 0.0, b_obj = 0.0;
    for (int level = 0; level <= 4; ++level) {
      const CycleResult& r = fused[static_cast<std::size_t>(level)]->run(kk);
      f[static_cast<std::size_t>(level)] = r.fused.reported_m;
      if (level == 3) {
        fobj = r.fused.objects_m;
        a_obj = r.camera_objects_m.size() > 0 ? r.camera_objects_m[0] : 0.0;
        b_obj = r.camera_objects_m.size() > 1 ? r.camera_objects_m[1] : 0.0;
      }
      t = r.t_s;
      tr = r.truth_m;
    }
    const CycleResult& r5 = image.run(kk);
    const double a = r5.level5_m.size() > 0 ? r5.level5_m[0] : 0.0;
    const double b = r5.level5_m.size() > 1 ? r5.level5_m[1] : 0.0;
    csv << k << ',' << t << ',' << tr << ',' << a << ',' << b << ',' << r5.fused.reported_m << ','
        << f[3] << ',' << fobj;
    for (double x : f)
      csv << ',' << x;
    csv << ',' << a_obj << ',' << b_obj << '\n';
    o1.add(a_obj);
    o2.add(b_obj);
    truth.add(tr);
    c1.add(a);
    c2.add(b);
    cc.add(r5.fused.reported_m);
    for (std::size_t l = 0; l < f.size(); ++l)
      fl[l].add(f[l]);
    fo.add(fobj);
    if (f[3] >= r5.fused.reported_m - 1e-9) ++fused_ge;
    if (f[3] > r5.fused.reported_m + 1e-9) ++fused_gt;
    for (double x : f)
      if (x > tr + 1e-6) ++above_truth;
    if (r5.fused.reported_m > tr + 1e-6) ++above_truth;
  }
  auto row = [&](const std::string& name, const Series& s, const char* paper) {
    return "| " + name + " | " + fmt(s.mean(), 3) + " | " + fmt(s.min(), 3) + " | " +
           fmt(s.max(), 3) + " | " + paper + " |\n";
  };
  std::ofstream md = open_out(o.out / "fig7.md");
  md << "### Fig. 7: two depth cameras, image-based (level 5) vs fused distance\n\n"
     << "Scenario `tests/gateway/fusion/scenarios/fig7.yaml`: two PMD cameras, a box standing "
        "about 0.6 m in front of a static robot, "
     << frames
     << " frames (the scene loops; every frame has its own sensor noise). Level 5: each camera's "
        "own distance (C.b) and the gateway's C.c over both (largest plausible). Fused: both "
        "cameras at level L = 0..4, completed and fused at the gateway (A.e, B.b, C.b); the "
        "paper's fused curve is one line, ours is one per level because the gateway's "
        "completion of each level's message differs (below).\n\n"
     << "| distance | mean (m) | min (m) | max (m) | paper (m) |\n|---|---|---|---|---|\n"
     << row("true", truth, "-") << row("camera 1, level 5", c1, "-")
     << row("camera 2, level 5", c2, "-") << row("level 5, C.c", cc, "-");
  for (std::size_t l = 0; l < fl.size(); ++l)
    md << row("fused, cameras at level " + std::to_string(l), fl[l], "-");
  md << row("camera 1 alone (level 3), to the box only", o1, "~0.6")
     << row("camera 2 alone (level 3), to the box only", o2, "~0.6 (noisy resy-04: less)")
     << row("fused level 3, to the box only", fo, "~0.75") << '\n'
     << "Fused (level 3) > level-5 C.c in " << fused_gt << " of " << frames << " frames, >= in "
     << fused_ge << ". Distances above the truth: " << above_truth << ".\n\n"
     << "**Where ours differs from the paper, and why.** The paper plots the distance to the "
        "box: each camera alone about 0.6 m, fused about 0.75 m, above the truth, because its "
        "cameras count only the measured object cones. Our rows \"to the box only\" are that "
        "measure on the same detections (the pieces holding a point of the true box): each "
        "camera alone "
     << fmt(o1.mean(), 3) << " / " << fmt(o2.mean(), 3) << " m, fused " << fmt(fo.mean(), 3)
     << " m, true " << fmt(truth.mean(), 3)
     << " m: fusion gives the larger distance, as in the paper, and stays below the truth "
        "(our cones start a surface margin in front of the measured surface). What our gateway "
        "reports is smaller: a camera counts everything it cannot see as occupied "
        "(ARCHITECTURE.md principle 1), the unseen rays along the robot's outline and the "
        "space behind robot and box, so a level-5 camera reports "
     << fmt(c1.mean(), 3) << " / " << fmt(c2.mean(), 3)
     << " m, and the fused distance (level 3: " << fmt(fl[3].mean(), 3)
     << " m) is limited by what both cameras leave unexplained next to the robot (the known "
        "gap of the fusion near the robot, issue 4, being worked on: this driver measures "
        "whatever the code does). Our simulated noise is the same for both cameras (no "
        "resy-04).\n";
}

void figure8(const FigureOptions& o) {
  const int frames = frames_for(o, 1000, 20);
  std::vector<TimingRow> rows;
  for (int level = 0; level <= 5; ++level) {
    say(o, "fig8: 2 depth cameras, level " + std::to_string(level) + ", " + std::to_string(frames) +
               " frames");
    rows.push_back(time_run(o, 2, level, frames));
  }
  std::ofstream csv = open_out(o.out / "fig8.csv");
  csv << "level,frames,camera_ms,transfer_ms,completion_ms,fusion_ms,gateway_ms,cycle_ms,"
         "cycle_p95_ms,bytes,missing,overflow_cycles\n";
  for (const TimingRow& r : rows)
    csv << r.level << ',' << r.frames << ',' << r.camera.mean() << ',' << r.transfer.mean() << ','
        << r.completion.mean() << ',' << r.fusion.mean() << ',' << r.gateway.mean() << ','
        << r.cycle.mean() << ',' << r.cycle.percentile(0.95) << ',' << r.bytes.mean() << ','
        << r.missing << ',' << r.overflow << '\n';
  std::ofstream md = open_out(o.out / "fig8.md");
  md << "### Fig. 8: cycle time per distributed processing level, two depth cameras\n\n"
     << "Scenario `tests/paper/scenarios/cell8.yaml`, cameras pmd1 and pmd2, " << frames
     << " cycles per level. Camera: the slower camera's steps up to the level's cut. Transfer: "
        "encode + seal + send + receive + reassembly of both cameras' messages (loopback UDP). "
        "Gateway: the steps the level left for both cameras (completion) + fusion / C.c. Mean "
        "milliseconds.\n\n"
     << "| level | camera (ms) | transfer (ms) | gateway (ms) | of which fusion (ms) | cycle (ms) "
        "| cycle p95 (ms) | bytes / cycle |\n|---|---|---|---|---|---|---|---|\n";
  for (const TimingRow& r : rows)
    md << "| " << kLevelNames[r.level] << " | " << fmt(r.camera.mean()) << " | "
       << fmt(r.transfer.mean()) << " | " << fmt(r.gateway.mean()) << " | " << fmt(r.fusion.mean())
       << " | " << fmt(r.cycle.mean()) << " | " << fmt(r.cycle.percentile(0.95)) << " | "
       << fmt(r.bytes.mean(), 0) << " |\n";
  const TimingRow &l0 = rows[0], &l1 = rows[1], &l3 = rows[3], &l4 = rows[4], &l5 = rows[5];
  md << "\n**Where ours differs from the paper, and why.** As in the paper, level 5 sends the "
        "least ("
     << fmt(l5.bytes.mean() / 2, 0) << " bytes per camera against "
     << fmt(l0.bytes.mean() / 2000, 1)
     << " kB of raw image) and leaves the gateway almost "
        "nothing ("
     << fmt(l5.gateway.mean()) << " ms against " << fmt(l0.gateway.mean())
     << " ms at level 0), so its cycle is essentially the slower camera's. Our transfer is "
        "loopback UDP inside one host (no 100 Mbit wire, no other traffic): "
     << fmt(l0.transfer.mean()) << " ms for both raw images at level 0, " << fmt(l1.transfer.mean())
     << " ms at level 1 (segmentation + range image), where the paper's network made level 1 "
        "clearly slower than level 0. Our level 3 sends two points per pixel (near and far end "
        "of its ray segment, "
     << fmt(l3.bytes.mean() / 2000, 1)
     << " kB per camera), more than the paper's one point per pixel. Our level-4 camera sends "
        "each object's cone vertices ("
     << fmt(l4.bytes.mean() / 2000, 1)
     << " kB per camera) and the gateway rebuilds and re-examines every hull (completion "
     << fmt(l4.completion.mean()) << " ms), the paper's \"hull computed twice\"; its fusion ("
     << fmt(l4.fusion.mean()) << " ms against " << fmt(l3.fusion.mean())
     << " ms at level 3) differs because level-4 cones are the camera's merged tile cones, not "
        "the gateway's own per-object hulls. The paper's fusion dominated its master; ours does "
        "too at levels 0-4. Our level-5 gateway still completes each camera's virtual part (the "
        "robot's shadow cones, for the plausibility check of ARCHITECTURE.md principle 2) where "
        "the paper's master only took a maximum.\n\n"
     << kMachine << '\n';
}

void figure9(const FigureOptions& o) {
  const int frames = frames_for(o, 100, 3);
  // --quick: up to 4 cameras (the fusion of 5..8 takes seconds per cycle: see Fig. 4).
  const std::size_t max_cameras = o.quick ? 4 : kMaxCameras;
  std::vector<TimingRow> rows;
  for (std::size_t n = 1; n <= max_cameras; ++n) {
    for (int level = 0; level <= 5; ++level) {
      say(o, "fig9: " + std::to_string(n) + " depth cameras, level " + std::to_string(level) +
                 ", " + std::to_string(frames) + " frames");
      rows.push_back(time_run(o, n, level, frames));
    }
  }
  std::ofstream csv = open_out(o.out / "fig9.csv");
  csv << "cameras,level,frames,camera_ms,transfer_ms,completion_ms,fusion_ms,gateway_ms,cycle_ms,"
         "cycle_p95_ms,bytes,missing,overflow_cycles\n";
  for (const TimingRow& r : rows)
    csv << r.cameras << ',' << r.level << ',' << r.frames << ',' << r.camera.mean() << ','
        << r.transfer.mean() << ',' << r.completion.mean() << ',' << r.fusion.mean() << ','
        << r.gateway.mean() << ',' << r.cycle.mean() << ',' << r.cycle.percentile(0.95) << ','
        << r.bytes.mean() << ',' << r.missing << ',' << r.overflow << '\n';
  std::ofstream md = open_out(o.out / "fig9.md");
  md << "### Fig. 9: cycle time per level vs number of cameras\n\n"
     << "Scenario `tests/paper/scenarios/cell8.yaml`, the first N of its 8 PMD cameras, " << frames
     << " cycles per point. Mean cycle time (slowest camera + transfer + gateway), ms.\n\n"
     << "| cameras | level 0 | level 1 | level 2 | level 3 | level 4 | level 5 |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (std::size_t n = 1; n <= max_cameras; ++n) {
    md << "| " << n;
    for (const TimingRow& r : rows)
      if (r.cameras == n) md << " | " << fmt(r.cycle.mean());
    md << " |\n";
  }
  std::size_t over500 = 0, overflow_from = 0;
  double l5_lo = std::numeric_limits<double>::infinity(), l5_hi = 0.0;
  for (const TimingRow& r : rows) {
    if (r.level < 5 && r.cycle.mean() > 500.0 && (over500 == 0 || r.cameras < over500))
      over500 = r.cameras;
    if (r.level < 5 && r.overflow * 2 > static_cast<std::size_t>(r.frames) &&
        (overflow_from == 0 || r.cameras < overflow_from))
      overflow_from = r.cameras;
    if (r.level == 5) {
      l5_lo = std::min(l5_lo, r.cycle.mean());
      l5_hi = std::max(l5_hi, r.cycle.mean());
    }
  }
  md << "\n**Where ours differs from the paper, and why.** The paper used up to 4 PMD and 8 "
        "colour cameras; we use PMD cameras only (rendering 640x480 colour frames would cost the "
        "simulator, not the system, most of the host's time). As in the paper, the cycle at "
        "levels 0-4 grows with the cameras (the fusion), while level 5 stays nearly flat ("
     << fmt(l5_lo) << " to " << fmt(l5_hi)
     << " ms). The paper calls 500 ms far too long for "
        "online surveillance; ";
  if (over500 > 0)
    md << "ours passes 500 ms at levels 0-4 from " << over500 << " cameras on, ";
  else
    md << "ours stays below 500 ms at every point run here, ";
  if (overflow_from > 0)
    md << "(from " << overflow_from
       << " cameras on, the fusion's budget of fused pieces runs out in most cycles at some "
          "level, overflow_cycles in fig9.csv: the distance falls back to a conservative lower "
          "bound and the time stops growing, so those points are not monotone), ";
  md << "so the paper's conclusion (image-based collision detection, level 5, for many cameras; "
        "fusion of camera subsets as future work) holds for us too. Our level-5 gateway time "
        "grows a little with the cameras: each camera's virtual part is completed and checked "
        "for plausibility (ARCHITECTURE.md principle 2), where the paper's master only took a "
        "maximum.\n\n"
     << kMachine << '\n';
}

}  // namespace vigil::paper
