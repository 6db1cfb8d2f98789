// The MJCF models shipped inside the binary (src/rsd/envs/mujoco/models/*.xml, embedded at build
// time by embed_models.cmake), looked up by file name, e.g. "hopper.xml".
#pragma once

#include <string_view>
#include <vector>

namespace rsd::envs {

struct EmbeddedModel {
  std::string_view file_name;
  std::string_view xml;
};

const std::vector<EmbeddedModel>& EmbeddedModels();

}  // namespace rsd::envs
