#include "tools/report/html.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/report/report.hpp"

namespace tp::report {
namespace {

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 80em; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #eee; }
td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #ccc; margin: 0.5em 0; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; }
figure { margin: 1em 0; }
)";

void TableHtml(std::ostringstream& os, const std::vector<std::vector<std::string>>& rows) {
  if (rows.empty()) return;
  os << "<table>\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    os << "<tr>";
    const char* tag = r == 0 ? "th" : "td";
    for (const auto& cell : rows[r]) os << "<" << tag << ">" << HtmlEscape(cell) << "</" << tag << ">";
    os << "</tr>\n";
  }
  os << "</table>\n";
}

}  // namespace

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                       (static_cast<uint8_t>(bytes[i + 1]) << 8) | static_cast<uint8_t>(bytes[i + 2]);
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                       (two ? static_cast<uint8_t>(bytes[i + 1]) << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string FormatHtml(const Json& report, const std::vector<std::string>& pictures,
                       const std::vector<HtmlSection>& settings) {
  const SummaryTables t = MakeSummaryTables(report);
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
     << "<title>tp report</title>\n<style>" << kStyle << "</style></head><body>\n"
     << "<h1>tp report</h1>\n<h2>Against the paper (Sec. 5)</h2>\n";
  TableHtml(os, t.runs);
  for (const auto& n : t.notes) os << "<p>" << HtmlEscape(n) << "</p>\n";
  if (!t.processes.empty()) {
    os << "<h2>Loop statistics of every process (last heartbeat)</h2>\n";
    TableHtml(os, t.processes);
  }
  if (!pictures.empty()) os << "<h2>Pictures</h2>\n";
  for (const auto& file : pictures) {
    const std::string name = std::filesystem::path(file).filename().string();
    std::ifstream in(file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    os << "<figure>";
    if (in && !bytes.str().empty())
      os << "<img alt=\"" << HtmlEscape(name) << "\" src=\"data:image/png;base64,"
         << Base64(bytes.str()) << "\">";
    else
      os << "<p>(" << HtmlEscape(file) << " could not be read)</p>";
    os << "<figcaption>" << HtmlEscape(name) << "</figcaption></figure>\n";
  }
  if (!settings.empty()) os << "<h2>Settings of the run</h2>\n";
  for (const auto& s : settings)
    os << "<h3>" << HtmlEscape(s.title) << "</h3>\n<pre>" << HtmlEscape(s.text) << "</pre>\n";
  os << "<h2>report.json</h2>\n<pre>" << HtmlEscape(report.dump(2)) << "</pre>\n</body></html>\n";
  return os.str();
}

}  // namespace tp::report
