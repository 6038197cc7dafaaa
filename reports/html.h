// Small HTML and SVG builders for the self-contained QA report: every string that comes from a
// session goes through HtmlEscape; plots are inline SVG; images are inline data: URIs.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace hm::reports {

std::string HtmlEscape(const std::string& s);
// Base64 of bytes (for data: URIs).
std::string Base64(const std::string& bytes);
// <img> with the file inlined; "" when the file does not exist.
std::string InlineImage(const std::string& path, const std::string& mime, const std::string& alt);

// A table: header cells and rows of cells; cells are escaped.
std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows);

// Horizontal bar chart (label, value) with a unit, as inline SVG.
std::string SvgBars(const std::vector<std::pair<std::string, double>>& bars,
                    const std::string& unit, int width = 640);

// Formats a number with `decimals` decimals.
std::string Fixed(double v, int decimals);

}  // namespace hm::reports
