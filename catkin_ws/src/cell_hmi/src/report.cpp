#include "cell_hmi/report.h"

#include <cmath>
#include <ctime>
#include <sstream>

namespace cell_hmi
{
namespace
{

using nlohmann::json;

std::string num(const json& v, int digits = 3)
{
  if (!v.is_number())
    return "-";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v.get<double>();
  return o.str();
}

std::string when(const json& v)
{
  if (!v.is_number())
    return "-";
  const std::time_t t = static_cast<std::time_t>(v.get<double>());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof(b), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

std::string str(const json& v) { return escapeHtml(v.is_string() ? v.get<std::string>() : v.is_null() ? "-" : v.dump()); }

}  // namespace

std::string escapeHtml(const std::string& text)
{
  std::string out;
  out.reserve(text.size());
  for (const char c : text)
    switch (c)
    {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  return out;
}

std::string sessionReportHtml(const json& s, const std::string& style)
{
  std::ostringstream h;
  const std::string id = std::to_string(s.value("id", 0));
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Session " << id << " report</title>" << style
    << "</head><body class=\"report\">\n";
  h << "<h1>Polishing session " << id << ": " << str(s["part"]["name"]) << " (" << str(s["part"]["material"]) << ")</h1>\n";
  h << "<table class=\"facts\"><tr><th>Strategy</th><td>" << str(s["strategy"]) << " (" << str(s["modality"]) << ")</td></tr>"
    << "<tr><th>State</th><td>" << str(s["state"]) << "</td></tr><tr><th>Operator</th><td>" << str(s["user"]) << "</td></tr>"
    << "<tr><th>Cell</th><td>" << str(s["cell"]) << "</td></tr><tr><th>Started</th><td>" << when(s["started_s"]) << "</td></tr>"
    << "<tr><th>Ended</th><td>" << (s["ended_s"].is_number() ? when(s["ended_s"]) : "unfinished") << "</td></tr>"
    << "<tr><th>Part size</th><td>" << num(s["part"]["size_x_m"]) << " m x " << num(s["part"]["size_y_m"]) << " m</td></tr></table>\n";
  h << "<h2>Steps</h2>\n<table class=\"grid\"><thead><tr><th>#</th><th>Step</th><th>Phase</th><th>Tool</th><th>State</th>"
       "<th>Duration (s)</th><th>Parameters</th><th>Sa (&micro;m)</th><th>Note</th></tr></thead><tbody>\n";
  for (const auto& st : s["steps"])
  {
    std::string params;
    for (const auto& [k, v] : st["parameters"].items())
      params += (params.empty() ? "" : ", ") + escapeHtml(k) + "=" + num(v, 2);
    const bool qa = st["phase"] == "QA";
    const std::string duration = st["ended_s"].is_number() ? num(json(st["ended_s"].get<double>() - st["started_s"].get<double>()), 1) : "-";
    const std::string sa = qa ? "measured " + num(st["qa_mean_sa_um"]) : num(st["sa_before_um"]) + " &rarr; " + num(st["sa_after_um"]);
    const std::string note = st.value("message", "").empty() ? st.value("reason", "") : st.value("message", "");
    h << "<tr class=\"state-" << str(st["state"]) << "\"><td>" << st.value("index", 0) << "</td><td>" << str(st["step"])
      << (st.value("intervention", false) ? " (intervention)" : "") << "</td><td>" << str(st["phase"]) << "</td><td>"
      << str(st["tool"]) << "</td><td>" << str(st["state"]) << "</td><td>" << duration << "</td><td>" << params << "</td><td>" << sa
      << "</td><td>" << escapeHtml(note) << "</td></tr>\n";
  }
  h << "</tbody></table>\n";
  for (const auto& m : s["qa"])
  {
    int go = 0, warn = 0, nogo = 0;
    for (const auto& p : m["patches"])
    {
      const std::string v = p["verdict"].is_string() ? p["verdict"].get<std::string>() : "";
      go += v == "go";
      warn += v == "warn";
      nogo += v == "no-go";
    }
    h << "<h2>QA of step " << m.value("step_index", 0) << " (" << str(m["step"]) << "): mean Sa " << num(m["mean_sa_um"])
      << " &micro;m; " << go << " go, " << warn << " warn, " << nogo << " no-go of " << m["patches"].size() << " patches</h2>\n";
    // The part as it lies: row 0 (the part's y = min) at the bottom.
    const int rows = m.value("rows", 0), cols = m.value("cols", 0);
    h << "<table class=\"qa\">";
    for (int r = rows - 1; r >= 0; --r)
    {
      h << "<tr>";
      for (int c = 0; c < cols; ++c)
      {
        const std::size_t i = static_cast<std::size_t>(r) * cols + c;
        if (i >= m["patches"].size())
        {
          h << "<td></td>";
          continue;
        }
        const json& p = m["patches"][i];
        const std::string v = p["verdict"].is_string() ? p["verdict"].get<std::string>() : "";
        h << "<td class=\"v-" << escapeHtml(v) << "\" title=\"" << str(p["zone"]) << "\">" << num(p["sa_um"]) << "</td>";
      }
      h << "</tr>";
    }
    h << "</table>\n";
    if (m.contains("zones"))
    {
      h << "<p>Verdict per zone (" << str(m["judged_at"]) << "): <b>" << str(m["verdict"]) << "</b></p>\n"
        << "<table class=\"grid\"><thead><tr><th>Zone</th><th>Patches</th><th>Mean Sa</th><th>Worst Sa</th>"
        << "<th>Target / warn / fail (&micro;m)</th><th>Verdict</th></tr></thead><tbody>\n";
      for (const auto& z : m["zones"])
        h << "<tr class=\"v-" << str(z["verdict"]) << "\"><td>" << str(z["zone"]) << "</td><td>" << z.value("patches", 0) << "</td><td>"
          << num(z["mean_sa_um"]) << "</td><td>" << num(z["max_sa_um"]) << "</td><td>" << num(z["target_sa_um"]) << " / "
          << num(z["warn_sa_um"]) << " / " << num(z["fail_sa_um"]) << "</td><td>" << str(z["verdict"]) << "</td></tr>\n";
      h << "</tbody></table>\n";
    }
  }
  h << "<h2>Messages and safety events</h2>\n<table class=\"grid\"><tbody>\n";
  for (const auto& m : s["messages"])
    h << "<tr class=\"sev-" << str(m["severity"]) << "\"><td>" << when(m["time_s"]) << "</td><td>" << str(m["severity"]) << "</td><td>"
      << str(m["source"]) << "</td><td>" << str(m["text"]) << "</td></tr>\n";
  h << "</tbody></table>\n</body></html>\n";
  return h.str();
}

}  // namespace cell_hmi
