#pragma once
/// \file
/// The project's reports as one self-contained HTML page: their markdown
/// rendered by cmark-gfm (CommonMark with GitHub's tables, safe mode: raw HTML
/// and unsafe links are dropped), every image embedded as a data URI so the
/// page is one file, headings given ids and the cells of a "verdict" column a
/// class by what they say.
#include <string>

namespace stablebc::experiments {

/// `markdown` as a page titled `title`; image paths are relative to
/// `base_dir`. InputError naming an image that cannot be read or is not a
/// PNG, JPEG or GIF file.
std::string html_page(const std::string& title, const std::string& markdown, const std::string& base_dir);

/// Standard base64 (RFC 4648, with padding).
std::string base64(const std::string& bytes);

}  // namespace stablebc::experiments
