// The three artifacts every `mforge experiment` writes: a CSV file (the raw numbers), a markdown table
// (for docs/results/*.md) and, in svg_plot.hpp, an SVG plot. A Table is plain text cells: experiments
// format their numbers once (formatCell), so the CSV and the markdown show the same digits.
#pragma once

#include <string>
#include <vector>

namespace mforge::experiments {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each row has columns.size() cells

  void addRow(std::vector<std::string> row);
};

// RFC 4180: comma separated, "\n" line ends, a cell quoted when it holds a comma, quote or line break
// (quotes doubled).
std::string toCsv(const Table& table);

// A GitHub-flavoured markdown table; `|` in a cell is escaped. Columns are left aligned except those
// `numeric` marks, which are right aligned.
std::string toMarkdown(const Table& table, const std::vector<bool>& numeric = {});

// A number for a table: fixed `decimals` digits after the point; NaN (no data) prints as "-".
std::string formatCell(double value, int decimals);

}  // namespace mforge::experiments
