// SVG plot of convergence factor and wrist speed (two stacked panels sharing the time axis).
#include "recorder/clip_plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace graspd::recorder {
namespace {

constexpr double kWidth = 960, kLeft = 70, kRight = 20, kPanelH = 200, kTop = 40, kGap = 50;

struct Axis {
  double t0 = 0, t1 = 1;
  double x(double t) const { return kLeft + (t - t0) / std::max(t1 - t0, 1e-9) * (kWidth - kLeft - kRight); }
};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string polyline(const Axis& ax, const std::vector<double>& t, const std::vector<double>& v, double vmax,
                     double top, const char* colour) {
  std::string pts;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double y = top + kPanelH - std::clamp(v[i] / vmax, 0.0, 1.0) * kPanelH;
    pts += fmt::format("{:.2f},{:.2f} ", ax.x(t[i]), y);
  }
  return fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\" points=\"{}\"/>\n", colour, pts);
}

std::string panel(double top, const std::string& label, double vmax) {
  return fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n"
      "<text x=\"8\" y=\"{}\" font-size=\"12\">{}</text>\n"
      "<text x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"end\">{:.3g}</text>\n"
      "<text x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"end\">0</text>\n",
      kLeft, top, kWidth - kLeft - kRight, kPanelH, top + kPanelH / 2, label, kLeft - 4, top + 10, vmax, kLeft - 4,
      top + kPanelH);
}

std::string event_marks(const Axis& ax, const std::vector<v1::TrialEvent>& events, std::int64_t t0_ns,
                        double bottom) {
  std::string out;
  double start = -1;
  const auto t_of = [&](const v1::TrialEvent& e) { return static_cast<double>(e.host_ns() - t0_ns) / 1e9; };
  const auto shade = [&](double a, double b) {
    out += fmt::format("<rect class=\"trial\" x=\"{:.2f}\" y=\"{}\" width=\"{:.2f}\" height=\"{}\" "
                       "fill=\"#4a90d9\" fill-opacity=\"0.12\"/>\n",
                       ax.x(a), kTop, std::max(ax.x(b) - ax.x(a), 0.5), bottom - kTop);
  };
  for (const auto& e : events) {
    if (e.kind() == v1::TRIAL_EVENT_START) start = t_of(e);
    if (e.kind() == v1::TRIAL_EVENT_STOP && start >= 0) {
      shade(start, t_of(e));
      start = -1;
    }
    if (e.kind() == v1::TRIAL_EVENT_DEVICE_LOST || e.kind() == v1::TRIAL_EVENT_GAP ||
        e.kind() == v1::TRIAL_EVENT_FAILED) {
      out += fmt::format("<line class=\"fault\" x1=\"{0:.2f}\" x2=\"{0:.2f}\" y1=\"{1}\" y2=\"{2}\" stroke=\"red\"/>\n",
                         ax.x(t_of(e)), kTop, bottom);
    }
  }
  if (start >= 0) shade(start, ax.t1);
  return out;
}

}  // namespace

PlotSeries plot_series(const std::vector<v1::ClipFrame>& frames) {
  PlotSeries s;
  if (frames.empty()) return s;
  const std::int64_t t0 = frames.front().t_ns();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    s.t_s.push_back(static_cast<double>(f.t_ns() - t0) / 1e9);
    s.cf.push_back(f.cf());
    double speed = 0;
    if (i > 0 && f.wrist_size() >= 3 && frames[i - 1].wrist_size() >= 3) {
      const auto& a = frames[i - 1].wrist();
      const double dt = static_cast<double>(f.t_ns() - frames[i - 1].t_ns()) / 1e9;
      const double d = std::sqrt(std::pow(f.wrist(0) - a[0], 2) + std::pow(f.wrist(1) - a[1], 2) +
                                 std::pow(f.wrist(2) - a[2], 2));
      speed = dt > 0 ? d / dt : 0;
    }
    s.wrist_speed_mps.push_back(speed);
  }
  return s;
}

std::string plot_svg(const std::vector<v1::ClipFrame>& frames, const std::vector<v1::TrialEvent>& events,
                     int tag_interval, const std::string& title) {
  const PlotSeries s = plot_series(frames);
  Axis ax;
  if (!s.t_s.empty()) ax.t1 = std::max(s.t_s.back(), 1e-3);
  const double top2 = kTop + kPanelH + kGap, bottom = top2 + kPanelH;
  const double vmax = std::max(1e-3, s.wrist_speed_mps.empty()
                                         ? 0.0
                                         : *std::max_element(s.wrist_speed_mps.begin(), s.wrist_speed_mps.end()));
  std::string svg = fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n"
                                "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
                                "<text x=\"{}\" y=\"22\" font-size=\"14\">{}</text>\n",
                                kWidth, bottom + 40, kLeft, escape(title));
  svg += event_marks(ax, events, frames.empty() ? 0 : frames.front().t_ns(), bottom);
  svg += panel(kTop, "cf", 1.0) + panel(top2, "wrist m/s", vmax);
  svg += polyline(ax, s.t_s, s.cf, 1.0, kTop, "#1b7837");
  svg += polyline(ax, s.t_s, s.wrist_speed_mps, vmax, top2, "#762a83");
  std::string ticks;
  for (std::size_t i = 0; tag_interval > 0 && i < s.t_s.size(); i += static_cast<std::size_t>(tag_interval)) {
    ticks += fmt::format("M{:.2f} {}v6", ax.x(s.t_s[i]), bottom);
  }
  svg += fmt::format("<path class=\"tags\" stroke=\"#999\" d=\"{}\"/>\n", ticks);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\">time (s), 0 .. {:.3f}; ticks: tag every {} frames"
                     "</text>\n</svg>\n",
                     kLeft, bottom + 30, ax.t1, tag_interval);
  return svg;
}

}  // namespace graspd::recorder
