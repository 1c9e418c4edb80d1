#pragma once
/// \file
/// The project's reports as one self-contained HTML page: the markdown they
/// are written in (headings, paragraphs, "- " lists, pipe tables, `code`,
/// **bold**, and images on lines of their own, `![alt](path)`) rendered to
/// HTML with every image embedded as a data URI, so the page is one file.
#include <string>

namespace stablebc::experiments {

/// `markdown` as a page titled `title`; image paths are relative to
/// `base_dir`. InputError naming an image that cannot be read.
std::string html_page(const std::string& title, const std::string& markdown, const std::string& base_dir);

/// Standard base64 (RFC 4648, with padding).
std::string base64(const std::string& bytes);

}  // namespace stablebc::experiments
