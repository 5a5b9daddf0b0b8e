#pragma once
// Golden files (tests/golden/, docs/golden.md): a table of rows "labels : values", written with
// full precision under a header that says what produced it, when, and the tolerance the check
// applies; the check recomputes the table and compares it with the committed file.
#include <string>
#include <vector>

namespace femdem::golden {

// How two numbers of a row compare: |a - b| <= relative * scale + absolute, with scale
// max(|a|, |b|) (per value) or the largest |value| of the committed row (per row: tensors
// whose small entries are round-off of the large ones).
struct Tolerance {
  double relative = 0.0, absolute = 0.0;
  bool per_row = false;
  std::string reason;  // one line, written into the header
};

struct Row {
  std::string labels;               // compared exactly (case names, kinds)
  std::vector<std::string> values;  // integers compared exactly, the others with the tolerance
};

struct Table {
  std::string name;         // file stem: data/<name>.golden
  std::string description;  // header lines (without '#'), what the rows are
  std::string columns;      // one header line naming the columns
  Tolerance tolerance;
  std::vector<Row> rows;

  void add(std::string labels, std::vector<std::string> values);
};

// Full precision: 17 significant digits round-trip every double.
std::string number(double v);
std::string integer(long long v);

// Write the table with its provenance header (commit, command, date, tolerance).
void write_golden(const Table& table, const std::string& path, const std::string& commit,
                  const std::string& command);

// Compare the recomputed table with the committed file (the tolerance read from the file's
// header). Returns the mismatches, one line each (empty: the check passed); throws
// std::runtime_error naming the file if it cannot be read or parsed.
std::vector<std::string> compare_golden(const Table& table, const std::string& path);

}  // namespace femdem::golden
