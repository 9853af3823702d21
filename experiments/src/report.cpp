#include "mforge/experiments/report.hpp"

#include <cassert>
#include <cmath>

#include <fmt/format.h>

namespace mforge::experiments {

void Table::addRow(std::vector<std::string> row) {
  assert(row.size() == columns.size());
  rows.push_back(std::move(row));
}

namespace {

std::string csvCell(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string quoted = "\"";
  for (char c : cell) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string csvLine(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    line += csvCell(cells[i]);
  }
  return line + "\n";
}

std::string markdownCell(const std::string& cell) {
  std::string out;
  for (char c : cell) {
    if (c == '|') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out;
}

std::string markdownLine(const std::vector<std::string>& cells) {
  std::string line = "|";
  for (const auto& c : cells) {
    // Appended piece by piece: `" " + cell + " |"` trips GCC 12's -Wrestrict false positive.
    line += ' ';
    line += markdownCell(c);
    line += " |";
  }
  return line + "\n";
}

}  // namespace

std::string toCsv(const Table& table) {
  std::string text = csvLine(table.columns);
  for (const auto& row : table.rows) text += csvLine(row);
  return text;
}

std::string toMarkdown(const Table& table, const std::vector<bool>& numeric) {
  std::string text = markdownLine(table.columns);
  text += "|";
  for (std::size_t i = 0; i < table.columns.size(); ++i)
    text += (i < numeric.size() && numeric[i]) ? "---:|" : "---|";
  text += "\n";
  for (const auto& row : table.rows) text += markdownLine(row);
  return text;
}

std::string formatCell(double value, int decimals) {
  if (std::isnan(value)) return "-";
  std::string s = fmt::format("{:.{}f}", value, decimals);
  // Never print "-0.00": a value that rounds to zero is zero.
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

}  // namespace mforge::experiments
