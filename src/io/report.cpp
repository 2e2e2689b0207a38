#include "vsaopt/io/report.hpp"

#include <cstdio>
#include <sstream>

#include "vsaopt/build_info.hpp"

namespace vsaopt::io {
namespace {

/// A table cell: pipes would end the cell, newlines the row.
std::string cell(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|')
      out += "\\|";
    else if (ch == '\n')
      out += ' ';
    else
      out += ch;
  }
  return out.empty() ? "—" : out;
}

void claim_table(std::ostringstream& out, const std::vector<repro::ClaimRow>& rows,
                 const char* first) {
  out << "| " << first << " | model | method | ours | the paper | verdict | why |\n"
      << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    out << "| " << cell(r.item) << " | " << cell(r.model) << " | " << cell(r.method) << " | "
        << cell(r.ours) << " | " << cell(r.paper) << " | **" << cell(r.verdict) << "** | "
        << cell(r.why) << " |\n";
  out << '\n';
}

/// The errata file with its headings moved two levels down, below the report's "## Errata".
std::string demoted(const std::string& markdown) {
  std::istringstream in(markdown);
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) out << (line.rfind('#', 0) == 0 ? "##" : "") << line << '\n';
  return out.str();
}

}  // namespace

std::string paper_report(const repro::PaperRun& run, const std::string& date) {
  std::ostringstream out;
  double total = 0.0;
  for (const auto& s : run.steps) total += s.seconds;
  char buf[160];
  out << "# Reproduction of Haddadin et al. (2011), \"Maximizing the link velocity of elastic "
         "joints\"\n\n";
  std::snprintf(buf, sizeof buf, "%.1f s", total);
  out << "vsaopt commit `" << build_info::commit << "`, run on " << date << ", " << buf
      << " in all. Every number below comes from this run; the only literals are the paper's "
         "statements, quoted with their figure or equation.\n\n";
  out << "## Cases A–H (Table 1)\n\n";
  claim_table(out, run.cases, "case");
  out << "## Further claims\n\n";
  claim_table(out, run.claims, "claim");
  out << "## Figures\n\nEach as PNG and SVG, drawn from the CSV beside it.\n\n";
  for (const auto& f : run.figures) {
    const std::string stem = f.file_name.substr(0, f.file_name.size() - 4);
    out << "### " << f.caption << "\n\n![" << stem << "](" << stem << ".png)\n\nData: `"
        << f.file_name << "` (" << f.rows.size() << " rows).\n\n";
  }
  out << "## Parameters\n\nReconstructed values (not given by the paper) are marked ✱.\n\n"
      << "| parameter | value |\n|---|---|\n";
  for (const auto& p : run.parameters)
    out << "| " << cell(p.name) << (p.reconstructed ? " ✱" : "") << " | " << cell(p.value)
        << " |\n";
  out << "\n## Solve times\n\n| step | wall time |\n|---|---|\n";
  for (const auto& s : run.steps) {
    std::snprintf(buf, sizeof buf, "%.2f s", s.seconds);
    out << "| " << cell(s.name) << " | " << buf << " |\n";
  }
  out << "\n## Errata (docs/errata.md)\n\n" << demoted(build_info::errata);
  return out.str();
}

}  // namespace vsaopt::io
