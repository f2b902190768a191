// hmi_report: a session's report from the cell's database, as the HMI serves it
// (GET /api/sessions/ID/report.html), but self-contained (the style inlined) and, with a PDF path,
// printed to PDF by headless Chromium (CHROMIUM, default /usr/bin/chromium).
//   hmi_report [--thresholds FILE] DATABASE_URL SESSION_ID OUT.html [OUT.pdf]
// With the part's thresholds (cell_description/config/process/thresholds.yaml) each QA map has its
// verdict per zone, as in the HMI.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "cell_hmi/api.h"
#include "cell_hmi/report.h"
#include "cell_process/database.h"
#include "cell_process/qa_model.h"

namespace
{

/// Runs argv without a shell; its exit code (or -1).
int run(const std::vector<std::string>& args)
{
  const pid_t pid = fork();
  if (pid < 0)
    return -1;
  if (pid == 0)
  {
    std::vector<char*> argv;
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0)
    return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

int main(int argc, char** argv)
{
  std::string thresholds_file;
  std::vector<char*> args(argv, argv + argc);
  if (args.size() >= 3 && std::string(args[1]) == "--thresholds")
  {
    thresholds_file = args[2];
    args.erase(args.begin() + 1, args.begin() + 3);
  }
  argc = static_cast<int>(args.size());
  argv = args.data();
  if (argc != 4 && argc != 5)
  {
    std::cerr << "usage: hmi_report [--thresholds FILE] DATABASE_URL SESSION_ID OUT.html [OUT.pdf]\n";
    return 2;
  }
  try
  {
    std::optional<cell_process::Thresholds> thresholds;
    if (!thresholds_file.empty())
      thresholds = cell_process::loadThresholds(thresholds_file);
    const std::string id_text = argv[2];
    if (id_text.empty() || id_text.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("a session id is a positive number: '" + id_text + "'");
    auto db = cell_process::Database::open(argv[1]);
    const auto summary = cell_hmi::sessionSummaryJson(*db, std::stoll(id_text), thresholds ? &*thresholds : nullptr);
    if (!summary)
      throw std::invalid_argument("no session " + id_text);
    std::ifstream css_file(std::string(CELL_HMI_WWW_DIR) + "/report.css");
    std::stringstream css;
    css << css_file.rdbuf();
    const std::filesystem::path html = std::filesystem::absolute(argv[3]);
    std::ofstream(html) << cell_hmi::sessionReportHtml(*summary, "<style>" + css.str() + "</style>");
    std::cout << "wrote " << html.string() << "\n";
    if (argc == 5)
    {
      const char* chromium = std::getenv("CHROMIUM");
      const std::filesystem::path pdf = std::filesystem::absolute(argv[4]);
      std::filesystem::remove(pdf);
      const int rc = run({ chromium ? chromium : "/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu",
                           "--disable-background-networking", "--disable-component-update", "--no-first-run",
                           "--no-pdf-header-footer", "--print-to-pdf=" + pdf.string(), "file://" + html.string() });
      std::ifstream in(pdf, std::ios::binary);
      char magic[5] = {};
      in.read(magic, 4);
      if (rc != 0 || std::string(magic) != "%PDF")
        throw std::runtime_error("headless Chromium did not print " + pdf.string() + " (exit " + std::to_string(rc) + ")");
      std::cout << "wrote " << pdf.string() << "\n";
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "hmi_report: " << e.what() << "\n";
    return 1;
  }
}
