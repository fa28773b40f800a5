#include <algorithm>
#include <cmath>
#include <cstring>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/table.hpp>
#include <hevsim/text.hpp>
#include <hevsim/value.hpp>
#include <map>

namespace hevsim {

int CsvTable::index(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

std::string CsvTable::no_column(const std::string& name) const {
  const std::string dym = did_you_mean(name, header);
  return "no column '" + excerpt(name, 64) + "' in the header (" + std::to_string(header.size()) +
         (header.size() == 1 ? " column" : " columns") + (dym.empty() ? "" : "; did you mean '" + dym + "'?") + ")";
}

bool is_column_name(const std::string& cell) {
  if (cell.empty() || cell.size() > 64) return false;
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!letter(cell[0])) return false;
  for (char c : cell)
    if (!letter(c) && !(c >= '0' && c <= '9') && !std::strchr(".-+/%()[]^*", c)) return false;
  return true;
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

// Why an excerpt: a scenario may name any readable file as a cycle or a map; the messages about
// it quote at most a short piece of the offending cell.
std::string show(const std::string& s) { return excerpt(s); }

/// " (got 'excerpt')" for the first bad cell of a file, "" for the others: the messages locate
/// every problem, but a file that is not what it was said to be is not printed row by row.
struct Quote {
  bool used = false;
  std::string operator()(const std::string& cell) {
    if (used) return "";
    used = true;
    return " (got '" + show(cell) + "')";
  }
};

/// The lines of a data file, one at a time (a file of short rows would take far more memory as a
/// vector of strings than as its text).
class Lines {
 public:
  Lines(const std::string& file, const Mark& named_at, const std::string& key_path) {
    std::string err;
    if (!read_regular_file(file, limits::kDataFileBytes, "data files", text_, err))
      throw ConfigError(named_at, key_path, err);
    if (text_.size() >= 2 && ((text_[0] == '\xff' && text_[1] == '\xfe') || (text_[0] == '\xfe' && text_[1] == '\xff')))
      throw ConfigError(Mark{file, 1, 1}, key_path,
                        "file is UTF-16 encoded (byte-order mark FF FE or FE FF); save it as UTF-8");
    // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first header cell.
    if (text_.compare(0, 3, "\xef\xbb\xbf") == 0) pos_ = 3;
  }
  /// The next line (without its line end) and its 1-based number; false at the end.
  bool next(std::string& line, int& ln) {
    if (pos_ >= text_.size()) return false;
    std::size_t eol = text_.find('\n', pos_);
    if (eol == std::string::npos) eol = text_.size();
    line.assign(text_, pos_, eol - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = eol + 1;
    ln = ++line_;
    return true;
  }
  /// The next line that is not blank.
  bool next_filled(std::string& line, int& ln) {
    while (next(line, ln))
      if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
    return false;
  }
  /// The first filled line that is not a comment. Why leading '#' lines only: a file can carry its
  /// provenance (e.g. SYNTHETIC) in its own header, while a '#' anywhere else is still a bad row.
  bool header(std::string& line, int& ln) {
    while (next_filled(line, ln))
      if (line[line.find_first_not_of(" \t\r")] != '#') return true;
    return false;
  }

 private:
  std::string text_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

/// Refuses a first line that is not a header of column names, without quoting any of it (why: a
/// scenario may name any readable file as a data file, and a .env's first line is a secret).
void check_header_names(const std::vector<Cell>& head, std::size_t first, const std::string& file, int line,
                        const std::string& key_path) {
  for (std::size_t c = first; c < head.size(); ++c)
    if (!is_column_name(head[c].text))
      throw ConfigError(Mark{file, line, head[c].col}, key_path,
                        "header cell " + std::to_string(c + 1) +
                            " is not a column name (1 .. 64 letters, digits and _ . - + / % ( ) [ ] ^ *, a letter or _ "
                            "first): the first line of a data file names its columns; is this the file meant?");
}

/// Rejects a header naming one column twice (which one would a plugin read?).
void check_unique_header(const std::vector<Cell>& head, std::size_t first, const std::string& file, int line,
                         const std::string& key_path) {
  std::map<std::string, std::size_t> seen;
  Diagnostics d;
  for (std::size_t c = first; c < head.size(); ++c) {
    auto ins = seen.emplace(head[c].text, c);
    if (!ins.second)
      d.error(Mark{file, line, head[c].col}, key_path,
              "column '" + show(head[c].text) + "' appears twice in the header (columns " +
                  std::to_string(ins.first->second + 1) + " and " + std::to_string(c + 1) + ")");
  }
  d.throw_if_any();
}

/// Stops a reader after limits::kDataFileDiagnostics problems, saying so.
bool enough(Diagnostics& d, const std::string& file, int line, const std::string& key_path) {
  if (d.size() < limits::kDataFileDiagnostics) return false;
  d.error(Mark{file, line, 1}, key_path,
          "stopped after " + std::to_string(limits::kDataFileDiagnostics) +
              " problems in this file; is it the file meant?");
  return true;
}

bool parse_number(const std::string& text, double& out) {
  Value v = Value::scalar(text, {});
  return v.parse_double(out);
}

}  // namespace

CsvTable read_csv_table(const std::string& file, const Mark& named_at, const std::string& key_path) {
  Lines lines(file, named_at, key_path);
  CsvTable t;
  t.file = file;
  std::string line;
  int ln = 0;
  if (!lines.header(line, ln))
    throw ConfigError(Mark{file, 1, 1}, key_path, "file is empty (expected a header row and data rows)");
  const auto head_cells = split(line);
  for (const auto& c : head_cells) t.header.push_back(c.text);
  const std::size_t ncol = t.header.size();
  for (std::size_t c = 0; c < ncol; ++c)
    if (t.header[c].empty() || t.header[c].find('\0') != std::string::npos)
      throw ConfigError(Mark{file, ln, 1}, key_path, "header cell " + std::to_string(c + 1) + " is empty or not text");
  check_header_names(head_cells, 0, file, ln, key_path);
  check_unique_header(head_cells, 0, file, ln, key_path);
  t.columns.assign(ncol, {});
  Diagnostics diags;
  Quote quote;
  while (lines.next_filled(line, ln)) {
    const auto cells = split(line);
    if (cells.size() != ncol) {
      diags.error(Mark{file, ln, 1}, key_path,
                  "row has " + std::to_string(cells.size()) + " cells, header has " + std::to_string(ncol));
      if (enough(diags, file, ln, key_path)) break;
      continue;
    }
    for (std::size_t c = 0; c < ncol; ++c) {
      double d = 0;
      if (!parse_number(cells[c].text, d)) {
        diags.error(Mark{file, ln, cells[c].col}, key_path,
                    "column " + std::to_string(c + 1) + ": not a finite number" + quote(cells[c].text));
        continue;
      }
      t.columns[c].push_back(d);
    }
    t.lines.push_back(ln);
    if (enough(diags, file, ln, key_path)) break;
  }
  diags.throw_if_any();
  if (t.lines.empty()) throw ConfigError(Mark{file, 1, 1}, key_path, "file has a header but no data rows");
  return t;
}

Grid2D read_grid_csv(const std::string& file, const Mark& named_at, const std::string& key_path) {
  Lines lines(file, named_at, key_path);
  Grid2D g;
  g.file = file;
  std::string line;
  int ln = 0;
  if (!lines.header(line, ln))
    throw ConfigError(Mark{file, 1, 1}, key_path, "file is empty (expected a `row_axis\\column_axis` header)");
  const auto head = split(line);
  const int head_line = ln;
  const std::size_t bs = head[0].text.find('\\');
  // Why nothing of it is quoted: a first line of another form may be a secret (check_header_names).
  if (bs == std::string::npos || head.size() < 3 || !is_column_name(head[0].text.substr(0, bs)) ||
      !is_column_name(head[0].text.substr(bs + 1)))
    throw ConfigError(Mark{file, head_line, 1}, key_path,
                      "first header cell must read `row_axis\\column_axis` (two column names) and the header must "
                      "name at least two columns; is this the file meant?");
  g.row_axis = head[0].text.substr(0, bs);
  g.col_axis = head[0].text.substr(bs + 1);
  // (A repeated column-axis value is caught below: the axis must be strictly increasing.)
  Diagnostics diags;
  Quote quote;
  for (std::size_t c = 1; c < head.size(); ++c) {
    double d = 0;
    if (!parse_number(head[c].text, d))
      diags.error(Mark{file, head_line, head[c].col}, key_path,
                  "column-axis value " + std::to_string(c) + " is not a finite number");
    g.cols.push_back(d);
  }
  diags.throw_if_any();
  for (std::size_t c = 1; c < g.cols.size(); ++c)
    if (!(g.cols[c] > g.cols[c - 1]))
      diags.error(Mark{file, head_line, head[c + 1].col}, key_path,
                  "column axis '" + show(g.col_axis) + "' is not strictly increasing (got " + show(head[c + 1].text) +
                      " after " + show(head[c].text) + ")");
  while (lines.next_filled(line, ln)) {
    const auto cells = split(line);
    if (cells.size() != head.size()) {
      diags.error(Mark{file, ln, 1}, key_path,
                  "row has " + std::to_string(cells.size()) + " cells, header has " + std::to_string(head.size()));
      if (enough(diags, file, ln, key_path)) break;
      continue;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double d = 0;
      if (!parse_number(cells[c].text, d)) {
        diags.error(Mark{file, ln, cells[c].col}, key_path, "not a finite number" + quote(cells[c].text));
        d = std::nan("");
      }
      if (c == 0)
        g.rows.push_back(d);
      else
        g.values.push_back(d);
    }
    if (!g.rows.empty() && g.rows.size() >= 2 && !(g.rows.back() > g.rows[g.rows.size() - 2]) &&
        std::isfinite(g.rows.back()))
      diags.error(Mark{file, ln, cells[0].col}, key_path,
                  "row axis '" + show(g.row_axis) + "' is not strictly increasing (got " + show(cells[0].text) + ")");
    if (enough(diags, file, ln, key_path)) break;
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
