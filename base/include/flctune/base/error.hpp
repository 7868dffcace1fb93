// Errors at parse and construction boundaries (every module reads files, so
// the located error is a base type).
//
// Library code throws only for bad input or misuse at these boundaries, never
// from an evaluation loop. Every parser error carries where it happened, so a
// user sees `file:line: what was expected, what was found`.
#pragma once

#include <stdexcept>
#include <string>

namespace flctune {

// A located error in an input file (FLL, FIS, FCL, JSON, TOML, SDF, maps...).
// what() is "file:line: message" (or "file: message" when line is 0).
class ParseError : public std::runtime_error {
 public:
  ParseError(std::string file, int line, std::string message)
      : std::runtime_error(Format(file, line, message)),
        file_(std::move(file)),
        line_(line),
        message_(std::move(message)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }            // 1-based; 0 when not known
  const std::string& message() const { return message_; }

  static std::string Format(const std::string& file, int line, const std::string& message) {
    std::string out = file.empty() ? std::string("<input>") : file;
    if (line > 0) out += ":" + std::to_string(line);
    return out + ": " + message;
  }

 private:
  std::string file_;
  int line_;
  std::string message_;
};

}  // namespace flctune
