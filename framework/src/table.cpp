#include <hevsim/table.hpp>
#include <hevsim/value.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hevsim {

int CsvTable::index(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r' || s[a] == '"')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r' || s[b - 1] == '"')) --b;
  return s.substr(a, b - a);
}

struct Cell {
  std::string text;
  int col;  // 1-based column of the cell's first character
};

std::vector<Cell> split(const std::string& line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::string raw = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::size_t lead = 0;
    while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) ++lead;
    cells.push_back(Cell{trim(raw), static_cast<int>(start + lead + 1)});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string show(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 40)) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  return out;
}

std::vector<std::string> read_lines(const std::string& file, const Mark& named_at, const std::string& key_path) {
  // Why: a directory opens as a stream and then reads as nothing ("file is empty").
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw ConfigError(named_at, key_path, "'" + file + "' is a directory, not a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(named_at, key_path, "cannot open file '" + file + "' (" + std::strerror(errno) + ")");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (in.bad()) throw ConfigError(named_at, key_path, "cannot read file '" + file + "'");
  return lines;
}

bool is_blank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

bool parse_number(const std::string& text, double& out) {
  Value v = Value::scalar(text, {});
  return v.parse_double(out);
}

}  // namespace

CsvTable read_csv_table(const std::string& file, const Mark& named_at, const std::string& key_path) {
  const auto lines = read_lines(file, named_at, key_path);
  CsvTable t;
  t.file = file;
  std::size_t li = 0;
  // Why leading '#' lines only: a log can carry its provenance (e.g. SYNTHETIC) in its own header,
  // while a '#' anywhere else is still a bad row.
  while (li < lines.size() && (is_blank(lines[li]) || lines[li][0] == '#')) ++li;
  if (li == lines.size()) throw ConfigError(Mark{file, 1, 1}, key_path, "file is empty (expected a header row and data rows)");
  for (const auto& c : split(lines[li])) t.header.push_back(c.text);
  const std::size_t ncol = t.header.size();
  for (std::size_t c = 0; c < ncol; ++c)
    if (t.header[c].empty() || t.header[c].find('\0') != std::string::npos)
      throw ConfigError(Mark{file, static_cast<int>(li + 1), 1}, key_path, "header cell " + std::to_string(c + 1) + " is empty or not text");
  t.columns.assign(ncol, {});
  Diagnostics diags;
  for (++li; li < lines.size(); ++li) {
    if (is_blank(lines[li])) continue;
    const int ln = static_cast<int>(li + 1);
    const auto cells = split(lines[li]);
    if (cells.size() != ncol) {
      diags.error(Mark{file, ln, 1}, key_path,
                  "row has " + std::to_string(cells.size()) + " cells, header has " + std::to_string(ncol));
      if (diags.size() >= 20) break;
      continue;
    }
    for (std::size_t c = 0; c < ncol; ++c) {
      double d = 0;
      if (!parse_number(cells[c].text, d)) {
        diags.error(Mark{file, ln, cells[c].col}, key_path,
                    "column '" + show(t.header[c]) + "': not a finite number (got '" + show(cells[c].text) + "')");
        continue;
      }
      t.columns[c].push_back(d);
    }
    t.lines.push_back(ln);
    if (diags.size() >= 20) break;
  }
  diags.throw_if_any();
  if (t.lines.empty()) throw ConfigError(Mark{file, 1, 1}, key_path, "file has a header but no data rows");
  return t;
}

Grid2D read_grid_csv(const std::string& file, const Mark& named_at, const std::string& key_path) {
  const auto lines = read_lines(file, named_at, key_path);
  Grid2D g;
  g.file = file;
  std::size_t li = 0;
  // Leading '#' lines are comments (provenance), as in read_csv_table.
  while (li < lines.size() && (is_blank(lines[li]) || lines[li][0] == '#')) ++li;
  if (li == lines.size()) throw ConfigError(Mark{file, 1, 1}, key_path, "file is empty (expected a `row_axis\\column_axis` header)");
  const auto head = split(lines[li]);
  const int head_line = static_cast<int>(li + 1);
  const std::size_t bs = head[0].text.find('\\');
  if (bs == std::string::npos || head.size() < 3)
    throw ConfigError(Mark{file, head_line, 1}, key_path,
                      "first header cell must read `row_axis\\column_axis` and name at least two columns (got '" +
                          show(head[0].text) + "')");
  g.row_axis = head[0].text.substr(0, bs);
  g.col_axis = head[0].text.substr(bs + 1);
  Diagnostics diags;
  for (std::size_t c = 1; c < head.size(); ++c) {
    double d = 0;
    if (!parse_number(head[c].text, d))
      diags.error(Mark{file, head_line, head[c].col}, key_path, "column-axis value is not a finite number (got '" + show(head[c].text) + "')");
    g.cols.push_back(d);
  }
  diags.throw_if_any();
  for (std::size_t c = 1; c < g.cols.size(); ++c)
    if (!(g.cols[c] > g.cols[c - 1]))
      diags.error(Mark{file, head_line, head[c + 1].col}, key_path,
                  "column axis '" + g.col_axis + "' is not strictly increasing (got " + head[c + 1].text + " after " + head[c].text + ")");
  std::vector<int> row_lines;
  for (++li; li < lines.size(); ++li) {
    if (is_blank(lines[li])) continue;
    const int ln = static_cast<int>(li + 1);
    const auto cells = split(lines[li]);
    if (cells.size() != head.size()) {
      diags.error(Mark{file, ln, 1}, key_path, "row has " + std::to_string(cells.size()) + " cells, header has " + std::to_string(head.size()));
      continue;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double d = 0;
      if (!parse_number(cells[c].text, d)) {
        diags.error(Mark{file, ln, cells[c].col}, key_path, "not a finite number (got '" + show(cells[c].text) + "')");
        d = std::nan("");
      }
      if (c == 0) g.rows.push_back(d);
      else g.values.push_back(d);
    }
    if (!g.rows.empty() && g.rows.size() >= 2 && !(g.rows.back() > g.rows[g.rows.size() - 2]) && std::isfinite(g.rows.back()))
      diags.error(Mark{file, ln, cells[0].col}, key_path,
                  "row axis '" + g.row_axis + "' is not strictly increasing (got " + cells[0].text + ")");
    if (diags.size() >= 20) break;
  }
  diags.throw_if_any();
  if (g.rows.size() < 2) throw ConfigError(Mark{file, head_line, 1}, key_path, "a grid needs at least two rows");
  return g;
}

std::size_t find_interval(const std::vector<double>& x, double xq) {
  const std::size_t n = x.size();
  if (xq <= x.front()) return 0;
  if (xq >= x[n - 2]) return n - 2;
  return static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin()) - 1;
}

AxisIndex::AxisIndex(const std::vector<double>& x) : x_(&x) {
  const std::size_t n = x.size();
  last_ = n >= 2 ? n - 2 : 0;
  if (n < 3) return;
  const double dx = (x.back() - x.front()) / static_cast<double>(n - 1);
  for (std::size_t i = 1; i < n; ++i)
    if (std::fabs((x[i] - x[i - 1]) - dx) > 1e-9 * std::max(1.0, std::fabs(dx))) return;
  uniform_ = dx > 0;
  x0_ = x.front();
  inv_dx_ = 1.0 / dx;
}

double interp1(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (x.size() == 1) return y.front();
  if (xq <= x.front()) return y.front();
  if (xq >= x.back()) return y.back();
  const std::size_t i = find_interval(x, xq);
  const double t = (xq - x[i]) / (x[i + 1] - x[i]);
  return y[i] + t * (y[i + 1] - y[i]);
}

bool strictly_increasing(const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1])) return false;
  return true;
}

}  // namespace hevsim
