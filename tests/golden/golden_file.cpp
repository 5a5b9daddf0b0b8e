#include "golden_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace femdem::golden {

void Table::add(std::string labels, std::vector<std::string> values) {
  rows.push_back({std::move(labels), std::move(values)});
}

std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  std::string s = buffer;
  // Always a floating-point token (so that it is never mistaken for an exact integer).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string integer(long long v) {
  return std::to_string(v);
}

namespace {

bool is_integer_token(const std::string& s) {
  return !s.empty() && s.find_first_not_of("+-0123456789") == std::string::npos;
}

std::string utc_date() {
  const std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buffer;
}

std::vector<std::string> split(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string token; in >> token;) out.push_back(token);
  return out;
}

std::string join(const std::vector<std::string>& tokens) {
  std::string out;
  for (const auto& t : tokens) out += (out.empty() ? "" : " ") + t;
  return out;
}

struct Committed {
  Tolerance tolerance;
  bool has_tolerance = false;
  std::vector<Row> rows;
  std::vector<int> lines;  // line number of each row
};

// "# tolerance: relative R absolute A per-value|per-row"
Tolerance parse_tolerance(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string k1, k2, scale;
  Tolerance t;
  if (!(in >> k1 >> t.relative >> k2 >> t.absolute >> scale) || k1 != "relative" ||
      k2 != "absolute" || (scale != "per-value" && scale != "per-row"))
    throw std::runtime_error(where + ": expected '# tolerance: relative R absolute A per-value" +
                             "|per-row'");
  t.per_row = scale == "per-row";
  return t;
}

Committed read_committed(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the golden file");
  Committed c;
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const std::string where = path + ":" + std::to_string(line_number);
    if (line.rfind("# tolerance:", 0) == 0) {
      c.tolerance = parse_tolerance(line.substr(12), where);
      c.has_tolerance = true;
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(" : ");
    if (colon == std::string::npos)
      throw std::runtime_error(where + ": expected a row 'labels : values'");
    c.rows.push_back({join(split(line.substr(0, colon))), split(line.substr(colon + 3))});
    c.lines.push_back(line_number);
  }
  if (!c.has_tolerance) throw std::runtime_error(path + ": no '# tolerance:' line in the header");
  return c;
}

std::string tolerance_line(const Tolerance& t) {
  std::ostringstream s;
  s << "relative " << t.relative << " absolute " << t.absolute
    << (t.per_row ? " per-row" : " per-value");
  return s.str();
}

}  // namespace

void write_golden(const Table& table, const std::string& path, const std::string& commit,
                  const std::string& command) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << "# femdem golden file: " << table.name << "\n";
    std::istringstream description(table.description);
    for (std::string line; std::getline(description, line);) out << "# " << line << "\n";
    out << "# produced by: " << command << "\n"
        << "# code: femdem commit " << commit << "\n"
        << "# date: " << utc_date() << "\n"
        << "# tolerance: " << tolerance_line(table.tolerance) << "\n"
        << "# why this tolerance: " << table.tolerance.reason << "\n"
        << "# columns: " << table.columns << "\n";
    for (const Row& r : table.rows) out << r.labels << " : " << join(r.values) << "\n";
    out.flush();
    if (!out) throw std::runtime_error(temporary + ": cannot write");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": cannot replace it with " + temporary);
}

std::vector<std::string> compare_golden(const Table& table, const std::string& path) {
  const Committed c = read_committed(path);
  std::vector<std::string> out;
  if (c.rows.size() != table.rows.size())
    out.push_back(path + ": " + std::to_string(c.rows.size()) + " rows, recomputed " +
                  std::to_string(table.rows.size()));
  const Tolerance& t = c.tolerance;
  for (std::size_t r = 0; r < std::min(c.rows.size(), table.rows.size()); ++r) {
    const Row &want = c.rows[r], &got = table.rows[r];
    const std::string where = path + ":" + std::to_string(c.lines[r]) + " [" + want.labels + "]";
    if (want.labels != got.labels || want.values.size() != got.values.size()) {
      out.push_back(where + ": recomputed row is [" + got.labels + "] with " +
                    std::to_string(got.values.size()) + " values");
      continue;
    }
    double row_scale = 0.0;
    for (const auto& v : want.values)
      if (!is_integer_token(v)) row_scale = std::max(row_scale, std::abs(std::stod(v)));
    for (std::size_t k = 0; k < want.values.size(); ++k) {
      const std::string &a = want.values[k], &b = got.values[k];
      const std::string column = "value " + std::to_string(k + 1);
      if (is_integer_token(a) || is_integer_token(b)) {
        if (a != b) out.push_back(where + " " + column + ": " + b + " instead of " + a);
        continue;
      }
      const double x = std::stod(a), y = std::stod(b);
      const double scale = t.per_row ? row_scale : std::max(std::abs(x), std::abs(y));
      const double limit = t.relative * scale + t.absolute;
      if (!(std::abs(x - y) <= limit)) {
        std::ostringstream s;
        s.precision(3);
        s << where << " " << column << ": " << b << " instead of " << a << " (difference "
          << std::abs(x - y) << ", limit " << limit << ")";
        out.push_back(s.str());
      }
    }
  }
  return out;
}

}  // namespace femdem::golden
