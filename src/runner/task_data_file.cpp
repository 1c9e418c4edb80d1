#include "stablebc/runner/task_data_file.h"

#include <nlohmann/json.hpp>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {
DataFileFormat pool_format(const tasks::Task& task) {
  return task.info().pool_format == "robomimic" ? DataFileFormat::kRobomimic : DataFileFormat::kCsv;
}

std::string pool_extension(const tasks::Task& task) {
  return pool_format(task) == DataFileFormat::kRobomimic ? ".hdf5" : ".csv";
}

void save_task_data(const tasks::Task& task, const datasets::Dataset& data, DataFileFormat format,
                    const std::string& path, const std::string& kwargs_json) {
  if (format == DataFileFormat::kCsv) return datasets::save_csv(data, path);
  sources::RobomimicNames names;
  names.x_key = task.info().x_name;
  names.y_key = task.info().y_name;
  names.env_name = task.name();
  nlohmann::ordered_json kwargs = {{"task", task.name()}, {"nx", task.nx()}, {"ny", task.ny()}, {"nu", task.nu()},
                                   {"data_unit", task.data_unit()}};
  const auto extra = nlohmann::ordered_json::parse(kwargs_json);  // named: items() must not outlive it
  for (const auto& [k, v] : extra.items()) kwargs[k] = v;
  names.env_kwargs_json = kwargs.dump();
  sources::save_robomimic(data, names, path);
}

datasets::Dataset load_task_data(const tasks::Task& task, DataFileFormat format, const std::string& path) {
  if (format == DataFileFormat::kCsv) return datasets::load_csv(path, task.csv_options());
  sources::DataSource source;
  source.path = path;
  source.format = sources::Format::kRobomimic;
  return sources::load_data(source, task.csv_options()).data;
}

}  // namespace stablebc::experiments
