// Inline SVG plots of the QA report: histograms, box plots (the paper's Fig. 11b) and a
// top-view heat map (Fig. 11c). Plain data in, an <svg> string out; labels are escaped.
#pragma once

#include <string>
#include <vector>

namespace hm::reports {

// One series of a histogram: bin edges lo[i]..hi[i] with counts (all of one size).
struct HistSeries {
  std::string name;
  std::vector<double> lo, hi, count;
};
// Overlaid histograms (outlined, one colour per series), counts normalized to shares so that
// series of different sizes compare; x label with unit.
std::string SvgHistogram(const std::vector<HistSeries>& series, const std::string& x_label);

// Bins values into a histogram series with `bins` equal bins over [lo, hi] (values outside go
// to the outer bins).
HistSeries MakeHistogram(const std::string& name, const std::vector<double>& values, double lo,
                         double hi, int bins);

// Box plots of several samples side by side: box q1..q3, median line, whiskers p5..p95.
struct BoxSample {
  std::string name;
  std::vector<double> values;
};
std::string SvgBoxPlot(const std::vector<BoxSample>& samples, const std::string& y_label);

// Top view of cells (centre x, y, edge `cell` [m]) coloured by value from white (0) through
// yellow to dark red (≥ limit), with a colour bar labelled with `unit`; north up.
struct HeatCell {
  double x, y, cell, value;
};
std::string SvgHeatMap(const std::vector<HeatCell>& cells, double limit, const std::string& unit);

// Quantile q in [0, 1] of values by linear interpolation (values need not be sorted).
double Quantile(std::vector<double> values, double q);

}  // namespace hm::reports
