#pragma once
/// \file
/// MuJoCo models from MJCF text held in memory (the environments write their
/// own MJCF): the one loader of the simulated tasks, and where MuJoCo's
/// fatal errors are routed.
#include <string>

struct mjModel_;

namespace stablebc::envs {

/// The model of `xml`; InputError naming `what` with MuJoCo's reason when it
/// rejects it. The caller owns the model (mj_deleteModel).
mjModel_* load_mjcf_text(const std::string& what, const std::string& xml);

/// MuJoCo's fatal errors (mju_error: an allocation, a render context) thrown
/// as stablebc::Error "MuJoCo: <its message>" instead of MuJoCo's default,
/// which waits for Enter on the terminal and exits. Installed once per
/// process, by the loader and the renderer; idempotent.
void route_mujoco_errors();

}  // namespace stablebc::envs
