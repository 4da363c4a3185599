#include "app/study/study_file_edit.h"

#include <toml++/toml.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <regex>
#include <vector>

#include "platform/error.h"
#include "platform/os/atomic_file.h"

namespace fdvr::study {

namespace {

struct Line {
  size_t begin, end;  // [begin, end) including the newline
};

std::vector<Line> lines_of(const std::string& t) {
  std::vector<Line> out;
  size_t p = 0;
  while (p < t.size()) {
    size_t nl = t.find('\n', p);
    size_t e = nl == std::string::npos ? t.size() : nl + 1;
    out.push_back({p, e});
    p = e;
  }
  return out;
}

std::string trimmed(const std::string& t, const Line& l) {
  size_t a = l.begin, b = l.end;
  while (a < b && (t[a] == ' ' || t[a] == '\t')) ++a;
  while (b > a && (t[b - 1] == '\n' || t[b - 1] == '\r' || t[b - 1] == ' ' || t[b - 1] == '\t')) --b;
  return t.substr(a, b - a);
}

bool is_case_header(const std::string& s) { return s.rfind("[[case]]", 0) == 0; }

// Case `id`'s block as line indices [first, last), and the line of its `id = `.
struct Block {
  size_t first, last, id_line;
};

std::optional<Block> case_lines(const std::string& text, const std::vector<Line>& ls, const std::string& id) {
  const std::regex id_line("^id\\s*=\\s*[\"']([^\"']*)[\"']");
  for (size_t i = 0; i < ls.size() && !id.empty(); ++i) {
    if (!is_case_header(trimmed(text, ls[i]))) continue;
    // The block's id: the first `id = ` line before the next table header.
    bool match = false;
    size_t at = 0;
    for (size_t j = i + 1; j < ls.size(); ++j) {
      const std::string s = trimmed(text, ls[j]);
      if (!s.empty() && s[0] == '[') break;
      std::smatch m;
      if (std::regex_search(s, m, id_line)) {
        match = m[1] == id;
        at = j;
        break;
      }
    }
    if (!match) continue;
    size_t next = ls.size();
    for (size_t k = i + 1; k < ls.size(); ++k)
      if (is_case_header(trimmed(text, ls[k]))) {
        next = k;
        break;
      }
    // Comments and blank lines right before the next header belong to the next case.
    size_t last = next;
    while (next < ls.size() && last > i + 1) {
      const std::string s = trimmed(text, ls[last - 1]);
      if (!s.empty() && s[0] != '#') break;
      --last;
    }
    return Block{i, last, at};
  }
  return std::nullopt;
}

bool valid_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const size_t n = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : 4;
    if (n == 4 || i + n >= s.size()) return false;
    std::uint32_t cp = n == 0 ? c : n == 1 ? (c & 0x1Fu) : n == 2 ? (c & 0x0Fu) : (c & 0x07u);
    for (size_t k = 1; k <= n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    // Overlong forms, surrogates and values beyond Unicode are not UTF-8 (and not TOML).
    const std::uint32_t min[] = {0, 0x80, 0x800, 0x10000};
    if (cp < min[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

// One past the closing quote of the TOML string that starts at `p`, or npos when no string starts there.
size_t string_end(const std::string& t, size_t p) {
  auto at = [&](size_t i, const char* q) { return t.compare(i, std::strlen(q), q) == 0; };
  const char* triple = at(p, "\"\"\"") ? "\"\"\"" : at(p, "'''") ? "'''" : nullptr;
  if (triple) {
    for (size_t i = p + 3; i < t.size(); ++i) {
      if (triple[0] == '"' && t[i] == '\\') {
        ++i;
        continue;
      }
      if (at(i, triple)) {
        size_t e = i + 3;
        while (e < t.size() && e < i + 5 && t[e] == triple[0]) ++e;  // quotes of the content right before it
        return e;
      }
    }
    return std::string::npos;
  }
  if (p < t.size() && (t[p] == '"' || t[p] == '\'')) {
    for (size_t i = p + 1; i < t.size() && t[i] != '\n'; ++i) {
      if (t[p] == '"' && t[i] == '\\') {
        ++i;
        continue;
      }
      if (t[i] == t[p]) return i + 1;
    }
  }
  return std::string::npos;
}

}  // namespace

std::string case_block(const Case& c) {
  Study one;
  one.name = "x";
  one.cases.push_back(c);
  const std::string all = to_toml(one);
  const size_t p = all.find("[[case]]");
  if (p == std::string::npos) throw InputError("case '" + c.id + "': could not be written");
  std::string b = all.substr(p);
  while (!b.empty() && b.back() == '\n') b.pop_back();
  return b + "\n";
}

std::string splice_case(const std::string& text, const std::string& id, const std::string& block) {
  const std::vector<Line> ls = lines_of(text);
  const std::optional<Block> b = case_lines(text, ls, id);
  if (!b) {
    if (block.empty()) throw InputError("the study file has no case '" + id + "' to remove");
    std::string out = text;
    if (!out.empty() && out.back() != '\n') out += '\n';
    return out + "\n" + block;
  }
  const size_t start = ls[b->first].begin, end = b->last < ls.size() ? ls[b->last].begin : text.size();
  std::string out = text.substr(0, start) + block;
  if (!block.empty() && end < text.size() && text[end] != '\n') out += "\n";
  return out + text.substr(end);
}

std::string toml_basic_string(const std::string& value) {
  if (!valid_utf8(value)) throw InputError("the text is not valid UTF-8");
  std::string out = "\"";
  for (const char ch : value) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(c));
          out += buf;
        } else {
          out += ch;  // UTF-8 as it is: TOML files are UTF-8
        }
    }
  }
  return out + "\"";
}

std::string set_case_string(const std::string& text, const std::string& id, const std::string& key,
                            const std::string& value) {
  const std::string literal = toml_basic_string(value);
  const std::vector<Line> ls = lines_of(text);
  const std::optional<Block> b = case_lines(text, ls, id);
  if (!b) throw InputError("the study file has no case '" + id + "'");
  std::string out;
  bool found = false;
  for (size_t i = b->first + 1; i < b->last && !found; ++i) {
    const std::string s = trimmed(text, ls[i]);
    if (!s.empty() && s[0] == '[') break;  // a sub-table: the case's own keys are all above it
    const size_t end = ls[i].end;
    size_t p = ls[i].begin;
    while (p < end && (text[p] == ' ' || text[p] == '\t')) ++p;
    const bool quoted = p < end && text[p] == '"';  // "primary" = ...
    if (text.compare(p + (quoted ? 1 : 0), key.size(), key) != 0) continue;
    p += key.size() + (quoted ? 1 : 0);
    if (quoted && (p >= end || text[p++] != '"')) continue;
    while (p < end && (text[p] == ' ' || text[p] == '\t')) ++p;
    if (p >= end || text[p] != '=') continue;  // another key that starts with this one
    ++p;
    while (p < end && (text[p] == ' ' || text[p] == '\t')) ++p;
    const size_t e = string_end(text, p);
    if (e == std::string::npos)
      throw InputError("case '" + id + "' key '" + key + "': the file's value is not a string");
    out = text.substr(0, p) + literal + text.substr(e);
    found = true;
  }
  if (!found) {  // no such key yet: its own line after the id
    const Line& l = ls[b->id_line];
    const bool nl = text[l.end - 1] == '\n';
    out = text.substr(0, l.end) + (nl ? "" : "\n") + key + " = " + literal + "\n" + text.substr(l.end);
  }
  // What is written must read back as what was meant.
  toml::table doc;
  try {
    doc = toml::parse(out);
  } catch (const toml::parse_error& e) {
    throw InputError("case '" + id + "' key '" + key + "': the edited file does not parse: " +
                     std::string(e.description()));
  }
  bool same = false;
  if (const toml::array* cases = doc["case"].as_array())
    for (const toml::node& n : *cases)
      if (const toml::table* t = n.as_table(); t && (*t)["id"].value<std::string>() == id)
        same = (*t)[key].value<std::string>() == value;
  if (!same) throw InputError("case '" + id + "' key '" + key + "': the edited file does not read back as written");
  return out;
}

void save_study_text_atomic(const std::string& text, const std::string& path) {
  parse_study(text, path + " (as written)");  // never write a file we could not read back
  write_file_atomic(path, text, "the study file");
}

}  // namespace fdvr::study
