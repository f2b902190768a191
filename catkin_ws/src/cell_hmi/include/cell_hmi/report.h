// A session's report: one self-contained HTML page (no script) of the summary that
// sessionSummaryJson gives, for the screen and for paper (headless Chromium prints it to PDF:
// `hmi_report`). Every text from the database is HTML-escaped.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace cell_hmi
{

/// `style`: what goes into <head> for the looks (a <link> to report.css, or a <style> block).
std::string sessionReportHtml(const nlohmann::json& summary, const std::string& style);
/// Text as HTML text or attribute value.
std::string escapeHtml(const std::string& text);

}  // namespace cell_hmi
