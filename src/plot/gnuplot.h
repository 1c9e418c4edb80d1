#pragma once
/// \file
/// PNG figures through gnuplot (Debian's gnuplot-nox): the caller writes the
/// plot commands (data inline as gnuplot datablocks); this sets the terminal,
/// runs gnuplot, and renames the image into place atomically.
#include <cstddef>
#include <string>

namespace stablebc::plot {

/// Throws InputError with gnuplot's first error line if it fails, or a clear
/// message if gnuplot is not installed.
void render_png(const std::string& png_path, const std::string& commands, int width = 1200,
                int height = 420);

/// A gnuplot datablock named `name` ("$name << EOD ... EOD") from rows of text.
std::string datablock(const std::string& name, const std::string& rows);

/// Quotes `text` for a gnuplot string literal.
std::string quoted(const std::string& text);

/// The figures' one palette: the colour of the `index`-th series (a task's
/// algorithms in their order, BC first in grey; a sweep's amounts), repeating
/// after seven.
const char* series_colour(size_t index);

}  // namespace stablebc::plot
