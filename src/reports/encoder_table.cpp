#include "stablebc/reports/encoder_table.h"
#include "stablebc/reports/markdown.h"

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "stablebc/stats/summary.h"
#include "stablebc/training/autoencoder_report_file.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

std::vector<EncoderCell> encoder_cells(const std::string& folder, const std::vector<RunRecord>& records) {
  // amount -> the encoders its records name (each once)
  std::map<int64_t, std::set<std::string>> encoders;
  for (const auto& r : records) {
    const auto config = nlohmann::json::parse(r.config_json);
    if (!config.contains("encoder") || !config.at("encoder").is_string()) continue;
    const std::string encoder = config.at("encoder").get<std::string>();
    if (!encoder.empty()) encoders[r.key.amount].insert(encoder);
  }
  std::vector<EncoderCell> cells;
  for (const auto& [demos, paths] : encoders) {
    EncoderCell c;
    c.demos = demos;
    std::vector<double> train_mse, train_hit, test_mse, test_hit;
    for (const auto& encoder : paths) {
      // A record keeps paths inside its results folder relative to it.
      const fs::path model = fs::path(encoder).is_absolute() ? fs::path(encoder) : fs::path(folder) / encoder;
      const std::string report = (model.parent_path() / training::kAutoencoderReportFile).string();
      if (!fs::exists(report)) {
        ++c.missing;
        continue;
      }
      const auto e = training::read_autoencoder_report_file(report);
      train_mse.push_back(e.train_mse), train_hit.push_back(100 * e.train_goal_pixel_hit);
      test_mse.push_back(e.test_mse), test_hit.push_back(100 * e.test_goal_pixel_hit);
    }
    c.encoders = train_mse.size();
    if (c.encoders > 0) {
      c.train_mse = stats::mean(train_mse), c.train_mse_sem = stats::sem(train_mse);
      c.train_hit = stats::mean(train_hit), c.train_hit_sem = stats::sem(train_hit);
      c.test_mse = stats::mean(test_mse), c.test_mse_sem = stats::sem(test_mse);
      c.test_hit = stats::mean(test_hit), c.test_hit_sem = stats::sem(test_hit);
    }
    cells.push_back(c);
  }
  return cells;
}

std::string encoder_markdown(const std::string& task, const std::string& unit, const std::vector<EncoderCell>& cells) {
  if (cells.empty()) return "";
  std::string md = fmt::format(
      "\n### {}: the encoders, on their training images and on fresh ones\n\n"
      "From the `autoencoder_report.json` beside each encoder the records name (one per amount and "
      "repetition, shared by the algorithms), mean +- SEM over encoders: the mean squared pixel error of the "
      "reconstruction, and how often the decoded image's brightest pixel is the goal pixel.\n\n",
      task);
  MarkdownTable table({unit, "encoders", "training images: error", "goal pixel", "fresh images: error", "goal pixel"});
  size_t missing = 0;
  for (const auto& c : cells) {
    missing += c.missing;
    if (c.encoders == 0) {
      table.row({std::to_string(c.demos), "0", "", "", "", ""});
      continue;
    }
    table.row({std::to_string(c.demos), std::to_string(c.encoders), mean_sem_significant(c.train_mse, c.train_mse_sem),
               mean_sem(c.train_hit, c.train_hit_sem, 1) + " %", mean_sem_significant(c.test_mse, c.test_mse_sem),
               mean_sem(c.test_hit, c.test_hit_sem, 1) + " %"});
  }
  md += table.str();
  if (missing > 0)
    md += fmt::format("\nEncoders named by records whose report is not there: {} (left out above).\n", missing);
  return md;
}

}  // namespace stablebc::experiments
