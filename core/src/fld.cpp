// FLD dataset reader and writer.
#include "flctune/core/fld.hpp"

#include <cctype>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "flctune/base/error.hpp"
#include "flctune/core/numbers.hpp"

namespace flctune::core {
namespace {

std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string Show(std::string_view token) {
  std::string out = "'";
  for (char c : token.substr(0, 40)) {
    out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  if (token.size() > 40) out += "...";
  return out + "'";
}

}  // namespace

int Dataset::FindColumn(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Dataset ReadFld(const std::string& text, const std::string& source_name) {
  Dataset d;
  bool have_header = false;
  int line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line_number;
    std::string_view line(text.data() + start, end - start);
    start = end + 1;
    std::vector<std::string_view> fields = Fields(line);
    if (fields.empty()) continue;
    if (!have_header) {
      if (fields.front() == "#") {
        fields.erase(fields.begin());
      } else if (fields.front().front() == '#') {
        fields.front().remove_prefix(1);
      }
      if (fields.empty()) continue;
      std::set<std::string_view> seen;
      for (std::string_view f : fields) {
        // "#" marks the header and comments: a name starting with it would
        // not read back from WriteFld ("## a" is the names "#" and "a").
        if (f.front() == '#') throw ParseError(source_name, line_number, "a column name cannot start with '#': " + Show(f));
        if (!seen.insert(f).second) throw ParseError(source_name, line_number, "duplicate column name " + Show(f));
        d.names.emplace_back(f);
      }
      have_header = true;
      continue;
    }
    if (fields.front().front() == '#') continue;
    if (fields.size() != d.names.size()) {
      throw ParseError(source_name, line_number,
                       "expected " + std::to_string(d.names.size()) + " values, found " + std::to_string(fields.size()));
    }
    std::vector<double> row;
    row.reserve(fields.size());
    for (std::string_view f : fields) {
      const std::optional<double> v = ParseNumber(f);
      if (!v) throw ParseError(source_name, line_number, "expected a number, found " + Show(f));
      row.push_back(*v);
    }
    d.rows.push_back(std::move(row));
  }
  if (!have_header) throw ParseError(source_name, 0, "expected a header line of variable names, found an empty file");
  return d;
}

std::string WriteFld(const Dataset& dataset) {
  std::string out;
  for (std::size_t i = 0; i < dataset.names.size(); ++i) out += (i ? " " : "") + dataset.names[i];
  out += "\n";
  for (const std::vector<double>& row : dataset.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? " " : "") + FormatNumber(row[i]);
    out += "\n";
  }
  return out;
}

}  // namespace flctune::core
