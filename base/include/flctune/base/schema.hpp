// Field tables: one declaration per config key (key, C++ member, unit, legal
// range, meaning) that drives reading, validation at the key's own line, the
// resolved writer and the reference docs. A struct's schema is written once
// beside the struct (sim/robot_config.hpp: RobotDef, SensorDef, WorldDef,
// OdometryDef), and every file that holds the struct reads it through it, so
// one key has one spelling everywhere (docs/architecture.md, "Schema").
//
//   const Schema<RobotDef> s{"robot", "RobotDef", {
//       Number<RobotDef>("radius_m", &RobotDef::radius_m, "m", Above(0.0).AtMost(2.0), "bumper disc radius"),
//       ...}};
//   s.Read(reader, def);            // every present key; then every field's rule, at its key's line
//   s.Write(out, def);              // "radius_m = 0.178\n"..., numbers that read back bit-identically
//   s.Validate(def);                // "RobotDef::radius_m = 3; must be in (0, 2]" or nullopt
//                                   // (Read reports "robot.radius_m: " and it at radius_m's line)
//   s.Reference(RobotDef{});        // a markdown table: key | unit | legal | default | meaning
//
// A field's rule may read other fields of the struct (SensorDef::max_range_m
// > min_range_m); it is checked after the whole table is read.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "flctune/base/numbers.hpp"
#include "flctune/base/toml_reader.hpp"

namespace flctune::base {

// A closed/open interval on the real line for a Number or Integer field.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool finite = true;  // +-inf are refused unless false; NaN always is
  bool say_finite = false;  // Text() says "finite and > 0" (the optimizers' wording)
  std::string note;         // Text() adds " (note)": "<= 0 means 1/n"

  bool Contains(double v) const {
    if (std::isnan(v)) return false;
    if (finite && std::isinf(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  // "in (0, 2]", ">= 0", "> 0", "<= 10", "any finite number".
  std::string Text() const {
    const std::string finite_and = say_finite ? "finite and " : "";
    const std::string tail = note.empty() ? "" : " (" + note + ")";
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi) {
      return std::string("in ") + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) + (hi_open ? ")" : "]") +
             tail;
    }
    if (has_lo) return finite_and + (lo_open ? "> " : ">= ") + FormatNumber(lo) + tail;
    if (has_hi) return finite_and + (hi_open ? "< " : "<= ") + FormatNumber(hi) + tail;
    return (finite ? "finite" : "a number") + tail;
  }
  Range AtMost(double v) const { Range r = *this; r.hi = v; r.hi_open = false; return r; }
  Range Below(double v) const { Range r = *this; r.hi = v; r.hi_open = true; return r; }
  Range Finite() const { Range r = *this; r.say_finite = true; return r; }
  Range Note(std::string text) const { Range r = *this; r.note = std::move(text); return r; }
  // NaN is refused, +-inf allowed (target_cost = -inf: off).
  Range OrInfinite() const { Range r = *this; r.finite = false; return r; }
};
inline Range Any() { return Range{}; }
inline Range AtLeast(double v) { Range r; r.lo = v; return r; }
inline Range Above(double v) { Range r; r.lo = v; r.lo_open = true; return r; }
inline Range AtMostR(double v) { Range r; r.hi = v; return r; }
inline Range Between(double lo, double hi) { Range r; r.lo = lo; r.hi = hi; return r; }

template <class S>
struct Field {
  std::string key;      // TOML key
  std::string member;   // C++ member, for messages ("radius_m" -> "RobotDef::radius_m")
  std::string unit;     // docs: "m", "rad/s", "" for a pure number
  std::string meaning;  // docs, one line
  std::string legal;    // docs: the rule as text ("in (0, 2]")
  // Reads the key into s when present; true when it was present.
  std::function<bool(toml_reader::Reader&, S&)> read;
  // The value as TOML text ("0.178", "true", "\"lidar\"").
  std::function<std::string(const S&)> write;
  // The value in messages ("-1" where TOML text is "-1.0").
  std::function<std::string(const S&)> show;
  // The rule the value breaks ("must be in (0, 2]"), or nullopt.
  std::function<std::optional<std::string>(const S&)> check;
  // Whether Write() writes the key; empty = always. For a key added after
  // files were written: written only when it differs from its old meaning,
  // so that resolved files (and the fingerprints made of them) of earlier
  // runs keep their bytes.
  std::function<bool(const S&)> written_when;

  // The C++ member when it is not spelled like the key
  // (budget.generations is StoppingOptions::max_generations).
  Field Member(std::string name) && {
    member = std::move(name);
    return std::move(*this);
  }
  Field WrittenWhen(std::function<bool(const S&)> when) && {
    written_when = std::move(when);
    return std::move(*this);
  }
};

namespace schema_detail {
inline std::string Quoted(const std::string& s) { return toml_reader::Quote(s); }
// f with its rule replaced: `rule` returns what the value breaks or nullopt.
template <class S>
Field<S> WithRule(Field<S> f, std::string legal, std::function<std::optional<std::string>(const S&)> rule) {
  f.legal = std::move(legal);
  f.check = [rule = std::move(rule)](const S& s) -> std::optional<std::string> {
    if (auto broken = rule(s)) return "must be " + *broken;
    return std::nullopt;
  };
  return f;
}
}  // namespace schema_detail

// A double member. `rule`, when given, replaces the range check (a rule that
// reads other fields); `legal` then documents it.
template <class S>
Field<S> Number(const char* key, double S::*m, const char* unit, Range range, const char* meaning) {
  Field<S> f;
  f.key = key;
  f.member = key;
  f.unit = unit;
  f.meaning = meaning;
  f.legal = range.Text();
  f.read = [key, m](toml_reader::Reader& r, S& s) { return r.Double(key, s.*m); };
  f.write = [m](const S& s) { return toml_reader::F(s.*m); };
  f.show = [m](const S& s) { return FormatNumber(s.*m); };
  f.check = [m, range](const S& s) -> std::optional<std::string> {
    if (range.Contains(s.*m)) return std::nullopt;
    return "must be " + range.Text();
  };
  return f;
}
template <class S>
Field<S> Number(const char* key, double S::*m, const char* unit, std::string legal,
                std::function<bool(const S&)> ok, const char* meaning) {
  return schema_detail::WithRule<S>(Number<S>(key, m, unit, Any(), meaning), legal,
                                 [ok, legal](const S& s) -> std::optional<std::string> {
                                   if (ok(s)) return std::nullopt;
                                   return legal;
                                 });
}
template <class S>
Field<S> Integer(const char* key, int S::*m, Range range, const char* meaning) {
  Field<S> f;
  f.key = key;
  f.member = key;
  f.meaning = meaning;
  f.legal = range.Text();
  f.read = [key, m](toml_reader::Reader& r, S& s) { return r.Int(key, s.*m); };
  f.write = [m](const S& s) { return std::to_string(s.*m); };
  f.show = f.write;
  f.check = [m, range](const S& s) -> std::optional<std::string> {
    if (range.Contains(static_cast<double>(s.*m))) return std::nullopt;
    return "must be " + range.Text();
  };
  return f;
}
// A member whose rule is a function: `rule` returns what the value breaks
// ("in [1, population_size = 40]") or nullopt; `legal` documents it.
template <class S>
Field<S> NumberRule(const char* key, double S::*m, const char* unit, std::string legal,
                    std::function<std::optional<std::string>(const S&)> rule, const char* meaning) {
  return schema_detail::WithRule<S>(Number<S>(key, m, unit, Any(), meaning), std::move(legal), std::move(rule));
}
template <class S>
Field<S> IntegerRule(const char* key, int S::*m, std::string legal,
                     std::function<std::optional<std::string>(const S&)> rule, const char* meaning) {
  return schema_detail::WithRule<S>(Integer<S>(key, m, Any(), meaning), std::move(legal), std::move(rule));
}
// A count that may exceed int (budget.evaluations); any value >= 0.
template <class S>
Field<S> Count(const char* key, std::uint64_t S::*m, const char* meaning) {
  Field<S> f;
  f.key = key;
  f.member = key;
  f.meaning = meaning;
  f.legal = ">= 0";
  f.read = [key, m](toml_reader::Reader& r, S& s) { return r.UInt64(key, s.*m); };
  f.write = [m](const S& s) { return std::to_string(s.*m); };
  f.show = f.write;
  f.check = [](const S&) -> std::optional<std::string> { return std::nullopt; };
  return f;
}
template <class S>
Field<S> Flag(const char* key, bool S::*m, const char* meaning) {
  Field<S> f;
  f.key = key;
  f.member = key;
  f.meaning = meaning;
  f.legal = "true, false";
  f.read = [key, m](toml_reader::Reader& r, S& s) { return r.Bool(key, s.*m); };
  f.write = [m](const S& s) { return toml_reader::B(s.*m); };
  f.show = f.write;
  f.check = [](const S&) -> std::optional<std::string> { return std::nullopt; };
  return f;
}
// An enum member spelled as one of `names`.
template <class S, class E>
Field<S> Choice(const char* key, E S::*m, std::vector<std::pair<std::string, E>> names, const char* meaning) {
  Field<S> f;
  f.key = key;
  f.member = key;
  f.meaning = meaning;
  for (std::size_t i = 0; i < names.size(); ++i) f.legal += (i ? ", " : "") + schema_detail::Quoted(names[i].first);
  f.read = [key, m, names, legal = f.legal](toml_reader::Reader& r, S& s) {
    std::string text;
    if (!r.String(key, text)) return false;
    for (const auto& [name, value] : names) {
      if (name == text) {
        s.*m = value;
        return true;
      }
    }
    r.Fail(key, "'" + text + "' is not one of " + legal);
  };
  f.write = [m, names](const S& s) {
    for (const auto& [name, value] : names) {
      if (value == s.*m) return schema_detail::Quoted(name);
    }
    return std::string("\"?\"");
  };
  f.show = f.write;
  f.check = [](const S&) -> std::optional<std::string> { return std::nullopt; };
  return f;
}

// An old key refused with "did you mean <hint>".
struct RenamedKey {
  std::string old_key;
  std::string hint;  // the new key and, when the unit changed, how to convert
};

template <class S>
struct Schema {
  std::string table;      // "robot": the TOML table, for messages and docs
  std::string type_name;  // "RobotDef": for Validate()'s messages
  std::vector<Field<S>> fields;
  std::vector<RenamedKey> renamed;

  // Reads every present key of the table behind `r`, then checks every
  // field's rule; a broken rule is Validate()'s message at its key's line
  // (the table's line when the key is absent). Old spellings are refused by
  // r.Finish().
  void Read(toml_reader::Reader& r, S& s) const {
    ReadKeys(r, s);
    Check(r, s);
  }
  // The two halves of Read, for a caller that adjusts between them.
  void ReadKeys(toml_reader::Reader& r, S& s) const {
    for (const Field<S>& f : fields) f.read(r, s);
    for (const RenamedKey& k : renamed) r.Renamed(k.old_key, k.hint);
  }
  void Check(toml_reader::Reader& r, const S& s) const {
    for (const Field<S>& f : fields) {
      if (auto rule = f.check(s)) throw ParseError(r.file(), r.Line(f.key), r.Path(f.key) + ": " + Message(f, s, *rule));
    }
  }
  // "key = value" lines, one per field, in table order.
  void Write(std::ostream& o, const S& s) const {
    for (const Field<S>& f : fields) {
      if (!f.written_when || f.written_when(s)) o << f.key << " = " << f.write(s) << "\n";
    }
  }
  // The first broken rule as "Type::member = value; rule".
  std::optional<std::string> Validate(const S& s) const {
    for (const Field<S>& f : fields) {
      if (auto rule = f.check(s)) return Message(f, s, *rule);
    }
    return std::nullopt;
  }
  // Every broken rule, in table order.
  std::vector<std::string> Problems(const S& s) const {
    std::vector<std::string> out;
    for (const Field<S>& f : fields) {
      if (auto rule = f.check(s)) out.push_back(Message(f, s, *rule));
    }
    return out;
  }
  std::string Message(const Field<S>& f, const S& s, const std::string& rule) const {
    return type_name + "::" + f.member + " = " + f.show(s) + "; " + rule;
  }
  // A markdown table of the fields with the defaults of `defaults`.
  std::string Reference(const S& defaults) const {
    std::string out = "| key | unit | legal | default | meaning |\n|---|---|---|---|---|\n";
    for (const Field<S>& f : fields) {
      out += "| `" + f.key + "` | " + (f.unit.empty() ? "-" : f.unit) + " | " + f.legal + " | `" + f.write(defaults) +
             "` | " + f.meaning + " |\n";
    }
    for (const RenamedKey& k : renamed) out += "| ~~`" + k.old_key + "`~~ | | refused | | old spelling: " + k.hint + " |\n";
    return out;
  }
  const Field<S>* Find(const std::string& key) const {
    for (const Field<S>& f : fields) {
      if (f.key == key) return &f;
    }
    return nullptr;
  }
};

// The table [schema.table] of `parent` (schema.table "optimizer.ga" is the
// key "ga" of the reader of [optimizer]), when present: its keys, then
// unknown keys refused (Finish), then every rule at its key's line. True
// when the table was there.
template <class S>
bool ReadTable(toml_reader::Reader& parent, const Schema<S>& schema, S& s) {
  const std::size_t dot = schema.table.rfind('.');
  const std::string key = dot == std::string::npos ? schema.table : schema.table.substr(dot + 1);
  const toml::table* t = parent.Table(key);
  if (!t) return false;
  toml_reader::Reader r(*t, parent.Path(key), parent.file());
  schema.ReadKeys(r, s);
  r.Finish();
  schema.Check(r, s);
  return true;
}
// "### `[table]` (Type)" and the table's markdown reference with `defaults`.
template <class S>
std::string TableReference(const Schema<S>& schema, const S& defaults) {
  return "\n### `[" + schema.table + "]` (" + schema.type_name + ")\n\n" + schema.Reference(defaults);
}
// "\n[table]\n" and the table's keys, as the resolved files write them.
template <class S>
void WriteTable(std::ostream& o, const Schema<S>& schema, const S& s) {
  o << "\n[" << schema.table << "]\n";
  schema.Write(o, s);
}

}  // namespace flctune::base
