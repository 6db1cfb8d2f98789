// Loading MuJoCo models: the MJCF files rsd ships (embedded in the binary, found by file name) or
// a user's own file with the same joint layout (`--model-xml PATH`, config key env.model_xml).
//
//   std::shared_ptr<const mjModel> m = rsd::envs::LoadMujocoModel("hopper.xml", /*user_xml=*/"");
//   rsd::envs::CheckJointLayout(*m, "risky-hopper", /*nq=*/6, /*nv=*/6, /*nu=*/3, source);
//
// A compiled model is shared, read-only, by every environment copy that asks for the same source
// (one mjModel, one mjData per copy), and freed when the last copy goes. MuJoCo's warnings go to
// rsd's log (not to MUJOCO_LOG.TXT in the working directory) and its fatal errors become rsd::Error.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

namespace rsd::envs {

// `embedded_name` is a shipped model ("hopper.xml"); a non-empty `user_xml` path replaces it. A
// file that does not parse or compile is an error carrying MuJoCo's message and the file name.
std::shared_ptr<const mjModel> LoadMujocoModel(const std::string& embedded_name, const std::string& user_xml);

// Errors unless the model has the joint layout an environment's observation and reward rely on.
void CheckJointLayout(const mjModel& model, const std::string& env_name, int nq, int nv, int nu,
                      const std::string& source);

// Installs rsd's MuJoCo error and warning handlers (idempotent, thread-safe).
void InstallMujocoHandlers();

}  // namespace rsd::envs
