#include "vsaopt/sweep/journal.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "vsaopt/io/input_error.hpp"

namespace vsaopt::sweep {
namespace {

using nlohmann::json;

/// JSON has no NaN or infinities; a row has them (a failed point's objective, no deflection
/// excess): they are written as the strings "nan", "inf", "-inf".
json number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

double number_from(const json& j) {
  if (j.is_number()) return j.get<double>();
  const std::string s = j.get<std::string>();
  if (s == "nan") return std::nan("");
  if (s == "inf") return INFINITY;
  if (s == "-inf") return -INFINITY;
  throw std::invalid_argument("not a number: " + s);
}

json row_json(const Row& r) {
  const ocp::Solution& s = r.solution;
  json times = json::array();
  for (double t : s.switch_times) times.push_back(number(t));
  return {{"point", r.index},
          {"values", r.values},
          {"status", ocp::to_string(s.status)},
          {"method", s.method},
          {"objective", number(s.objective)},
          {"speed_gain", number(r.speed_gain)},
          {"final_time", number(s.final_time)},
          {"switch_times", times},
          {"max_abs_deflection", number(s.max_abs_deflection)},
          {"deflection_excess", number(s.deflection_excess)},
          {"solve_time_s", number(s.solve_time_s)},
          {"iterations", s.iterations},
          {"message", s.message}};
}

Row row_from(const json& j) {
  Row r;
  r.index = j.at("point").get<std::size_t>();
  r.values = j.at("values").get<std::vector<std::string>>();
  const auto status = ocp::status_from_string(j.at("status").get<std::string>());
  if (!status) throw std::invalid_argument("unknown status");
  ocp::Solution& s = r.solution;
  s.status = *status;
  s.method = j.at("method").get<std::string>();
  s.objective = number_from(j.at("objective"));
  r.speed_gain = number_from(j.at("speed_gain"));
  s.final_time = number_from(j.at("final_time"));
  for (const json& t : j.at("switch_times")) s.switch_times.push_back(number_from(t));
  s.max_abs_deflection = number_from(j.at("max_abs_deflection"));
  s.deflection_excess = number_from(j.at("deflection_excess"));
  s.solve_time_s = number_from(j.at("solve_time_s"));
  s.iterations = j.at("iterations").get<int>();
  s.message = j.at("message").get<std::string>();
  return r;
}

JournalHeader header_from(const json& j) {
  JournalHeader h;
  h.problem = j.at("problem").get<std::string>();
  h.fingerprint = j.at("fingerprint").get<std::string>();
  h.points = j.at("points").get<std::size_t>();
  h.keys = j.at("keys").get<std::vector<std::string>>();
  h.shard = {j.at("shard").at(0).get<int>(), j.at("shard").at(1).get<int>()};
  if (h.shard.k < 1 || h.shard.k > h.shard.n) throw std::invalid_argument("bad shard");
  return h;
}

constexpr int kFormat = 1;

/// Non-UTF-8 bytes (a value's or a message's) become U+FFFD rather than stopping the sweep.
std::string dumped(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

}  // namespace

std::string sweep_fingerprint(const std::string& problem_text, const std::vector<Axis>& axes,
                              const std::string& max_time) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
  auto mix = [&](const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xffu) * 1099511628211ull;  // a separator no text holds, so fields cannot run together
  };
  mix(problem_text);
  for (const Axis& a : axes) {
    mix(a.key);
    for (const std::string& v : a.values) mix(v);
  }
  mix(max_time);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::optional<JournalContents> read_journal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!std::filesystem::exists(path)) return std::nullopt;
    throw io::InputError(path, 0, "", "cannot read the sweep journal");
  }
  JournalContents c;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (in.eof()) break;  // no newline after it: a write cut short by a kill
    try {
      const json j = json::parse(line);
      if (number == 1) {
        if (j.value("vsaopt_sweep_journal", 0) != kFormat)
          throw std::invalid_argument("not a vsaopt sweep journal (format 1)");
        c.header = header_from(j);
      } else if (j.contains("complete")) {
        c.complete = j.at("complete").get<bool>();
      } else {
        Row r = row_from(j);
        if (r.index >= c.header.points || r.values.size() != c.header.keys.size())
          throw std::invalid_argument("a point outside the grid");
        c.rows[r.index] = std::move(r);
      }
    } catch (const std::exception& e) {
      throw io::InputError(path, number, "",
                           std::string("not a line of a sweep journal: ") + e.what());
    }
    c.valid_bytes += line.size() + 1;
  }
  if (c.valid_bytes == 0) return std::nullopt;  // killed before its header was whole: nothing done
  return c;
}

JournalWriter JournalWriter::create(const std::string& path, const JournalHeader& header) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot create the sweep journal");
  JournalWriter w(path, f);
  w.write_line(dumped(json{{"vsaopt_sweep_journal", kFormat},
                           {"problem", header.problem},
                           {"fingerprint", header.fingerprint},
                           {"points", header.points},
                           {"keys", header.keys},
                           {"shard", {header.shard.k, header.shard.n}}}));
  return w;
}

JournalWriter JournalWriter::resume(const std::string& path, std::uintmax_t valid_bytes) {
  std::error_code ec;
  std::filesystem::resize_file(path, valid_bytes, ec);
  if (ec) throw std::runtime_error(path + ": cannot continue the sweep journal: " + ec.message());
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (!f) throw std::runtime_error(path + ": cannot continue the sweep journal");
  return JournalWriter(path, f);
}

JournalWriter::JournalWriter(JournalWriter&& other) noexcept
    : path_(std::move(other.path_)), file_(other.file_) {
  other.file_ = nullptr;
}

JournalWriter::~JournalWriter() {
  if (file_) std::fclose(file_);
}

std::string row_line(const Row& row) { return dumped(row_json(row)); }

Row row_from_line(const std::string& line) { return row_from(json::parse(line)); }

void JournalWriter::append(const Row& row) { write_line(row_line(row)); }

void JournalWriter::mark_complete() { write_line(dumped(json{{"complete", true}})); }

void JournalWriter::write_line(const std::string& line) {
  // One write of the whole line, then fsync: a kill leaves either the line or a cut tail that
  // read_journal skips, never a line that parses to something else.
  const std::string text = line + '\n';
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0 ||
      ::fsync(::fileno(file_)) != 0)
    throw std::runtime_error(path_ + ": cannot write the sweep journal");
}

Merged merge_journals(const std::vector<std::string>& paths) {
  Merged m;
  std::map<std::size_t, Row> rows;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::optional<JournalContents> c = read_journal(paths[i]);
    if (!c) throw io::InputError(paths[i], 0, "", "no sweep journal here (or an empty one)");
    if (i == 0) {
      m.header = c->header;
      m.header.shard = {};
    } else if (c->header.fingerprint != m.header.fingerprint ||
               c->header.points != m.header.points || c->header.keys != m.header.keys) {
      throw io::InputError(paths[i], 0, "",
                           "a journal of another sweep than " + paths[0] +
                               "'s (the problem file, the --set axes or --max-time differ)");
    }
    for (auto& [index, row] : c->rows)
      if (!rows.emplace(index, std::move(row)).second) m.duplicates.push_back(index);
  }
  for (std::size_t i = 0; i < m.header.points; ++i)
    if (!rows.count(i)) m.missing.push_back(i);
  for (auto& [index, row] : rows) m.rows.push_back(std::move(row));
  return m;
}

}  // namespace vsaopt::sweep
