#pragma once
/// \file
/// Adam with the update of each parameter done in one pass over its numbers.
///
/// torch::optim::Adam runs eight tensor operations per parameter and step
/// (two moment updates, sqrt, two scalings, add, addcdiv, the bias
/// corrections). On the project's small policies the dispatch of those
/// operations, not the arithmetic, is most of the optimiser's time (about 75 us
/// of a 150 us BC step at batch 10 on the intersection policy), and on the
/// autoencoder's 0.8 M weights the eight passes over memory are. FusedAdam
/// computes the same update in the same order of floating-point operations
/// (bit for bit where LibTorch uses its AVX2 kernels, as here),
/// element by element, and keeps torch::optim::Adam's state (AdamParamState:
/// step, exp_avg, exp_avg_sq) and options, so checkpoints written by either
/// load into the other. Parameters it cannot take in one pass (amsgrad,
/// sparse or non-contiguous gradients, dtypes other than float32 and float64)
/// go through torch::optim::Adam's own step.
#include <torch/optim/adam.h>

#include <vector>

namespace stablebc::training {

class FusedAdam final : public torch::optim::Adam {
 public:
  FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options);

  torch::Tensor step(LossClosure closure = nullptr) override;
};

}  // namespace stablebc::training
