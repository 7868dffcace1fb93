// FLD, fuzzylite's dataset format: a header of variable names, then one row
// of numbers per line.
//
//   Ambient Power InversePower        <- header (a leading "#" is allowed: "# a b c")
//   0.000000000 nan nan
//   0.000977517 0.750000000 0.221671502
//
// Fields are separated by spaces or tabs; numbers are decimal or exponent
// notation, "nan", "inf", "-inf" (any case, signed). After the header, blank
// lines and lines starting with '#' are skipped.
#pragma once

#include <string>
#include <vector>

namespace flctune::core {

struct Dataset {
  std::vector<std::string> names;          // column names, in order
  std::vector<std::vector<double>> rows;   // every row has names.size() values

  // Index of the column with that name, or -1.
  int FindColumn(const std::string& name) const;
};

// Parses FLD text. Throws flctune::ParseError(source_name, line, message)
// when there is no header, a header name repeats or starts with '#', a row has the wrong number
// of values ("expected 3 values, found 2"), or a field is not a number
// ("expected a number, found 'abc'").
Dataset ReadFld(const std::string& text, const std::string& source_name);

// Header line of names separated by one space, then each row with numbers in
// their shortest exact form (so ReadFld(WriteFld(d)) == d, NaN included).
std::string WriteFld(const Dataset& dataset);

}  // namespace flctune::core
