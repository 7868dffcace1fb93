// Small XML reader (xml.hpp).
#include "xml.hpp"

#include <cstring>

#include "flctune/base/error.hpp"

namespace flctune::sim::xml {

const Element* Element::Child(const std::string& child_name) const {
  for (const Element& c : children) {
    if (c.name == child_name) return &c;
  }
  return nullptr;
}

std::vector<const Element*> Element::Children(const std::string& child_name) const {
  std::vector<const Element*> out;
  for (const Element& c : children) {
    if (c.name == child_name) out.push_back(&c);
  }
  return out;
}

const std::string* Element::Attribute(const std::string& key) const {
  for (const auto& kv : attributes) {
    if (kv.first == key) return &kv.second;
  }
  return nullptr;
}

namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::string& file) : s_(text), file_(file) {}

  Element Document() {
    SkipMisc();
    if (AtEnd()) Fail("empty document: no root element");
    if (Peek() != '<') Fail("text before the root element");
    Element root = ParseElement(0);
    SkipMisc();
    if (!AtEnd()) Fail("content after the root element </" + root.name + ">");
    return root;
  }

 private:
  [[noreturn]] void Fail(const std::string& message) const { throw ParseError(file_, line_, message); }
  [[noreturn]] void FailAt(int line, const std::string& message) const { throw ParseError(file_, line, message); }
  bool AtEnd() const { return i_ >= s_.size(); }
  char Peek(std::size_t k = 0) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }
  bool StartsWith(const char* p) const { return s_.compare(i_, std::strlen(p), p) == 0; }
  void Advance(std::size_t k = 1) {
    for (std::size_t j = 0; j < k && i_ < s_.size(); ++j) {
      if (s_[i_] == '\n') ++line_;
      ++i_;
    }
  }
  void SkipSpace() {
    while (!AtEnd() && (Peek() == ' ' || Peek() == '\t' || Peek() == '\n' || Peek() == '\r')) Advance();
  }
  // Skips up to and including `end`; fails with `what` when absent.
  void SkipPast(const char* end, const char* what) {
    const int start_line = line_;
    const std::size_t at = s_.find(end, i_);
    if (at == std::string::npos) FailAt(start_line, std::string("unclosed ") + what);
    Advance(at + std::strlen(end) - i_);
  }
  // Whitespace, comments, processing instructions and <!DOCTYPE>.
  void SkipMisc() {
    for (;;) {
      SkipSpace();
      if (StartsWith("<!--")) {
        SkipPast("-->", "comment <!--");
      } else if (StartsWith("<?")) {
        SkipPast("?>", "processing instruction <?");
      } else if (StartsWith("<!DOCTYPE")) {
        SkipPast(">", "<!DOCTYPE");
      } else {
        return;
      }
    }
  }
  static bool NameChar(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.' || c == ':';
  }
  std::string Name() {
    const std::size_t b = i_;
    while (!AtEnd() && NameChar(Peek())) Advance();
    if (b == i_) Fail(AtEnd() ? "unexpected end of file in a tag" : std::string("expected a name, found '") + Peek() + "'");
    return s_.substr(b, i_ - b);
  }
  // Appends character data with entities decoded.
  void AppendDecoded(std::string* out, std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j) {
      if (s_[j] != '&') {
        out->push_back(s_[j]);
        continue;
      }
      const std::size_t semi = s_.find(';', j);
      if (semi == std::string::npos || semi > e || semi - j > 10) Fail("unterminated entity reference");
      const std::string ent = s_.substr(j + 1, semi - j - 1);
      if (ent == "lt") out->push_back('<');
      else if (ent == "gt") out->push_back('>');
      else if (ent == "amp") out->push_back('&');
      else if (ent == "quot") out->push_back('"');
      else if (ent == "apos") out->push_back('\'');
      else if (!ent.empty() && ent[0] == '#') {
        // Numeric references: keep ASCII only (SDF has no use for more).
        const bool hex = ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X');
        char* endp = nullptr;
        const long v = std::strtol(ent.c_str() + (hex ? 2 : 1), &endp, hex ? 16 : 10);
        if (endp == nullptr || *endp != '\0' || v <= 0 || v > 127) Fail("unsupported character reference &" + ent + ";");
        out->push_back(static_cast<char>(v));
      } else {
        Fail("unknown entity &" + ent + ";");
      }
      j = semi;
    }
  }

  Element ParseElement(int depth) {
    if (depth > 256) Fail("elements nested deeper than 256 levels");
    Element el;
    el.line = line_;
    Advance();  // '<'
    el.name = Name();
    for (;;) {
      SkipSpace();
      if (AtEnd()) FailAt(el.line, "unclosed start tag <" + el.name);
      if (StartsWith("/>")) {
        Advance(2);
        return el;
      }
      if (Peek() == '>') {
        Advance();
        break;
      }
      std::string key = Name();
      SkipSpace();
      if (Peek() != '=') Fail("attribute '" + key + "' of <" + el.name + "> has no '=value'");
      Advance();
      SkipSpace();
      const char q = Peek();
      if (q != '"' && q != '\'') Fail("attribute '" + key + "' of <" + el.name + ">: value must be quoted");
      Advance();
      const std::size_t b = i_;
      while (!AtEnd() && Peek() != q) Advance();
      if (AtEnd()) FailAt(el.line, "unterminated attribute value of '" + key + "' in <" + el.name + ">");
      std::string value;
      AppendDecoded(&value, b, i_);
      Advance();
      el.attributes.emplace_back(std::move(key), std::move(value));
    }
    // Content.
    for (;;) {
      if (AtEnd()) FailAt(el.line, "unclosed element <" + el.name + "> (end of file before </" + el.name + ">)");
      if (StartsWith("</")) {
        Advance(2);
        const int close_line = line_;
        const std::string close = Name();
        SkipSpace();
        if (Peek() != '>') Fail("malformed end tag </" + close);
        Advance();
        if (close != el.name) {
          FailAt(close_line, "mismatched end tag </" + close + ">: expected </" + el.name + "> (opened at line " +
                                 std::to_string(el.line) + ")");
        }
        return el;
      }
      if (StartsWith("<!--")) {
        SkipPast("-->", "comment <!--");
      } else if (StartsWith("<![CDATA[")) {
        Advance(9);
        const std::size_t at = s_.find("]]>", i_);
        if (at == std::string::npos) Fail("unclosed <![CDATA[");
        el.text.append(s_, i_, at - i_);
        Advance(at + 3 - i_);
      } else if (StartsWith("<?")) {
        SkipPast("?>", "processing instruction <?");
      } else if (Peek() == '<') {
        el.children.push_back(ParseElement(depth + 1));
      } else {
        const std::size_t b = i_;
        while (!AtEnd() && Peek() != '<') Advance();
        AppendDecoded(&el.text, b, i_);
      }
    }
  }

  const std::string& s_;
  const std::string& file_;
  std::size_t i_ = 0;
  int line_ = 1;
};

}  // namespace

Element Parse(const std::string& text, const std::string& file) { return Parser(text, file).Document(); }

}  // namespace flctune::sim::xml
