#pragma once
// Small helpers shared by the subcommands.
#include <cstdint>
#include <string>
#include <vector>

namespace stablebc::cli {

// "64,64" -> {64, 64}; throws InputError naming `flag` on anything else.
std::vector<int64_t> parse_int_list(const std::string& text, const std::string& flag);

// Exit codes: 0 success, 1 a run failed (bad data, diverged), 2 bad arguments.
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

}  // namespace stablebc::cli
