#pragma once
// report.html: the report as one self-contained page to open in a browser: the table against the
// paper's figures, the loop statistics of every process, every picture (embedded as data: URIs)
// and the settings of each run (its session manifest), no file or network access besides itself.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tools/report/json.hpp"

namespace tp::report {

struct HtmlSection {
  std::string title;  // e.g. "manipulability (session 20261220-...)"
  std::string text;   // shown verbatim (escaped), e.g. the manifest.yaml
};

// The page. `pictures`: PNG files to embed, in order (a file that cannot be read is named in the
// page instead). `settings`: one preformatted section each.
std::string FormatHtml(const Json& report, const std::vector<std::string>& pictures,
                       const std::vector<HtmlSection>& settings);

// Standard base64 (RFC 4648, with padding).
std::string Base64(std::string_view bytes);
// Text with & < > " escaped for HTML.
std::string HtmlEscape(std::string_view text);

}  // namespace tp::report
