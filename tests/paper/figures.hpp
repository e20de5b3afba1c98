#pragma once
// The paper's figures (Fischer & Henrich, ICDSC 2009, section IV) as runs of PaperRig: each
// figure writes DIR/<fig>.csv (one row per measurement, header first) and DIR/<fig>.md (a table
// of the means, then where and why our numbers differ from the paper's). plot_figures.py turns
// the CSVs into SVGs. Which camera counts, levels and scenarios: figures.cpp, RESULTS.md.
#include <filesystem>
#include <functional>
#include <string>

namespace vigil::paper {

struct FigureOptions {
  std::filesystem::path out;     // DIR/paper
  std::filesystem::path source;  // the repository (scenarios)
  int frames = 0;                // 0: each figure's default (the paper's counts)
  bool quick = false;            // few frames: every figure, quickly (CI)
  // Progress lines ("fig4: 3 cameras ..."); may be empty.
  std::function<void(const std::string&)> progress;
};

// Each throws std::runtime_error naming the file it could not write or the rig failure.
void figure4(const FigureOptions& o);  // cycle time vs depth cameras, no distribution (level 0)
void figure6(const FigureOptions& o);  // one camera: depth vs segmentation-only distance
void figure7(const FigureOptions& o);  // two cameras: image-based (level 5) vs fused distance
void figure8(const FigureOptions& o);  // two cameras: camera / transfer / gateway time per level
void figure9(const FigureOptions& o);  // cycle time per level vs number of cameras

}  // namespace vigil::paper
