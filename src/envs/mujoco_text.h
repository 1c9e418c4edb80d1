#pragma once
/// \file
/// MuJoCo models from MJCF text held in memory (the environments write their
/// own MJCF): the one loader of the simulated tasks.
#include <string>

struct mjModel_;

namespace stablebc::envs {

/// The model of `xml`; InputError naming `what` with MuJoCo's reason when it
/// rejects it. The caller owns the model (mj_deleteModel).
mjModel_* load_mjcf_text(const std::string& what, const std::string& xml);

}  // namespace stablebc::envs
