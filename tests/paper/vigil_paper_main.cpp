// vigil-paper: reruns the paper's experiments (Fischer & Henrich, ICDSC 2009, Figs. 4, 6, 7, 8,
// 9) in simulation with the real camera and gateway code, writing DIR/paper/fig*.csv and
// fig*.md (plot_figures.py draws the SVGs). Exit codes: 0 done, 1 a run failed, 2 bad usage.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>

#include "tests/paper/figures.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vigil-paper --out DIR [--frames N] [--quick] [--figures 4,6,7,8,9]\n"
    "  Reruns the paper's experiments in simulation; writes DIR/paper/fig<N>.csv and .md\n"
    "  (tests/paper/plot_figures.py DIR/paper draws the SVGs).\n"
    "  --frames N   frames (cycles) per measurement for every figure (default: the paper's,\n"
    "               1500 for Fig. 4, 1000 per level for Fig. 8; 100 per point for Fig. 9)\n"
    "  --quick      few frames per measurement (CI): every figure (Fig. 9 up to 4 cameras), in 1-2 "
    "minutes\n"
    "  --figures L  only these figures (comma-separated from 4,6,7,8,9)\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "vigil-paper: %s\n%s", msg.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  vigil::paper::FigureOptions o;
  o.source = VIGIL_SOURCE_DIR;
  std::filesystem::path out;
  std::set<int> figures = {4, 6, 7, 8, 9};
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](std::string& v) {
      if (i + 1 >= argc) return false;
      v = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--out") {
      if (!value(v)) return usage_error("--out: expected a directory");
      out = v;
    } else if (a == "--frames") {
      char* end = nullptr;
      if (!value(v)) return usage_error("--frames: expected a positive integer");
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n <= 0 || n > 1000000)
        return usage_error("--frames: expected a positive integer, got '" + v + "'");
      o.frames = static_cast<int>(n);
    } else if (a == "--figures") {
      if (!value(v)) return usage_error("--figures: expected a list such as 4,7");
      figures.clear();
      std::size_t p = 0;
      while (p <= v.size()) {
        const std::size_t q = std::min(v.find(',', p), v.size());
        const std::string f = v.substr(p, q - p);
        if (f != "4" && f != "6" && f != "7" && f != "8" && f != "9")
          return usage_error("--figures: unknown figure '" + f + "' (have 4,6,7,8,9)");
        figures.insert(std::stoi(f));
        p = q + 1;
      }
    } else {
      return usage_error("unknown option " + std::string(a));
    }
  }
  if (out.empty()) return usage_error("--out DIR is required");
  o.out = out / "paper";
  o.progress = [](const std::string& s) { std::fprintf(stderr, "vigil-paper: %s\n", s.c_str()); };
  try {
    std::filesystem::create_directories(o.out);
    if (figures.count(4)) vigil::paper::figure4(o);
    if (figures.count(6)) vigil::paper::figure6(o);
    if (figures.count(7)) vigil::paper::figure7(o);
    if (figures.count(8)) vigil::paper::figure8(o);
    if (figures.count(9)) vigil::paper::figure9(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-paper: %s\n", e.what());
    return 1;
  }
  std::printf("vigil-paper: figures in %s\n", o.out.string().c_str());
  return 0;
}
