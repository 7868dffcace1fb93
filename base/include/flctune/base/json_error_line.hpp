// The line of JSON text at which nlohmann::json::parse gave up.
//
// Every JSON reader of flctune (rule sets, checkpoints, the study's records)
// reports a malformed file as "file:line: message". nlohmann's parse_error
// carries the byte offset of the error, but its out_of_range 406, thrown for
// a number too large for a double ("1e400"), carries none. Both come from the
// same place in nlohmann's parser, which hands the position to its SAX
// handler before the DOM handler throws; parsing the text a second time with
// a handler that only records that position gives the line for either kind.
// The second pass costs one more parse of a file that is being refused.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

namespace flctune {

namespace json_error_line_detail {
// Accepts every event and remembers where the first error was.
class FirstErrorPosition final : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::json::exception&) override {
    position_ = position;
    return false;
  }
  std::size_t position() const { return position_; }

 private:
  std::size_t position_ = std::string::npos;  // npos: no error
};
}  // namespace json_error_line_detail

// 1-based line of the first error nlohmann::json::parse(text) reports: the
// line holding the last byte read when it stopped (the line of the text's
// end when it parses; callers ask only after a failure).
inline int JsonErrorLine(const std::string& text) {
  json_error_line_detail::FirstErrorPosition sax;
  nlohmann::json::sax_parse(text, &sax);
  const std::size_t position = sax.position();
  // position counts the bytes read, the offending one included.
  const std::size_t end = position == std::string::npos ? text.size() : (position == 0 ? 0 : position - 1);
  int line = 1;
  for (std::size_t i = 0; i < end && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

}  // namespace flctune
