#pragma once
/// Numeric CSV tables and 2-D grids for plugins, with errors that point into the CSV file.
#include <cstddef>
#include <hevsim/diagnostics.hpp>
#include <hevsim/export.hpp>
#include <string>
#include <vector>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// A numeric CSV file with one header row: columns by name.
struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[c][r]
  std::vector<int> lines;                    ///< 1-based file line of each data row
  std::size_t rows() const { return lines.size(); }
  /// Index of a column, or -1.
  int index(const std::string& name) const;
  /// The message for a column `name` the file lacks: "no column 'time_s' in the header (3 columns;
  /// did you mean 'Time_s'?)". Why no list of the header: the file may not be the one meant (a
  /// .env named as a cycle), so of its first line only a name close to the one asked for is shown.
  std::string no_column(const std::string& name) const;
};

/// Whether a header cell is a column name: 1 .. 64 characters of letters, digits and
/// _ . - + / % ( ) [ ] ^ *, a letter or _ first. The CSV readers refuse a first line of anything
/// else, without quoting it.
bool is_column_name(const std::string& cell);

/// Reads `file` (already resolved). A missing or unreadable file, or one that is not a regular
/// file of at most limits::kDataFileBytes, is reported at `named_at` (the scenario key that names
/// it); bad content is reported at its own line and column, and the reader stops after
/// limits::kDataFileDiagnostics problems. Of the file's content a message quotes only a short
/// excerpt of the first bad data cell; a cell is named by its column number, never by the header
/// text, and a first line that is not a header of column names (is_column_name) is refused
/// without quoting it. Accepts a UTF-8 byte-order mark; rejects UTF-16, empty files, a column
/// named twice, ragged rows, cells that are not finite decimal numbers.
CsvTable read_csv_table(const std::string& file, const Mark& named_at, const std::string& key_path);

/// A matrix CSV in the `row_axis\column_axis` layout: first header cell names both axes, the
/// rest of the header holds column-axis values, each row starts with its row-axis value.
struct Grid2D {
  std::string file;
  std::string row_axis, col_axis;  ///< e.g. "speed_rpm", "torque_Nm"
  std::vector<double> rows, cols;
  std::vector<double> values;  ///< row-major, rows.size() x cols.size()
  double at(std::size_t r, std::size_t c) const { return values[r * cols.size() + c]; }
};

/// Reads a matrix CSV; axes must be strictly increasing, values finite.
Grid2D read_grid_csv(const std::string& file, const Mark& named_at, const std::string& key_path);

/// Index i with x[i] <= xq < x[i+1] (clamped to [0, n-2]); x strictly increasing, n >= 2.
std::size_t find_interval(const std::vector<double>& x, double xq);

/// find_interval() for one fixed axis, O(1) when the axis is uniformly spaced (most maps are),
/// a binary search otherwise. The axis must outlive it.
class AxisIndex {
 public:
  AxisIndex() = default;
  explicit AxisIndex(const std::vector<double>& x);
  std::size_t find(double xq) const {
    if (!uniform_) return find_interval(*x_, xq);
    const double s = (xq - x0_) * inv_dx_;
    if (!(s > 0)) return 0;
    std::size_t i = static_cast<std::size_t>(s);
    if (i > last_) return last_;
    // Why the correction: the product can round across a node; keep x[i] <= xq < x[i+1].
    if (xq < (*x_)[i])
      --i;
    else if (i < last_ && xq >= (*x_)[i + 1])
      ++i;
    return i;
  }

 private:
  const std::vector<double>* x_ = nullptr;
  bool uniform_ = false;
  double x0_ = 0, inv_dx_ = 0;
  std::size_t last_ = 0;
};

/// Piecewise-linear interpolation, held constant outside [x.front(), x.back()].
double interp1(const std::vector<double>& x, const std::vector<double>& y, double xq);

/// True when v is strictly increasing.
bool strictly_increasing(const std::vector<double>& v);

}  // namespace hevsim
HEVSIM_SDK_API_END
