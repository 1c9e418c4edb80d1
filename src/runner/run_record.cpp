#include "stablebc/runner/run_record.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <tuple>
#include <nlohmann/json.hpp>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/checksum.h"
#include "stablebc/common/error.h"

namespace stablebc::experiments {

using nlohmann::json;

std::string RunKey::name() const { return fmt::format("demos{}_rep{}", amount, rep); }
std::string RunKey::id() const { return algorithm + "/" + name(); }

void save_record(const RunRecord& r, const std::string& path) {
  json tests = json::object();
  for (const auto& [test, m] : r.tests) {
    json t = {{"mean", m.mean}, {"sem", m.sem}, {"n", m.n}, {"scores", m.scores}};
    // as [name, value] pairs: the evaluation's order, not the keys' sorted
    // one; a figure with no value (NaN: e.g. no rollout reached the goal) as null
    if (!m.details.empty()) {
      json details = json::array();
      for (const auto& [name, value] : m.details)
        details.push_back({name, std::isfinite(value) ? json(value) : json(nullptr)});
      t["details"] = details;
    }
    tests[std::to_string(test)] = t;
  }
  json j = {{"task", r.task},
            {"algorithm", r.key.algorithm},
            {"demos", r.key.amount},
            {"rep", r.key.rep},
            {"seeds", {{"data", r.data_seed}, {"train", r.train_seed}, {"eval", r.eval_seed}}},
            {"config", json::parse(r.config_json)},
            {"timing_seconds",
             {{"collect", r.collect_seconds}, {"train", r.train_seconds}, {"eval", r.eval_seconds}}},
            {"train_rows", r.train_rows},
            {"final_loss", r.final_loss},
            {"tests", tests},
            {"command", r.command},
            {"code", r.code},
            {"blas", r.blas}};
  // The record's own hash over its compact form (keys sorted, numbers in
  // shortest round-trip form) detects a damaged or edited record on load.
  j["content_hash"] = content_hash(j.dump());
  write_text_atomically(path, j.dump(2) + "\n");
}

RunRecord load_record(const std::string& path, const std::string& task, const RunKey& expected) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open run record (" + std::strerror(errno) + ")");
  RunRecord r;
  try {
    json j = json::parse(in);
    if (!j.is_object() || !j.contains("content_hash") || !j["content_hash"].is_string())
      throw InputError(path + ": run record has no content hash (written by an older stablebc or "
                              "by hand); delete it to run this configuration again");
    const std::string stored = j["content_hash"].get<std::string>();
    j.erase("content_hash");
    if (content_hash(j.dump()) != stored)
      throw InputError(path + ": run record fails its content hash (damaged or edited); delete it "
                              "to run this configuration again");
    r.task = j.at("task").get<std::string>();
    r.key.algorithm = j.at("algorithm").get<std::string>();
    r.key.amount = j.at("demos").get<int64_t>();
    r.key.rep = j.at("rep").get<int64_t>();
    r.data_seed = j.at("seeds").at("data").get<uint64_t>();
    r.train_seed = j.at("seeds").at("train").get<uint64_t>();
    r.eval_seed = j.at("seeds").at("eval").get<uint64_t>();
    r.config_json = j.at("config").dump();
    r.collect_seconds = j.at("timing_seconds").at("collect").get<double>();
    r.train_seconds = j.at("timing_seconds").at("train").get<double>();
    r.eval_seconds = j.at("timing_seconds").at("eval").get<double>();
    r.train_rows = j.at("train_rows").get<int64_t>();
    r.final_loss = j.at("final_loss").get<double>();
    r.command = j.value("command", "");  // records of 0.3 have neither
    r.code = j.value("code", "");
    r.blas = j.value("blas", "");  // records before 0.5 do not name it
    for (const auto& [test, m] : j.at("tests").items()) {
      TestMetrics t;
      t.mean = m.at("mean").get<double>();
      t.sem = m.at("sem").get<double>();
      t.n = m.at("n").get<int64_t>();
      t.scores = m.at("scores").get<std::vector<double>>();
      if (m.contains("details"))
        for (const auto& d : m.at("details")) {
          if (!d.is_array() || d.size() != 2 || !d[0].is_string() || !(d[1].is_number() || d[1].is_null()))
            throw InputError(fmt::format("{}: corrupt run record (test {} has a detail that is not [name, number "
                                         "or null]); delete it to run this configuration again",
                                         path, test));
          t.details.emplace_back(d[0].get<std::string>(), d[1].is_null() ? std::nan("") : d[1].get<double>());
        }
      // A test is numbered from 1, written without sign or leading zero.
      if (test.empty() || test.size() > 6 || test[0] < '1' || test[0] > '9' ||
          test.find_first_not_of("0123456789") != std::string::npos)
        throw InputError(path + ": corrupt run record (test key '" + test + "' is not a test number from 1); "
                                "delete it to run this configuration again");
      if (t.n <= 0 || static_cast<size_t>(t.n) != t.scores.size())
        throw InputError(fmt::format("{}: corrupt run record (test {} says n = {} but holds {} scores); delete it "
                                     "to run this configuration again",
                                     path, test, t.n, t.scores.size()));
      r.tests[std::stoi(test)] = t;
    }
  } catch (const json::exception& e) {
    throw InputError(path + ": corrupt run record (" + e.what() +
                     "); delete it to run this configuration again");
  } catch (const InputError&) {
    throw;
  }
  if (r.task != task)
    throw InputError(path + ": run record of task '" + r.task + "', expected '" + task + "'");
  if (r.key.algorithm != expected.algorithm || r.key.amount != expected.amount || r.key.rep != expected.rep)
    throw InputError(path + ": run record is for " + r.key.id() + ", expected " + expected.id());
  if (r.tests.empty()) throw InputError(path + ": corrupt run record (no test results)");
  return r;
}

std::vector<RunRecord> load_records(const std::string& folder, const std::string& task) {
  namespace fs = std::filesystem;
  std::vector<RunRecord> records;
  const fs::path runs = fs::path(folder) / "runs";
  if (!fs::is_directory(runs)) return records;
  // The runner's own names only: a look-alike (a leading zero, too many
  // digits) is refused rather than read as another name of the same run.
  static const std::regex name(R"(demos([0-9]+)_rep([0-9]+)\.json)");
  static const std::regex canonical(R"(demos(0|[1-9][0-9]{0,8})_rep(0|[1-9][0-9]{0,8})\.json)");
  for (const auto& alg : fs::directory_iterator(runs)) {
    if (!alg.is_directory()) continue;
    for (const auto& file : fs::directory_iterator(alg.path())) {
      std::smatch m;
      const std::string filename = file.path().filename().string();
      if (!file.is_regular_file() || !std::regex_match(filename, m, name)) continue;
      if (!std::regex_match(filename, canonical))
        throw InputError(file.path().string() + ": not a run record's name (demos<D>_rep<R>.json, no leading zeros)");
      const RunKey key{alg.path().filename().string(), std::stoll(m[1]), std::stoll(m[2])};
      records.push_back(load_record(file.path().string(), task, key));
    }
  }
  std::sort(records.begin(), records.end(), [](const RunRecord& a, const RunRecord& b) {
    return std::tie(a.key.algorithm, a.key.amount, a.key.rep) < std::tie(b.key.algorithm, b.key.amount, b.key.rep);
  });
  return records;
}

}  // namespace stablebc::experiments
