#pragma once
/// \file
/// A task's demonstrations as a file: the native CSV, or a robomimic HDF5
/// file with the task's observation keys,
/// its dimensions and `kwargs_json` as env_args. The one writer and reader of
/// `collect` and of the experiment runner's expert pools.
#include <string>

#include "stablebc/datasets/dataset.h"

namespace stablebc::tasks {
class Task;
}

namespace stablebc::experiments {

/// ".hdf5" for a task whose pools are robomimic files (TaskInfo::pool_format), else ".csv".
std::string pool_extension(const tasks::Task& task);

enum class DataFileFormat { kCsv, kRobomimic };
/// The format of the task's expert pools (TaskInfo::pool_format).
DataFileFormat pool_format(const tasks::Task& task);

/// Writes `data` atomically to `path` (robomimic: env_args hold the task, its
/// dimensions and the JSON object `kwargs_json`).
void save_task_data(const tasks::Task& task, const datasets::Dataset& data, DataFileFormat format,
                    const std::string& path, const std::string& kwargs_json = "{}");
/// Reads what save_task_data wrote, insisting on the task's dimensions.
datasets::Dataset load_task_data(const tasks::Task& task, DataFileFormat format, const std::string& path);

}  // namespace stablebc::experiments
