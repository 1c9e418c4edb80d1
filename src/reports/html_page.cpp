#include "stablebc/reports/html_page.h"

#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>
#include <fmt/format.h>

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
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

// The cells of a "verdict" column are coloured by what they say.
std::string cell_class(const std::string& text) {
  if (text.rfind("holds in part", 0) == 0) return " class=\"partly\"";
  if (text.rfind("holds", 0) == 0) return " class=\"holds\"";
  if (text.rfind("does not hold", 0) == 0) return " class=\"fails\"";
  if (text.rfind("not run", 0) == 0) return " class=\"notrun\"";
  if (text.rfind("not shown", 0) == 0) return " class=\"notshown\"";
  return "";
}

// A heading's id: its text in lower case, each run of other characters one '-'.
std::string anchor(const std::string& text) {
  std::string a;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) a += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (!a.empty() && a.back() != '-') a += '-';
  }
  while (!a.empty() && a.back() == '-') a.pop_back();
  return a;
}

bool is(cmark_node* node, const char* type) { return std::strcmp(cmark_node_get_type_string(node), type) == 0; }

// The text of a node's inline content (text and code spans), without markup.
std::string plain_text(cmark_node* node) {
  if (const auto t = cmark_node_get_type(node); t == CMARK_NODE_TEXT || t == CMARK_NODE_CODE) {
    const char* literal = cmark_node_get_literal(node);
    return literal ? literal : "";
  }
  std::string text;
  for (cmark_node* c = cmark_node_first_child(node); c; c = cmark_node_next(c)) text += plain_text(c);
  return text;
}

// Base64 data URI for an image file; PNG, JPEG and GIF, the types CommonMark's
// safe mode lets through.
std::string data_uri(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string type = ext == "jpg" ? "jpeg" : ext;
  if (type != "png" && type != "jpeg" && type != "gif")
    throw InputError(fmt::format("{}: a report image must be a .png, .jpg or .gif file", path));
  return "data:image/" + type + ";base64," + base64(read_text_file(path));
}

// What the renderer cannot say itself: the id of each heading and the class of
// each body cell, in document order.
struct Attributes {
  std::vector<std::string> heading_ids;
  std::vector<std::string> cell_classes;
};

// Walks the document once: embeds images and collects heading ids and cell classes.
Attributes prepare(cmark_node* document, const std::string& base_dir) {
  Attributes out;
  std::map<std::string, int> seen;  // a repeated heading gets "-2", "-3", ...
  std::vector<std::string> header;  // the current table's header texts
  std::unique_ptr<cmark_iter, void (*)(cmark_iter*)> it(cmark_iter_new(document), cmark_iter_free);
  for (auto ev = cmark_iter_next(it.get()); ev != CMARK_EVENT_DONE; ev = cmark_iter_next(it.get())) {
    if (ev != CMARK_EVENT_ENTER) continue;
    cmark_node* node = cmark_iter_get_node(it.get());
    if (cmark_node_get_type(node) == CMARK_NODE_HEADING) {
      auto id = anchor(plain_text(node));
      if (const int n = ++seen[id]; n > 1) id += "-" + std::to_string(n);
      out.heading_ids.push_back(id);
    } else if (cmark_node_get_type(node) == CMARK_NODE_IMAGE) {
      const char* url = cmark_node_get_url(node);
      cmark_node_set_url(node, data_uri(base_dir + "/" + (url ? url : "")).c_str());
    } else if (is(node, "table")) {
      header.clear();
    } else if (is(node, "table_header") || is(node, "table_row")) {  // cmark-gfm names a header row apart
      const bool head = is(node, "table_header");
      size_t k = 0;
      for (cmark_node* cell = cmark_node_first_child(node); cell; cell = cmark_node_next(cell), ++k) {
        const auto text = plain_text(cell);
        if (head) header.push_back(text);
        else out.cell_classes.push_back(k < header.size() && header[k] == "verdict" ? cell_class(text) : "");
      }
    }
  }
  return out;
}

// Puts the attributes into the rendered page: the k-th "<hN>" and the k-th
// "<td" are the k-th heading and body cell (safe mode writes no raw HTML).
std::string decorate(const std::string& html, const Attributes& a) {
  std::string out;
  size_t heading = 0, cell = 0;
  for (size_t i = 0; i < html.size(); ++i) {
    if (html[i] == '<' && i + 3 < html.size() && html[i + 1] == 'h' && html[i + 2] >= '1' && html[i + 2] <= '6' &&
        html[i + 3] == '>' && heading < a.heading_ids.size()) {
      out += fmt::format("<h{} id=\"{}\">", html[i + 2], a.heading_ids[heading++]);
      i += 3;
    } else if (html.compare(i, 3, "<td") == 0 && i + 3 < html.size() && (html[i + 3] == '>' || html[i + 3] == ' ') &&
               cell < a.cell_classes.size()) {
      out += "<td" + a.cell_classes[cell++];
      i += 2;
    } else {
      out += html[i];
    }
  }
  return out;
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
  cmark_gfm_core_extensions_ensure_registered();
  std::unique_ptr<cmark_parser, void (*)(cmark_parser*)> parser(cmark_parser_new(CMARK_OPT_DEFAULT), cmark_parser_free);
  cmark_parser_attach_syntax_extension(parser.get(), cmark_find_syntax_extension("table"));
  cmark_parser_feed(parser.get(), markdown.data(), markdown.size());
  std::unique_ptr<cmark_node, void (*)(cmark_node*)> document(cmark_parser_finish(parser.get()), cmark_node_free);
  const auto attributes = prepare(document.get(), base_dir);
  std::unique_ptr<char, void (*)(void*)> body(
      cmark_render_html(document.get(), CMARK_OPT_DEFAULT, cmark_parser_get_syntax_extensions(parser.get())), std::free);
  return fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n"
                     "<style>\n{}\n</style>\n</head>\n<body>\n{}</body>\n</html>\n",
                     escape(title), kStyle, decorate(body.get(), attributes));
}

}  // namespace stablebc::experiments
