#include "stablebc/reports/html_page.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <sstream>
#include <vector>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::experiments {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// Inline markup: `code` and **bold**, the rest escaped.
std::string inline_html(const std::string& s) {
  std::string out;
  bool code = false, bold = false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && s.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else {
      out += escape(std::string(1, s[i]));
    }
  }
  if (code) out += "</code>";
  if (bold) out += "</strong>";
  return out;
}

std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|') {
      const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

// The cells of a "verdict" column are coloured by what they say.
std::string cell_class(const std::string& text) {
  if (text.rfind("holds in part", 0) == 0) return " class=\"partly\"";
  if (text.rfind("holds", 0) == 0) return " class=\"holds\"";
  if (text.rfind("does not hold", 0) == 0) return " class=\"fails\"";
  if (text.rfind("not run", 0) == 0) return " class=\"notrun\"";
  if (text.rfind("not shown", 0) == 0) return " class=\"notshown\"";
  return "";
}

std::string anchor(const std::string& text) {
  std::string a;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) a += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (!a.empty() && a.back() != '-') a += '-';
  }
  while (!a.empty() && a.back() == '-') a.pop_back();
  return a;
}

constexpr char kStyle[] = R"(body{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.8em 0;font-size:0.9em}
th,td{border:1px solid #bbb;padding:0.3em 0.6em;text-align:left;vertical-align:top}
th{background:#eee}
tr:nth-child(even) td{background:#fafafa}
td.holds{background:#d9f2d9 !important}
td.partly{background:#fff1c9 !important}
td.fails{background:#f8d4d4 !important}
td.notrun{background:#e8e8e8 !important;color:#666}
td.notshown{background:#ece6f5 !important}
code{background:#f2f2f2;padding:0 0.2em}
img{max-width:100%;border:1px solid #ddd}
h1{border-bottom:2px solid #444}
h2{border-bottom:1px solid #aaa;margin-top:2em})";

}  // namespace

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], table[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += {table[v >> 18], table[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], '='};
  }
  return out;
}

std::string html_page(const std::string& title, const std::string& markdown, const std::string& base_dir) {
  std::string body, paragraph;
  std::vector<std::string> table;
  std::map<std::string, int> ids;  // a repeated heading gets "-2", "-3", ...
  bool list = false;
  auto flush = [&] {
    if (!paragraph.empty()) body += "<p>" + inline_html(paragraph) + "</p>\n", paragraph.clear();
    if (list) body += "</ul>\n", list = false;
    if (!table.empty()) {
      body += "<table>\n";
      const auto header = table_cells(table[0]);
      for (size_t r = 0; r < table.size(); ++r) {
        if (r == 1 && table[r].find("---") != std::string::npos) continue;  // the separator row
        const char* tag = r == 0 ? "th" : "td";
        body += "<tr>";
        const auto cells = table_cells(table[r]);
        for (size_t k = 0; k < cells.size(); ++k) {
          const bool verdict = r > 0 && k < header.size() && header[k] == "verdict";
          body += fmt::format("<{}{}>{}</{}>", tag, verdict ? cell_class(cells[k]) : "", inline_html(cells[k]), tag);
        }
        body += "</tr>\n";
      }
      body += "</table>\n";
      table.clear();
    }
  };
  std::istringstream in(markdown);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) {
      flush();
    } else if (line[0] == '#' && line.find_first_not_of("# ") != std::string::npos) {
      flush();
      const auto level = std::min<size_t>(line.find_first_not_of('#'), 6);
      const auto text = line.substr(line.find_first_not_of("# "));
      auto id = anchor(text);
      if (const int seen = ++ids[id]; seen > 1) id += "-" + std::to_string(seen);
      body += fmt::format("<h{} id=\"{}\">{}</h{}>\n", level, id, inline_html(text), level);
    } else if (line[0] == '|') {
      if (table.empty()) flush();
      table.push_back(line);
    } else if (line.rfind("- ", 0) == 0) {
      if (!list) flush(), body += "<ul>\n", list = true;
      body += "<li>" + inline_html(line.substr(2)) + "</li>\n";
    } else if (line.rfind("![", 0) == 0 && line.back() == ')' && line.find("](") != std::string::npos) {
      flush();
      const auto mid = line.find("](");
      const auto alt = line.substr(2, mid - 2), path = line.substr(mid + 2, line.size() - mid - 3);
      body += fmt::format("<p><img alt=\"{}\" src=\"data:image/png;base64,{}\"></p>\n", escape(alt),
                          base64(read_text_file(base_dir + "/" + path)));
    } else {
      if (list || !table.empty()) flush();
      paragraph += (paragraph.empty() ? "" : " ") + line;
    }
  }
  flush();
  return fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n"
                     "<style>\n{}\n</style>\n</head>\n<body>\n{}</body>\n</html>\n",
                     escape(title), kStyle, body);
}

}  // namespace stablebc::experiments
