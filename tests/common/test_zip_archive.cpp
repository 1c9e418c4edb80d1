// Files the project writes and later trusts are verified on load: a flipped
// bit in a policy, checkpoint or autoencoder is refused, never used.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "stablebc/common/checksum.h"
#include "stablebc/common/error.h"
#include "stablebc/common/zip_archive.h"
#include "stablebc/models/autoencoder.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/training/checkpoint.h"
#include "stablebc/common/atomic_file.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;

std::string read_all(const std::string& path) { return read_text_file(path); }

void write_all(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Inverts `count` bytes in the middle of the largest stored entry (a weight).
void corrupt_largest_entry(const std::string& path, size_t count) {
  std::string b = read_all(path);
  // The largest run between two local headers holds the biggest tensor.
  size_t best = 0, best_len = 0, prev = 0;
  for (size_t at = b.find("PK\x03\x04", 1); at != std::string::npos; at = b.find("PK\x03\x04", at + 1)) {
    if (at - prev > best_len) best = prev, best_len = at - prev;
    prev = at;
  }
  ASSERT_GT(best_len, 2 * count + 200);
  for (size_t i = 0; i < count; ++i) b[best + best_len / 2 + i] = static_cast<char>(~b[best + best_len / 2 + i]);
  write_all(path, b);
}

models::Policy policy() {
  models::Policy p(models::PolicyOptions(2, 2, 2).hidden({64, 64}));
  p->reset_parameters(models::make_generator(3));
  return p;
}

TEST(Checksum, ContentHashOfKnownStrings) {
  EXPECT_EQ(content_hash(""), "cbf29ce484222325");  // the FNV-1a 64 offset basis
  EXPECT_EQ(content_hash("a"), "af63dc4c8601ec8c");  // the published FNV-1a 64 test vector
  EXPECT_NE(content_hash("a"), content_hash("b"));
}

TEST(ZipArchive, ExportedPolicyPassesAndACorruptedWeightIsRefused) {
  TempDir dir;
  auto p = policy();
  models::export_policy(p, {"bc", "single_integrator", "test"}, dir.file("p.pt"));
  EXPECT_NO_THROW(verify_zip_archive(dir.file("p.pt")));
  corrupt_largest_entry(dir.file("p.pt"), 64);
  EXPECT_THROW_WITH(models::ExportedPolicy(dir.file("p.pt")), InputError, "p.pt",
                    "fails its CRC-32 check");
}

TEST(ZipArchive, TruncatedAndForeignFilesAreRefused) {
  TempDir dir;
  auto p = policy();
  models::export_policy(p, {"bc", "single_integrator", "test"}, dir.file("p.pt"));
  const std::string bytes = read_all(dir.file("p.pt"));
  write_all(dir.file("half.pt"), bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW_WITH(models::ExportedPolicy(dir.file("half.pt")), InputError, "half.pt",
                    "corrupted or truncated");
  stablebc::testing::write_file(dir.file("text.pt"), "episode,t,x0\n");
  EXPECT_THROW_WITH(models::ExportedPolicy(dir.file("text.pt")), InputError, "text.pt",
                    "not a zip archive");
  EXPECT_THROW_WITH(models::ExportedPolicy(dir.path()), InputError, "is a directory");
}

TEST(ZipArchive, CorruptedCheckpointIsRefusedBeforeResuming) {
  TempDir dir;
  auto p = policy();
  torch::optim::Adam adam(p->parameters(), torch::optim::AdamOptions(1e-3));
  training::save_checkpoint(dir.file("c.pt"), "print", p, adam, {3, {}});
  auto q = policy();
  torch::optim::Adam adam2(q->parameters(), torch::optim::AdamOptions(1e-3));
  EXPECT_EQ(training::load_checkpoint(dir.file("c.pt"), "print", q, adam2).epoch, 3);
  corrupt_largest_entry(dir.file("c.pt"), 64);
  EXPECT_THROW_WITH(training::load_checkpoint(dir.file("c.pt"), "print", q, adam2), InputError,
                    "c.pt", "fails its CRC-32 check");
}

TEST(ZipArchive, CorruptedAutoencoderIsRefused) {
  TempDir dir;
  models::Autoencoder ae(models::AutoencoderOptions(441).latent(4).hidden({64}));
  models::save_autoencoder(ae, dir.file("ae.pt"));
  EXPECT_NO_THROW(models::load_autoencoder(dir.file("ae.pt")));
  corrupt_largest_entry(dir.file("ae.pt"), 64);
  EXPECT_THROW_WITH(models::load_autoencoder(dir.file("ae.pt")), InputError, "ae.pt", "CRC-32");
}

TEST(FiniteWeights, NonFinitePolicyIsNeitherExportedNorLoaded) {
  TempDir dir;
  auto p = policy();
  {
    torch::NoGradGuard no_grad;
    p->layers()[1]->weight[0][0] = std::numeric_limits<float>::quiet_NaN();
  }
  EXPECT_THROW_WITH(models::export_policy(p, {"bc", "single_integrator", "test"}, dir.file("p.pt")),
                    InputError, "p.pt", "NaN or infinite", "diverged");
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.pt")));
}

TEST(FiniteWeights, StatesBeyondFloatRangeAreNamedNotPredicted) {
  TempDir dir;
  auto p = policy();
  models::export_policy(p, {"bc", "single_integrator", "test"}, dir.file("p.pt"));
  models::ExportedPolicy loaded(dir.file("p.pt"));
  auto s = torch::zeros({3, 4}, torch::kFloat64);
  s[1][0] = 1e39;
  EXPECT_THROW_WITH(loaded.forward(s), InputError, "row 2 column 1", "float32");
}

// A one-entry stored archive, built by hand, whose fields each test breaks.
std::string tiny_archive(const std::string& name, const std::string& data, uint32_t crc) {
  auto u16 = [](uint32_t v) { return std::string{static_cast<char>(v & 0xff), static_cast<char>(v >> 8 & 0xff)}; };
  auto u32 = [&](uint32_t v) { return u16(v & 0xffff) + u16(v >> 16); };
  const uint32_t n = static_cast<uint32_t>(name.size()), size = static_cast<uint32_t>(data.size());
  std::string local = "PK\x03\x04" + u16(20) + u16(0) + u16(0) + u16(0) + u16(0) + u32(crc) + u32(size) +
                      u32(size) + u16(n) + u16(0) + name + data;
  std::string central = "PK\x01\x02" + u16(20) + u16(20) + u16(0) + u16(0) + u16(0) + u16(0) + u32(crc) +
                        u32(size) + u32(size) + u16(n) + u16(0) + u16(0) + u16(0) + u16(0) + u32(0) +
                        u32(0) + name;
  std::string end = "PK\x05\x06" + u16(0) + u16(0) + u16(1) + u16(1) + u32(static_cast<uint32_t>(central.size())) +
                    u32(static_cast<uint32_t>(local.size())) + u16(0);
  return local + central + end;
}

TEST(ZipArchive, CraftedHeadersAreRefusedWithoutReadingOutOfBounds) {
  const uint32_t crc = 0x3610a686;  // CRC-32 of "hello"
  EXPECT_NO_THROW(verify_zip_bytes(tiny_archive("a", "hello", crc), "ok.zip"));
  EXPECT_THROW_WITH(verify_zip_bytes(tiny_archive("a", "hello", crc ^ 1), "crc.zip"), InputError,
                    "crc.zip", "entry 'a' fails its CRC-32 check");
  std::string b = tiny_archive("a", "hello", crc);
  std::string huge_size = b;
  huge_size[22] = huge_size[23] = huge_size[24] = huge_size[25] = '\xff';  // local uncompressed size
  const size_t central = b.find("PK\x01\x02");
  for (int k = 20; k < 28; ++k) huge_size[central + k] = '\xff';  // central sizes: 4 GiB
  EXPECT_THROW_WITH(verify_zip_bytes(huge_size, "huge.zip"), InputError, "huge.zip");
  std::string bad_offset = b;
  for (int k = 42; k < 46; ++k) bad_offset[central + k] = '\x7f';  // local header far past the end
  EXPECT_THROW_WITH(verify_zip_bytes(bad_offset, "off.zip"), InputError, "off.zip", "no local header");
  std::string long_name = b;
  long_name[central + 28] = '\xff';  // a name running past the directory
  EXPECT_THROW_WITH(verify_zip_bytes(long_name, "name.zip"), InputError, "name.zip", "out of bounds");
  std::string deflated = b;
  deflated[central + 10] = 8;  // claims deflate, holds "hello"
  EXPECT_THROW_WITH(verify_zip_bytes(deflated, "def.zip"), InputError, "def.zip", "does not decompress");
  EXPECT_THROW_WITH(verify_zip_bytes(b.substr(0, b.size() - 4), "cut.zip"), InputError, "cut.zip");
}

TEST(ZipArchive, ACheckpointGivenAsAPolicyIsNamed) {
  TempDir dir;
  auto p = policy();
  torch::optim::Adam adam(p->parameters(), torch::optim::AdamOptions(1e-3));
  training::save_checkpoint(dir.file("checkpoint.pt"), "print", p, adam, {1, {}});
  EXPECT_THROW_WITH(models::ExportedPolicy(dir.file("checkpoint.pt")), InputError, "checkpoint.pt",
                    "lacks the policy attributes");
}

}  // namespace
}  // namespace stablebc
