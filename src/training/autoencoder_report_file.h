#pragma once
/// \file
/// The report written beside a trained autoencoder, `autoencoder_report.json`:
/// its epochs and, on its training images and on fresh ones, the
/// reconstruction error and how often the decoded image's brightest pixel is
/// the goal pixel. The visual task writes it when it trains an encoder; the
/// paper report reads it back (reports/encoder_table.h).
#include <cstdint>
#include <string>

namespace stablebc::training {

/// The report's file name, beside the encoder's `autoencoder.pt`.
inline constexpr const char* kAutoencoderReportFile = "autoencoder_report.json";

struct AutoencoderReportFile {
  int64_t epochs = 0;
  int64_t train_images = 0, test_images = 0;
  double train_mse = 0, test_mse = 0;                        ///< mean squared pixel error (0..255 scale)
  double train_goal_pixel_hit = 0, test_goal_pixel_hit = 0;  ///< shares in [0, 1]
};

/// Writes `r` to `path` atomically.
void write_autoencoder_report_file(const std::string& path, const AutoencoderReportFile& r);

/// InputError naming `path` (and the field) for a file that is not a JSON
/// object, lacks a field or holds a value that is not a finite number >= 0
/// (a share above 1 too).
AutoencoderReportFile read_autoencoder_report_file(const std::string& path);

}  // namespace stablebc::training
