// `graspctl clip plot`: an SVG of a clip's convergence factor and wrist speed over time, with the trial's
// start→stop intervals shaded, device losses and gaps as red lines, and the matcher's tag frames as ticks.
#pragma once

#include <string>
#include <vector>

#include "graspd/v1/clip.pb.h"

namespace graspd::recorder {

struct PlotSeries {
  std::vector<double> t_s;           // from the first frame
  std::vector<double> cf;
  std::vector<double> wrist_speed_mps;  // |Δwrist| / Δt, 0 for the first frame
};

PlotSeries plot_series(const std::vector<v1::ClipFrame>& frames);

std::string plot_svg(const std::vector<v1::ClipFrame>& frames, const std::vector<v1::TrialEvent>& events,
                     int tag_interval, const std::string& title);

}  // namespace graspd::recorder
