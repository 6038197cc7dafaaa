#include "reports/html.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/png.h"

namespace hm::reports {

std::string HtmlEscape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string Base64(const std::string& in) { return formats::Base64(in); }

std::string InlineImage(const std::string& path, const std::string& mime, const std::string& alt) {
  if (!std::filesystem::exists(path)) return "";
  return "<img class=\"fig\" alt=\"" + HtmlEscape(alt) + "\" src=\"data:" + mime + ";base64," +
         Base64(formats::ReadFile(path)) + "\">";
}

std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream h;
  h << "<table><tr>";
  for (const auto& c : header) h << "<th>" << HtmlEscape(c) << "</th>";
  h << "</tr>\n";
  for (const auto& r : rows) {
    h << "<tr>";
    for (const auto& c : r) h << "<td>" << HtmlEscape(c) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string SvgBars(const std::vector<std::pair<std::string, double>>& bars,
                    const std::string& unit, int width) {
  const int row = 22, label_w = 120, pad = 60;
  double vmax = 0;
  for (const auto& b : bars) vmax = std::max(vmax, b.second);
  if (vmax <= 0) vmax = 1;
  const int height = row * int(bars.size()) + 10;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">";
  for (size_t i = 0; i < bars.size(); ++i) {
    const double w = (width - label_w - pad) * bars[i].second / vmax;
    const int y = int(i) * row + 4;
    s << "<text x=\"0\" y=\"" << y + 14 << "\">" << HtmlEscape(bars[i].first) << "</text>"
      << "<rect x=\"" << label_w << "\" y=\"" << y << "\" width=\"" << Fixed(std::max(w, 1.0), 1)
      << "\" height=\"16\" fill=\"#4a7ebb\"/>"
      << "<text x=\"" << label_w + std::max(w, 1.0) + 4 << "\" y=\"" << y + 14 << "\">"
      << HtmlEscape(Fixed(bars[i].second, 2) + " " + unit) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

}  // namespace hm::reports
