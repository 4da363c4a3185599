#include "app/study/study_file_edit.h"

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
  const std::regex id_line("^id\\s*=\\s*[\"']([^\"']*)[\"']");
  size_t start = std::string::npos, end = text.size();
  for (size_t i = 0; i < ls.size() && !id.empty(); ++i) {
    if (!is_case_header(trimmed(text, ls[i]))) continue;
    // The block's id: the first `id = ` line before the next table header.
    bool match = false;
    size_t j = i + 1;
    for (; j < ls.size(); ++j) {
      const std::string s = trimmed(text, ls[j]);
      if (!s.empty() && s[0] == '[') break;
      std::smatch m;
      if (std::regex_search(s, m, id_line)) {
        match = m[1] == id;
        break;
      }
    }
    if (!match) continue;
    start = ls[i].begin;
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
    end = last < ls.size() ? ls[last].begin : text.size();
    break;
  }
  if (start == std::string::npos) {
    if (block.empty()) throw InputError("the study file has no case '" + id + "' to remove");
    std::string out = text;
    if (!out.empty() && out.back() != '\n') out += '\n';
    return out + "\n" + block;
  }
  std::string out = text.substr(0, start) + block;
  if (!block.empty() && end < text.size() && text[end] != '\n') out += "\n";
  return out + text.substr(end);
}

void save_study_text_atomic(const std::string& text, const std::string& path) {
  parse_study(text, path + " (as written)");  // never write a file we could not read back
  write_file_atomic(path, text, "the study file");
}

}  // namespace fdvr::study
