#include "rsd/envs/mujoco/mujoco_model.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <map>
#include <mutex>

#include "rsd/core/error.h"
#include "rsd/envs/mujoco/embedded_models.h"

namespace rsd::envs {
namespace {

void OnMujocoError(const char* message) { RSD_FAIL("MuJoCo: {}", message); }
void OnMujocoWarning(const char* message) { spdlog::warn("MuJoCo: {}", message); }

// mj_loadXML reads from a virtual file system first, so embedded text compiles without touching
// the disk. mjVFS is ~2 MB (fixed arrays), hence the heap allocation.
mjModel* CompileFromText(const std::string& file_name, const std::string& xml, const std::string& label) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  RSD_CHECK(mj_makeEmptyFileVFS(vfs.get(), file_name.c_str(), static_cast<int>(xml.size())) == 0,
            "MuJoCo could not hold model {} in memory", label);
  const int index = mj_findFileVFS(vfs.get(), file_name.c_str());
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[index]));
  char error[1024] = "";
  mjModel* model = mj_loadXML(file_name.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  RSD_CHECK(model != nullptr, "MuJoCo could not load model {}: {}", label, error);
  return model;
}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = OnMujocoError;
    mju_user_warning = OnMujocoWarning;
  });
}

std::shared_ptr<const mjModel> LoadMujocoModel(const std::string& embedded_name, const std::string& user_xml) {
  InstallMujocoHandlers();
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const mjModel>> cache;
  const std::string key = user_xml.empty() ? "embedded:" + embedded_name : "file:" + user_xml;
  std::lock_guard<std::mutex> lock(mutex);
  if (std::shared_ptr<const mjModel> cached = cache[key].lock()) return cached;

  mjModel* model = nullptr;
  if (user_xml.empty()) {
    const EmbeddedModel* found = nullptr;
    for (const EmbeddedModel& m : EmbeddedModels()) {
      if (m.file_name == embedded_name) found = &m;
    }
    RSD_CHECK(found != nullptr, "no shipped MuJoCo model named '{}' (this is a bug in rsd)", embedded_name);
    model = CompileFromText(embedded_name, std::string(found->xml), "'" + embedded_name + "' (shipped with rsd)");
  } else {
    // Loaded from disk by MuJoCo itself, so the model's <include> and mesh paths resolve
    // relative to it; a missing file is reported before MuJoCo sees it.
    RSD_CHECK(std::filesystem::is_regular_file(user_xml),
              "model file '{}' does not exist (--model-xml / env.model_xml)", user_xml);
    char error[1024] = "";
    model = mj_loadXML(user_xml.c_str(), nullptr, error, sizeof(error));
    RSD_CHECK(model != nullptr, "MuJoCo could not load model '{}': {}", user_xml, error);
  }
  std::shared_ptr<const mjModel> shared(model, [](const mjModel* m) { mj_deleteModel(const_cast<mjModel*>(m)); });
  cache[key] = shared;
  return shared;
}

void CheckJointLayout(const mjModel& m, const std::string& env_name, int nq, int nv, int nu,
                      const std::string& source) {
  RSD_CHECK(m.nq == nq && m.nv == nv && m.nu == nu,
            "model {} has nq={}, nv={}, nu={}, but {} needs nq={}, nv={}, nu={} (the same joints and "
            "motors, in the same order, as the shipped model)",
            source, m.nq, m.nv, m.nu, env_name, nq, nv, nu);
}

}  // namespace rsd::envs
