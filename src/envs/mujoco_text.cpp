#include "stablebc/envs/mujoco_text.h"

#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <mutex>

#include "stablebc/common/error.h"

namespace stablebc::envs {

void route_mujoco_errors() {
  static std::once_flag once;
  // The exception leaves through MuJoCo's C frames: x86-64 code has unwind
  // tables by default, and MuJoCo's state is not used again after its error.
  std::call_once(once, [] { mju_user_error = [](const char* message) { throw Error(std::string("MuJoCo: ") + message); }; });
}

mjModel* load_mjcf_text(const std::string& what, const std::string& xml) {
  route_mujoco_errors();
  // MuJoCo 2.2 loads XML from a file name; a virtual file system holds the text.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw InputError(what + ": MuJoCo could not allocate the model file");
  const int index = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!model) throw InputError(what + ": MuJoCo rejected the model: " + error);
  return model;
}

}  // namespace stablebc::envs
