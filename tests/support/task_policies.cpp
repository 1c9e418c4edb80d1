#include "tests/support/task_policies.h"

#include <torch/torch.h>

#include <memory>

#include "stablebc/models/autoencoder.h"
#include "stablebc/models/policy.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/tasks/task.h"

namespace stablebc::testing {

std::string export_task_policy(const std::string& name, const TempDir& dir, at::Generator& gen) {
  const auto task = tasks::make_task(name);
  const auto config = task->train_config("stable_bc");
  std::unique_ptr<models::Autoencoder> encoder;
  int64_t ny = task->ny();
  if (task->info().trains_encoder) {
    encoder = std::make_unique<models::Autoencoder>(models::AutoencoderOptions(task->ny()));
    (*encoder)->reset_parameters(11);
    ny = (*encoder)->options().latent();
  }
  models::Policy policy(models::PolicyOptions(task->nx(), ny, task->nu())
                            .hidden(config.hidden)
                            .activation(config.activation));
  policy->reset_parameters(gen);
  const int64_t ns = task->nx() + ny;
  policy->set_input_normalization(torch::randn({ns}, gen, torch::kFloat32),
                                  torch::rand({ns}, gen, torch::kFloat32) + 0.5);
  policy->set_output_affine(torch::rand({task->nu()}, gen, torch::kFloat32) + 0.5,
                            torch::randn({task->nu()}, gen, torch::kFloat32));
  models::ExportInfo info{"stable_bc", "single_integrator", name, encoder ? encoder->get() : nullptr};
  const std::string path = dir.file(name + ".pt");
  models::export_policy(policy, info, path);
  return path;
}

torch::Tensor random_states(const std::string& task, int64_t rows, int64_t nx, int64_t ny, at::Generator& gen) {
  auto states = torch::randn({rows, nx + ny}, gen, torch::kFloat64) * 3;
  if (task == "visual") states.narrow(1, nx, ny).uniform_(0, 255, gen);
  return states.to(torch::kFloat32);
}

}  // namespace stablebc::testing
