#include "stablebc/training/autoencoder_report_file.h"

#include <fmt/format.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::training {
namespace {

double field(const nlohmann::json& j, const char* name, bool share, const std::string& path) {
  if (!j.contains(name) || !j.at(name).is_number())
    throw InputError(fmt::format("{}: field '{}' is missing or not a number", path, name));
  const double v = j.at(name).get<double>();
  if (!std::isfinite(v) || v < 0 || (share && v > 1))
    throw InputError(fmt::format("{}: field '{}' is {}, expected {}", path, name, v,
                                 share ? "a share in [0, 1]" : "a finite number >= 0"));
  return v;
}

}  // namespace

void write_autoencoder_report_file(const std::string& path, const AutoencoderReportFile& r) {
  const nlohmann::json j = {{"train_images", r.train_images},
                            {"epochs", r.epochs},
                            {"train_reconstruction_mse", r.train_mse},
                            {"train_goal_pixel_hit", r.train_goal_pixel_hit},
                            {"test_images", r.test_images},
                            {"test_reconstruction_mse", r.test_mse},
                            {"test_goal_pixel_hit", r.test_goal_pixel_hit}};
  write_text_atomically(path, j.dump(2) + "\n");
}

AutoencoderReportFile read_autoencoder_report_file(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not a JSON autoencoder report ({})", path, e.what()));
  }
  if (!j.is_object()) throw InputError(path + ": not a JSON autoencoder report (expected an object)");
  AutoencoderReportFile r;
  r.train_mse = field(j, "train_reconstruction_mse", false, path);
  r.train_goal_pixel_hit = field(j, "train_goal_pixel_hit", true, path);
  r.test_mse = field(j, "test_reconstruction_mse", false, path);
  r.test_goal_pixel_hit = field(j, "test_goal_pixel_hit", true, path);
  r.epochs = static_cast<int64_t>(field(j, "epochs", false, path));
  r.train_images = static_cast<int64_t>(field(j, "train_images", false, path));
  r.test_images = static_cast<int64_t>(field(j, "test_images", false, path));
  return r;
}

}  // namespace stablebc::training
