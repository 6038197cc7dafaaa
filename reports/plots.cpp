#include "reports/plots.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "reports/html.h"

namespace hm::reports {
namespace {

const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
const char* Colour(size_t i) { return kColours[i % (sizeof(kColours) / sizeof(kColours[0]))]; }

// Round tick step (1, 2, 5 × 10^k) for a range, about `n` ticks.
double TickStep(double range, int n) {
  if (!(range > 0)) return 1;
  const double raw = range / n, p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

std::string Num(double v) {
  std::ostringstream s;
  s << (std::abs(v) < 1e-12 ? 0.0 : v);
  return s.str();
}

}  // namespace

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - i) * (v[i + 1] - v[i]);
}

HistSeries MakeHistogram(const std::string& name, const std::vector<double>& values, double lo,
                         double hi, int bins) {
  HistSeries s;
  s.name = name;
  const double w = (hi - lo) / bins;
  for (int b = 0; b < bins; ++b) {
    s.lo.push_back(lo + b * w);
    s.hi.push_back(lo + (b + 1) * w);
    s.count.push_back(0);
  }
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    const int b = std::clamp(static_cast<int>(std::floor((v - lo) / w)), 0, bins - 1);
    s.count[b] += 1;
  }
  return s;
}

std::string SvgHistogram(const std::vector<HistSeries>& series, const std::string& x_label) {
  const double W = 640, H = 260, L = 50, R = 10, T = 10, B = 40;
  double xmin = INFINITY, xmax = -INFINITY, ymax = 0;
  std::vector<double> totals;
  for (const auto& s : series) {
    double t = 0;
    for (double c : s.count) t += c;
    totals.push_back(t > 0 ? t : 1);
    for (size_t i = 0; i < s.lo.size(); ++i) {
      xmin = std::min(xmin, s.lo[i]);
      xmax = std::max(xmax, s.hi[i]);
      ymax = std::max(ymax, s.count[i] / totals.back());
    }
  }
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">";
  if (!(xmax > xmin) || ymax <= 0) return o.str() + "<text x=\"10\" y=\"20\">no data</text></svg>";
  auto X = [&](double x) { return L + (x - xmin) / (xmax - xmin) * (W - L - R); };
  auto Y = [&](double y) { return H - B - y / ymax * (H - T - B); };
  o << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\""
    << H - T - B << "\" fill=\"none\" stroke=\"#888\"/>";
  const double step = TickStep(xmax - xmin, 8);
  for (double x = std::ceil(xmin / step) * step; x <= xmax + 1e-9; x += step) {
    o << "<line x1=\"" << X(x) << "\" x2=\"" << X(x) << "\" y1=\"" << H - B << "\" y2=\""
      << H - B + 4 << "\" stroke=\"#888\"/><text x=\"" << X(x) << "\" y=\"" << H - B + 16
      << "\" text-anchor=\"middle\">" << Num(x) << "</text>";
  }
  o << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 6 << "\" text-anchor=\"middle\">"
    << HtmlEscape(x_label) << "</text><text x=\"12\" y=\"" << (T + H - B) / 2
    << "\" transform=\"rotate(-90 12 " << (T + H - B) / 2
    << ")\" text-anchor=\"middle\">share of values</text>";
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    o << "<polyline fill=\"none\" stroke-width=\"1.5\" stroke=\"" << Colour(k) << "\" points=\"";
    for (size_t i = 0; i < s.lo.size(); ++i) {
      const double y = Y(s.count[i] / totals[k]);
      o << X(s.lo[i]) << "," << (i == 0 ? Y(0) : y) << " " << X(s.lo[i]) << "," << y << " "
        << X(s.hi[i]) << "," << y << " ";
    }
    if (!s.hi.empty()) o << X(s.hi.back()) << "," << Y(0);
    o << "\"/><text x=\"" << W - R - 150 << "\" y=\"" << T + 16 + 14 * k << "\" fill=\""
      << Colour(k) << "\">" << HtmlEscape(s.name) << "</text>";
  }
  return o.str() + "</svg>";
}

std::string SvgBoxPlot(const std::vector<BoxSample>& samples, const std::string& y_label) {
  const double W = 120.0 + 130.0 * samples.size(), H = 280, L = 60, T = 10, B = 30;
  double ymin = INFINITY, ymax = -INFINITY;
  for (const auto& s : samples) {
    if (s.values.empty()) continue;
    ymin = std::min(ymin, Quantile(s.values, 0.05));
    ymax = std::max(ymax, Quantile(s.values, 0.95));
  }
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">";
  if (!(ymax > ymin)) return o.str() + "<text x=\"10\" y=\"20\">no data</text></svg>";
  ymin = std::min(0.0, ymin);
  ymax *= 1.05;
  auto Y = [&](double y) { return H - B - (y - ymin) / (ymax - ymin) * (H - T - B); };
  const double step = TickStep(ymax - ymin, 6);
  for (double y = std::ceil(ymin / step) * step; y <= ymax + 1e-9; y += step) {
    o << "<line x1=\"" << L - 4 << "\" x2=\"" << W - 10 << "\" y1=\"" << Y(y) << "\" y2=\"" << Y(y)
      << "\" stroke=\"#ddd\"/><text x=\"" << L - 6 << "\" y=\"" << Y(y) + 4
      << "\" text-anchor=\"end\">" << Num(y) << "</text>";
  }
  o << "<text x=\"12\" y=\"" << (T + H - B) / 2 << "\" transform=\"rotate(-90 12 "
    << (T + H - B) / 2 << ")\" text-anchor=\"middle\">" << HtmlEscape(y_label) << "</text>";
  for (size_t k = 0; k < samples.size(); ++k) {
    const auto& v = samples[k].values;
    const double cx = L + 70 + 130.0 * k;
    o << "<text x=\"" << cx << "\" y=\"" << H - 10 << "\" text-anchor=\"middle\">"
      << HtmlEscape(samples[k].name) << " (n=" << v.size() << ")</text>";
    if (v.empty()) continue;
    const double p5 = Quantile(v, 0.05), q1 = Quantile(v, 0.25), med = Quantile(v, 0.5),
                 q3 = Quantile(v, 0.75), p95 = Quantile(v, 0.95);
    o << "<line x1=\"" << cx << "\" x2=\"" << cx << "\" y1=\"" << Y(p5) << "\" y2=\"" << Y(p95)
      << "\" stroke=\"#444\"/><rect x=\"" << cx - 30 << "\" y=\"" << Y(q3)
      << "\" width=\"60\" height=\"" << std::max(1.0, Y(q1) - Y(q3)) << "\" fill=\"" << Colour(k)
      << "\" fill-opacity=\"0.35\" stroke=\"" << Colour(k) << "\"/><line x1=\"" << cx - 30
      << "\" x2=\"" << cx + 30 << "\" y1=\"" << Y(med) << "\" y2=\"" << Y(med)
      << "\" stroke=\"#000\" stroke-width=\"2\"/>";
  }
  return o.str() + "</svg>";
}

std::string SvgHeatMap(const std::vector<HeatCell>& cells, double limit, const std::string& unit) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& c : cells) {
    x0 = std::min(x0, c.x - c.cell / 2);
    x1 = std::max(x1, c.x + c.cell / 2);
    y0 = std::min(y0, c.y - c.cell / 2);
    y1 = std::max(y1, c.y + c.cell / 2);
  }
  std::ostringstream o;
  if (cells.empty() || !(limit > 0)) {
    return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"200\" height=\"30\"><text x=\"5\" "
           "y=\"20\">no data</text></svg>";
  }
  const double scale = std::min(560.0 / (x1 - x0), 560.0 / (y1 - y0)), bar = 90;
  const double W = (x1 - x0) * scale + bar + 20, H = std::max((y1 - y0) * scale + 20, 200.0);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">";
  // White (0) → yellow → red → dark red (limit): a sequential scale for a magnitude.
  auto rgb = [&](double v) {
    const double t = std::clamp(v / limit, 0.0, 1.0);
    const int r = static_cast<int>(std::lround(255 - 95 * std::max(0.0, t - 0.66) / 0.34));
    const int g = static_cast<int>(std::lround(255 * (1 - std::min(1.0, t / 0.66))));
    const int b = static_cast<int>(std::lround(255 * std::max(0.0, 1 - 3 * t)));
    std::ostringstream c;
    c << "rgb(" << r << "," << g << "," << b << ")";
    return c.str();
  };
  for (const auto& c : cells) {
    // North up: y grows upwards on the page.
    o << "<rect x=\"" << 10 + (c.x - c.cell / 2 - x0) * scale << "\" y=\""
      << 10 + (y1 - c.y - c.cell / 2) * scale << "\" width=\"" << c.cell * scale + 0.3
      << "\" height=\"" << c.cell * scale + 0.3 << "\" fill=\"" << rgb(c.value) << "\"/>";
  }
  const double bx = W - bar + 10;
  for (int i = 0; i < 20; ++i) {
    o << "<rect x=\"" << bx << "\" y=\"" << 10 + i * 8 << "\" width=\"16\" height=\"8\" fill=\""
      << rgb(limit * (1 - (i + 0.5) / 20)) << "\" stroke=\"#ccc\" stroke-width=\"0.3\"/>";
  }
  o << "<text x=\"" << bx + 20 << "\" y=\"18\">&#8805; " << Num(limit) << " " << HtmlEscape(unit)
    << "</text><text x=\"" << bx + 20 << "\" y=\"170\">0 " << HtmlEscape(unit) << "</text>";
  return o.str() + "</svg>";
}

}  // namespace hm::reports
