// The one TOML reader of flctune (campaign, robot, controller and scenario
// files): a table reader with typed getters that remember which keys were
// read, and Finish() that rejects every other key with its line and a "did
// you mean". Keys renamed by a schema change are refused with the new name
// (Renamed). Field tables (schema.hpp) are read through it.
//
// Every error is a flctune::ParseError "file:line: table.key: message".
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "flctune/base/error.hpp"
#include "flctune/base/numbers.hpp"

namespace flctune::base::toml_reader {

// Levenshtein distance, for "did you mean" on typos.
inline int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

inline int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// Reads one TOML table: typed getters that remember which keys were used, and
// Finish() that rejects every other key (typos) with its line.
class Reader {
 public:
  Reader(const toml::table& table, std::string prefix, const std::string& file)
      : table_(table), prefix_(std::move(prefix)), file_(file) {}

  std::string Path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  int Line(const std::string& key) const {
    for (auto&& [k, v] : table_) {
      if (k.str() == key) return static_cast<int>(k.source().begin.line ? k.source().begin.line : v.source().begin.line);
    }
    return static_cast<int>(table_.source().begin.line);
  }
  const std::string& file() const { return file_; }
  int TableLine() const { return static_cast<int>(table_.source().begin.line); }
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    throw ParseError(file_, Line(key), Path(key) + ": " + message);
  }
  const toml::node* Node(const std::string& key) {
    allowed_.insert(key);
    return table_.get(key);
  }
  bool Has(const std::string& key) {
    allowed_.insert(key);
    return table_.contains(key);
  }

  bool Double(const std::string& key, double& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    if (auto d = n->value_exact<double>()) {
      out = *d;
    } else if (auto i = n->value_exact<std::int64_t>()) {
      out = static_cast<double>(*i);
    } else {
      Fail(key, std::string("expected a number, found ") + TypeName(*n));
    }
    return true;
  }
  bool Int(const std::string& key, int& out) {
    std::int64_t v = 0;
    if (!Int64(key, v)) return false;
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) Fail(key, "integer out of range");
    out = static_cast<int>(v);
    return true;
  }
  bool Int64(const std::string& key, std::int64_t& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    auto i = n->value_exact<std::int64_t>();
    if (!i) Fail(key, std::string("expected an integer, found ") + TypeName(*n));
    out = *i;
    return true;
  }
  bool UInt64(const std::string& key, std::uint64_t& out) {
    std::int64_t v = 0;
    if (!Int64(key, v)) return false;
    if (v < 0) Fail(key, "expected an integer >= 0, found " + std::to_string(v));
    out = static_cast<std::uint64_t>(v);
    return true;
  }
  bool Bool(const std::string& key, bool& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    auto b = n->value_exact<bool>();
    if (!b) Fail(key, std::string("expected true or false, found ") + TypeName(*n));
    out = *b;
    return true;
  }
  bool String(const std::string& key, std::string& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    auto s = n->value_exact<std::string>();
    if (!s) Fail(key, std::string("expected a string, found ") + TypeName(*n));
    out = *s;
    return true;
  }
  bool Strings(const std::string& key, std::vector<std::string>& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a) Fail(key, std::string("expected an array of strings, found ") + TypeName(*n));
    out.clear();
    for (const toml::node& e : *a) {
      auto s = e.value_exact<std::string>();
      if (!s) Fail(key, std::string("expected an array of strings, found an element of type ") + TypeName(e));
      out.push_back(*s);
    }
    return true;
  }
  // An array of `lo` to `hi` finite numbers (integers or floats).
  bool Numbers(const std::string& key, std::vector<double>& out, std::size_t lo, std::size_t hi) {
    const toml::node* n = Node(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a) Fail(key, std::string("expected an array of numbers, found ") + TypeName(*n));
    out.clear();
    for (const toml::node& e : *a) {
      auto v = e.value<double>();
      if (!v || !(e.is_integer() || e.is_floating_point())) {
        Fail(key, std::string("expected an array of numbers, found an element of type ") + TypeName(e));
      }
      if (!std::isfinite(*v)) Fail(key, "holds a value that is not finite");
      out.push_back(*v);
    }
    if (out.size() < lo || out.size() > hi) {
      Fail(key, "must hold " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                    " numbers, found " + std::to_string(out.size()));
    }
    return true;
  }
  // Whether the key is there, without counting it as read.
  bool Contains(const std::string& key) const { return table_.contains(key); }
  const toml::table* Table(const std::string& key) {
    const toml::node* n = Node(key);
    if (!n) return nullptr;
    const toml::table* t = n->as_table();
    if (!t) Fail(key, std::string("expected a table, found ") + TypeName(*n));
    return t;
  }
  const toml::array* TableArray(const std::string& key) {
    const toml::node* n = Node(key);
    if (!n) return nullptr;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) Fail(key, std::string("expected an array of tables ([[") + Path(key) + "]])");
    return a;
  }

  // Unknown keys are errors (they are typos): name the key, its line and the
  // nearest known key.
  void Finish() const {
    for (auto&& [k, v] : table_) {
      const std::string key(k.str());
      if (allowed_.count(key)) continue;
      const int line = static_cast<int>(k.source().begin.line ? k.source().begin.line : v.source().begin.line);
      if (auto old = renamed_.find(key); old != renamed_.end()) {
        throw ParseError(file_, line, "'" + Path(key) + "' is an old spelling (did you mean " + old->second + "?)");
      }
      std::string best;
      int best_d = 1 << 30;
      for (const std::string& a : allowed_) {
        const int d = EditDistance(key, a);
        if (d < best_d) best_d = d, best = a;
      }
      std::string message = "unknown key '" + Path(key) + "'";
      if (!best.empty() && best_d <= std::max<int>(2, static_cast<int>(key.size()) / 3)) {
        message += " (did you mean '" + Path(best) + "'?)";
      } else if (!allowed_.empty()) {
        message += " (known keys:";
        for (const std::string& a : allowed_) message += " " + a;
        message += ")";
      }
      throw ParseError(file_, line, message);
    }
  }
  // Marks keys as known without reading them (for "did you mean" suggestions).
  void Allow(std::initializer_list<const char*> keys) {
    for (const char* k : keys) allowed_.insert(k);
  }

  // An old spelling: Finish() refuses `old_key` with "did you mean <hint>"
  // (`hint` names the new key, e.g. "'robot.max_w_radps' (rad/s; 180 deg/s =
  // 3.141592653589793)").
  void Renamed(const std::string& old_key, const std::string& hint) { renamed_[old_key] = hint; }

  static const char* TypeName(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      case toml::node_type::date: return "a date";
      case toml::node_type::time: return "a time";
      case toml::node_type::date_time: return "a date-time";
      default: return "nothing";
    }
  }

 private:
  const toml::table& table_;
  std::string prefix_;
  const std::string& file_;
  std::set<std::string> allowed_;
  std::map<std::string, std::string> renamed_;
};

// Parses TOML text; a syntax error is a ParseError at its line.
inline toml::table ParseToml(const std::string& text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ParseError(file, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
}

// "check(v) ? ok : message" helpers that raise at the key's line.
inline void Require(Reader& r, const std::string& key, bool ok, const std::string& rule, const std::string& value) {
  if (!ok) r.Fail(key, "= " + value + "; " + rule);
}

inline std::string Num(double v) { return base::FormatNumber(v); }

// Writers of the resolved files: TOML strings, floats that read back
// bit-identically, booleans.
inline std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

// A TOML float that reads back bit-identically (integers get ".0" so the
// reader sees a float; our reader accepts either).
inline std::string F(double v) {
  std::string s = base::FormatNumber(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "nan"/"inf" contain 'n'
  return s;
}
inline std::string B(bool b) { return b ? "true" : "false"; }

}  // namespace flctune::base::toml_reader
