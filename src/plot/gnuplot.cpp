#include "stablebc/plot/gnuplot.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/shell_quote.h"

namespace stablebc::plot {

std::string datablock(const std::string& name, const std::string& rows) {
  return "$" + name + " << EOD\n" + rows + (rows.empty() || rows.back() == '\n' ? "" : "\n") + "EOD\n";
}

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void render_png(const std::string& png_path, const std::string& commands, int width, int height) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw InputError(png_path + ": cannot draw the figure: gnuplot is not installed "
                                "(scripts/setup.sh installs gnuplot-nox)");
  write_atomically(png_path, [&](const std::string& tmp_png) {
    const std::string script_path = tmp_png + ".gp";
    const std::string log_path = tmp_png + ".log";
    {
      std::ofstream script(script_path);
      script << "set terminal pngcairo size " << width << "," << height
             << " noenhanced font 'DejaVu Sans,10'\n"
             << "set output " << quoted(tmp_png) << "\n"
             << commands << "\nunset output\n";
    }
    const std::string cmd =
        "gnuplot " + shell_quote(script_path) + " >" + shell_quote(log_path) + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::string first_error;
    {
      std::ifstream log(log_path);
      std::string line;
      while (std::getline(log, line))
        if (!line.empty() && first_error.empty() && line.find_first_not_of(" ^") != std::string::npos)
          first_error = line;
    }
    std::error_code ec;
    std::filesystem::remove(script_path, ec);
    std::filesystem::remove(log_path, ec);
    if (rc != 0 || !std::filesystem::exists(tmp_png))
      throw InputError(png_path + ": gnuplot failed: " +
                       (first_error.empty() ? "exit status " + std::to_string(rc) : first_error));
  });
}

const char* series_colour(size_t index) {
  static const char* const kPalette[] = {"#7f7f7f", "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#d62728"};
  return kPalette[index % 7];
}

}  // namespace stablebc::plot
