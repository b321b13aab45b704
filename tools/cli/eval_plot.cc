#include "eval_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <memory>
#include <stdexcept>

#include <cairo.h>
#include <fmt/format.h>

namespace cairn::cli {
namespace {

struct Rgb {
  double r, g, b;
};

// Perceptually ordered low (dark blue) -> high (yellow) ramp: five samples of matplotlib's viridis,
// interpolated linearly between them.
Rgb error_colour(double t) {
  static constexpr std::array<Rgb, 5> kStops{{{0.267, 0.005, 0.329},
                                              {0.229, 0.322, 0.546},
                                              {0.128, 0.567, 0.551},
                                              {0.369, 0.789, 0.383},
                                              {0.993, 0.906, 0.144}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (kStops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  return {kStops[i].r + f * (kStops[i + 1].r - kStops[i].r), kStops[i].g + f * (kStops[i + 1].g - kStops[i].g),
          kStops[i].b + f * (kStops[i + 1].b - kStops[i].b)};
}

// Tick spacing of 1, 2 or 5 times a power of ten giving about `target` ticks over `range`.
double tick_step(double range, int target) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double normalised = raw / magnitude;
  return magnitude * (normalised < 1.5 ? 1.0 : normalised < 3.5 ? 2.0 : normalised < 7.5 ? 5.0 : 10.0);
}

std::string tick_label(double value, double step) {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", std::fabs(value) < step * 1e-6 ? 0.0 : value, decimals);
}

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

struct Canvas {
  SurfacePtr surface;
  ContextPtr cr;
  Canvas(int width, int height)
      : surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), &cairo_surface_destroy),
        cr(cairo_create(surface.get()), &cairo_destroy) {
    cairo_set_source_rgb(cr.get(), 1, 1, 1);
    cairo_paint(cr.get());
    cairo_select_font_face(cr.get(), "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr.get(), 13);
  }
  void write(const std::filesystem::path& path) {
    cairo_surface_flush(surface.get());
    if (cairo_surface_write_to_png(surface.get(), path.string().c_str()) != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error("cannot write PNG '" + path.string() + "'");
    }
  }
  // Text anchored at (x, y): align_x 0 left, 0.5 centre, 1 right; y is the vertical centre.
  void text(double x, double y, const std::string& s, double align_x = 0.0) {
    cairo_text_extents_t e;
    cairo_text_extents(cr.get(), s.c_str(), &e);
    cairo_move_to(cr.get(), x - align_x * e.x_advance, y + e.height / 2.0);
    cairo_show_text(cr.get(), s.c_str());
  }
};

// Axis-aligned plot rectangle in pixels and the data range it shows.
struct Frame {
  double left, top, width, height;        // pixels
  double x_min, x_max, y_min, y_max;      // data units
  double px(double x) const { return left + (x - x_min) / (x_max - x_min) * width; }
  double py(double y) const { return top + height - (y - y_min) / (y_max - y_min) * height; }
};

void draw_axes(Canvas& canvas, const Frame& f, const std::string& x_label, const std::string& y_label) {
  cairo_t* cr = canvas.cr.get();
  const double x_step = tick_step(f.x_max - f.x_min, 8);
  const double y_step = tick_step(f.y_max - f.y_min, 6);
  cairo_set_line_width(cr, 1.0);
  for (double x = std::ceil(f.x_min / x_step) * x_step; x <= f.x_max + 1e-9 * x_step; x += x_step) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, f.px(x), f.top);
    cairo_line_to(cr, f.px(x), f.top + f.height);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    canvas.text(f.px(x), f.top + f.height + 14, tick_label(x, x_step), 0.5);
  }
  for (double y = std::ceil(f.y_min / y_step) * y_step; y <= f.y_max + 1e-9 * y_step; y += y_step) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, f.left, f.py(y));
    cairo_line_to(cr, f.left + f.width, f.py(y));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    canvas.text(f.left - 6, f.py(y), tick_label(y, y_step), 1.0);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_stroke(cr);
  canvas.text(f.left + f.width / 2, f.top + f.height + 36, x_label, 0.5);
  cairo_save(cr);
  cairo_translate(cr, f.left - 58, f.top + f.height / 2);
  cairo_rotate(cr, -std::numbers::pi / 2);
  canvas.text(0, 0, y_label, 0.5);
  cairo_restore(cr);
}

void draw_colour_bar(Canvas& canvas, double left, double top, double height, double max_error_m) {
  cairo_t* cr = canvas.cr.get();
  constexpr double kWidth = 20.0;
  for (int row = 0; row < static_cast<int>(height); ++row) {
    const Rgb c = error_colour(1.0 - row / height);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, left, top + row, kWidth, 1.0);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, left, top, kWidth, height);
  cairo_stroke(cr);
  const double step = tick_step(max_error_m, 5);
  for (double v = 0.0; v <= max_error_m + 1e-9 * step; v += step) {
    const double y = top + height - v / max_error_m * height;
    cairo_move_to(cr, left + kWidth, y);
    cairo_line_to(cr, left + kWidth + 5, y);
    cairo_stroke(cr);
    canvas.text(left + kWidth + 8, y, tick_label(v, step));
  }
  canvas.text(left + kWidth / 2, top - 16, "ATE [m]", 0.5);
}

}  // namespace

void write_trajectory_top_view_png(const std::filesystem::path& path, const TrajectoryPlotData& data) {
  constexpr int kWidth = 1100;
  constexpr int kHeight = 900;
  constexpr double kLeft = 90, kRight = 150, kTop = 50, kBottom = 60;
  Canvas canvas(kWidth, kHeight);
  cairo_t* cr = canvas.cr.get();

  Eigen::Vector2d lower = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d upper = -lower;
  for (const auto* points : {&data.reference_xy, &data.estimate_xy}) {
    for (const Eigen::Vector2d& p : *points) {
      lower = lower.cwiseMin(p);
      upper = upper.cwiseMax(p);
    }
  }
  if (!lower.allFinite()) lower = upper = Eigen::Vector2d::Zero();
  // Equal aspect: one scale for both axes, the shorter data extent centred in its pixel extent.
  const double plot_w = kWidth - kLeft - kRight;
  const double plot_h = kHeight - kTop - kBottom;
  const Eigen::Vector2d extent = ((upper - lower) * 1.08).cwiseMax(Eigen::Vector2d::Constant(1.0));
  const double metres_per_pixel = std::max(extent.x() / plot_w, extent.y() / plot_h);
  const Eigen::Vector2d centre = (lower + upper) / 2;
  const Frame f{kLeft, kTop, plot_w, plot_h,
                centre.x() - plot_w / 2 * metres_per_pixel, centre.x() + plot_w / 2 * metres_per_pixel,
                centre.y() - plot_h / 2 * metres_per_pixel, centre.y() + plot_h / 2 * metres_per_pixel};
  draw_axes(canvas, f, "x [m]", "y [m]");

  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_clip(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 2.5);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t i = 0; i < data.reference_xy.size(); ++i) {
    const double x = f.px(data.reference_xy[i].x());
    const double y = f.py(data.reference_xy[i].y());
    i == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
  }
  cairo_stroke(cr);
  double max_error = 0.0;
  for (const double e : data.estimate_error_m) max_error = std::max(max_error, e);
  if (!(max_error > 0.0)) max_error = 1e-3;
  for (std::size_t i = 0; i < data.estimate_xy.size(); ++i) {
    const Rgb c = error_colour(i < data.estimate_error_m.size() ? data.estimate_error_m[i] / max_error : 0.0);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_arc(cr, f.px(data.estimate_xy[i].x()), f.py(data.estimate_xy[i].y()), 2.5, 0, 2 * std::numbers::pi);
    cairo_fill(cr);
  }
  cairo_restore(cr);

  draw_colour_bar(canvas, kWidth - kRight + 30, kTop + 30, plot_h - 60, max_error);
  cairo_set_source_rgb(cr, 0, 0, 0);
  canvas.text(kLeft, kTop - 28, data.title);
  canvas.text(kLeft, kTop - 10, "grey: reference; dots: aligned estimate coloured by ATE translation error");
  canvas.write(path);
}

void write_error_over_time_png(const std::filesystem::path& path, const TrajectoryPlotData& data) {
  constexpr int kWidth = 1100;
  constexpr int kHeight = 500;
  constexpr double kLeft = 90, kRight = 30, kTop = 50, kBottom = 60;
  Canvas canvas(kWidth, kHeight);
  cairo_t* cr = canvas.cr.get();
  double t_min = std::numeric_limits<double>::infinity();
  double t_max = -t_min;
  double e_max = 0.0;
  for (const auto* series : {&data.ate_over_time_m, &data.rpe_over_time_m}) {
    for (const TimedValue& v : *series) {
      t_min = std::min(t_min, v.time_s);
      t_max = std::max(t_max, v.time_s);
      e_max = std::max(e_max, v.value);
    }
  }
  if (!std::isfinite(t_min)) t_min = t_max = 0.0;
  if (!(t_max > t_min)) t_max = t_min + 1.0;
  if (!(e_max > 0.0)) e_max = 1e-3;
  const Frame f{kLeft, kTop, kWidth - kLeft - kRight, kHeight - kTop - kBottom, t_min, t_max, 0.0, e_max * 1.08};
  draw_axes(canvas, f, "time since first pose [s]", "translation error [m]");
  const auto draw_series = [&](const std::vector<TimedValue>& series, Rgb colour) {
    cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
    cairo_set_line_width(cr, 1.5);
    for (std::size_t i = 0; i < series.size(); ++i) {
      i == 0 ? cairo_move_to(cr, f.px(series[i].time_s), f.py(series[i].value))
             : cairo_line_to(cr, f.px(series[i].time_s), f.py(series[i].value));
    }
    cairo_stroke(cr);
  };
  constexpr Rgb kAteColour{0.12, 0.35, 0.75};
  constexpr Rgb kRpeColour{0.90, 0.45, 0.05};
  draw_series(data.ate_over_time_m, kAteColour);
  draw_series(data.rpe_over_time_m, kRpeColour);
  cairo_set_source_rgb(cr, 0, 0, 0);
  canvas.text(kLeft, kTop - 28, data.title);
  double legend_x = kLeft;
  const auto legend = [&](const std::string& label, Rgb colour) {
    cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
    cairo_rectangle(cr, legend_x, kTop - 16, 24, 4);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    canvas.text(legend_x + 30, kTop - 14, label);
    legend_x += 60 + 7.5 * static_cast<double>(label.size());
  };
  legend("ATE translation (after alignment)", kAteColour);
  if (!data.rpe_over_time_m.empty()) legend(data.rpe_label, kRpeColour);
  canvas.write(path);
}

}  // namespace cairn::cli
