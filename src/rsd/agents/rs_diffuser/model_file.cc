#include "rsd/agents/rs_diffuser/model_file.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <cmath>

#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/checksum.h"
#include "rsd/core/error.h"

namespace rsd::agents {
namespace {

constexpr int kFormatVersion = 1;

nlohmann::json ModelOptionsToJson(const ModelOptions& o) {
  return {{"horizon", o.horizon},
          {"planner_d_model", o.planner_d_model},
          {"planner_depth", o.planner_depth},
          {"planner_heads", o.planner_heads},
          {"critic_d_model", o.critic_d_model},
          {"critic_depth", o.critic_depth},
          {"critic_heads", o.critic_heads},
          {"critic_risky_head", o.critic_risky_head},
          {"critic_input", o.critic_input},
          {"critic_time_power", o.critic_time_power},
          {"ranking_critic", o.ranking_critic},
          {"quantiles", o.quantiles},
          {"monotone_quantiles", o.monotone_quantiles},
          {"kappa", o.kappa},
          {"gamma", o.gamma},
          {"invdyn_kind", o.invdyn.kind},
          {"invdyn_hidden", o.invdyn.hidden},
          {"invdyn_layers", o.invdyn.hidden_layers},
          {"invdyn_diffusion_steps", o.invdyn.diffusion_steps},
          {"schedule", o.schedule.kind},
          {"beta_min", o.schedule.beta_min},
          {"beta_max", o.schedule.beta_max},
          {"t_min", o.schedule.t_min}};
}

ModelOptions ModelOptionsFromJson(const nlohmann::json& j) {
  ModelOptions o;
  o.horizon = j.at("horizon");
  o.planner_d_model = j.at("planner_d_model");
  o.planner_depth = j.at("planner_depth");
  o.planner_heads = j.at("planner_heads");
  o.critic_d_model = j.at("critic_d_model");
  o.critic_depth = j.at("critic_depth");
  o.critic_heads = j.at("critic_heads");
  // Absent in models saved before they existed.
  o.critic_risky_head = j.value("critic_risky_head", 0.0);
  o.critic_input = j.value("critic_input", std::string("noisy"));
  o.critic_time_power = j.value("critic_time_power", 1.0);
  o.ranking_critic = j.value("ranking_critic", std::string("none"));
  o.quantiles = j.at("quantiles");
  o.monotone_quantiles = j.at("monotone_quantiles");
  o.kappa = j.at("kappa");
  o.gamma = j.at("gamma");
  o.invdyn.kind = j.at("invdyn_kind");
  o.invdyn.hidden = j.at("invdyn_hidden");
  o.invdyn.hidden_layers = j.at("invdyn_layers");
  o.invdyn.diffusion_steps = j.at("invdyn_diffusion_steps");
  o.schedule.kind = j.at("schedule");
  o.schedule.beta_min = j.at("beta_min");
  o.schedule.beta_max = j.at("beta_max");
  o.schedule.t_min = j.at("t_min");
  return o;
}

}  // namespace

void CheckFileSize(const std::filesystem::path& dir, const std::string& name, uintmax_t expected) {
  const std::filesystem::path path = dir / name;
  RSD_CHECK(std::filesystem::exists(path), "checkpoint {}: missing {}", dir.string(), name);
  const uintmax_t actual = std::filesystem::file_size(path);
  RSD_CHECK(actual == expected,
            "checkpoint {}: {} has {} bytes but {} were written; the file is truncated or corrupt "
            "(use an earlier one: `rsd eval --checkpoint STEP`, or write its name into "
            "checkpoints/latest to resume from it)",
            dir.string(), name, actual, expected);
}

void CheckFileDigest(const std::filesystem::path& dir, const std::string& name, const nlohmann::json& meta) {
  if (!meta.contains("digests") || !meta.at("digests").contains(name)) return;
  const std::string expected = meta.at("digests").at(name).get<std::string>();
  const std::string actual = core::FileDigest(dir / name);
  RSD_CHECK(actual == expected,
            "checkpoint {}: {} does not match the digest recorded beside it ({} instead of {}); the file is damaged "
            "(use an earlier one: `rsd eval --checkpoint STEP`, or write its name into "
            "checkpoints/latest to resume from it)",
            dir.string(), name, actual, expected);
}

void LoadArchive(torch::serialize::InputArchive& archive, const std::filesystem::path& path) {
  nn::GuardTorchLoad(fmt::format("{} is not a readable LibTorch archive (corrupt or truncated?)", path.string()),
                 [&] { archive.load_from(path.string()); });
}

void SaveModule(torch::serialize::OutputArchive& archive, const std::string& key,
                const torch::nn::Module& module) {
  torch::serialize::OutputArchive sub;
  module.save(sub);
  archive.write(key, sub);
}

void LoadModule(torch::serialize::InputArchive& archive, const std::string& key,
                torch::nn::Module& module, const std::filesystem::path& path) {
  torch::serialize::InputArchive sub;
  nn::GuardTorchLoad(fmt::format("model file {}: '{}' does not match this model's architecture or is damaged", path.string(),
                             key),
                 [&] {
                   archive.read(key, sub);
                   module.load(sub);
                 });
}

void WriteModelFile(const std::filesystem::path& dir, const RsDiffuser& model) {
  torch::serialize::OutputArchive archive;
  SaveModule(archive, "planner", *model.planner());
  SaveModule(archive, "planner_ema", *model.planner_ema());
  SaveModule(archive, "critic", *model.critic());
  if (model.ranking_critic()) SaveModule(archive, "ranking_critic", *model.ranking_critic());
  SaveModule(archive, "invdyn", *model.invdyn().module());
  archive.write("normalizer", model.shape().normalizer.ToTensor());
  const std::filesystem::path weights = dir / "model.pt";
  archive.save_to(weights.string());

  const TaskShape& s = model.shape();
  const nlohmann::json meta = {
      {"format", "rsd-rs-diffuser"},
      {"format_version", kFormatVersion},
      {"obs_dim", s.obs_dim},
      {"act_dim", s.act_dim},
      {"act_low", s.act_low},
      {"act_high", s.act_high},
      {"return_min", s.return_scale.min},
      {"return_max", s.return_scale.max},
      {"model", ModelOptionsToJson(model.options())},
      {"files", {{"model.pt", std::filesystem::file_size(weights)}}},
      {"digests", {{"model.pt", core::FileDigest(weights)}}}};
  core::WriteFileAtomic(dir / "model.json", meta.dump(2) + "\n");
}

RsDiffuser ReadModelFile(const std::filesystem::path& dir) {
  const std::filesystem::path meta_path = dir / "model.json";
  RSD_CHECK(std::filesystem::exists(meta_path),
            "{} holds no model.json; point at a checkpoint directory (runs/NAME/checkpoints/STEP) or "
            "a run directory",
            dir.string());
  nlohmann::json meta;
  TaskShape shape;
  ModelOptions options;
  uintmax_t model_pt_size = 0;
  try {
    meta = nlohmann::json::parse(core::ReadFile(meta_path));
    RSD_CHECK(meta.at("format") == "rsd-rs-diffuser", "{} is not an RS-Diffuser model", meta_path.string());
    RSD_CHECK(meta.at("format_version") == kFormatVersion, "{} has format version {}, this rsd reads {}",
              meta_path.string(), meta.at("format_version").dump(), kFormatVersion);
    shape.obs_dim = meta.at("obs_dim");
    shape.act_dim = meta.at("act_dim");
    shape.act_low = meta.at("act_low");
    shape.act_high = meta.at("act_high");
    shape.return_scale = data::ReturnScale{meta.at("return_min"), meta.at("return_max")};
    options = ModelOptionsFromJson(meta.at("model"));
    model_pt_size = meta.at("files").at("model.pt").get<uintmax_t>();
  } catch (const nlohmann::json::exception& e) {
    RSD_FAIL("{} is damaged: {}", meta_path.string(), e.what());
  }
  CheckModelOptions(options, meta_path.string());
  RSD_CHECK(shape.obs_dim >= 1 && shape.obs_dim <= 100000 && shape.act_dim >= 1 && shape.act_dim <= 100000,
            "{} is damaged: obs_dim {} and act_dim {} must lie in [1, 100000]", meta_path.string(), shape.obs_dim,
            shape.act_dim);
  RSD_CHECK(std::isfinite(shape.act_low) && std::isfinite(shape.act_high) && shape.act_low < shape.act_high,
            "{} is damaged: act_low {} must be below act_high {}", meta_path.string(), shape.act_low, shape.act_high);
  CheckFileSize(dir, "model.pt", model_pt_size);
  try {
    CheckFileDigest(dir, "model.pt", meta);
  } catch (const nlohmann::json::exception& e) {
    RSD_FAIL("{} is damaged: {}", meta_path.string(), e.what());
  }

  torch::serialize::InputArchive archive;
  LoadArchive(archive, dir / "model.pt");
  at::Tensor normalizer;
  nn::GuardTorchLoad(fmt::format("model file {}: no normalizer", (dir / "model.pt").string()), [&] {
    archive.read("normalizer", normalizer);
  });
  shape.normalizer = data::Normalizer::FromTensor(normalizer);
  RSD_CHECK(shape.normalizer.dim() == shape.obs_dim, "model file {}: the normalizer has width {}, model.json says obs_dim {}",
            (dir / "model.pt").string(), shape.normalizer.dim(), shape.obs_dim);
  RsDiffuser model(options, shape, 0);
  LoadModule(archive, "planner", *model.planner(), dir / "model.pt");
  LoadModule(archive, "planner_ema", *model.planner_ema(), dir / "model.pt");
  LoadModule(archive, "critic", *model.critic(), dir / "model.pt");
  if (model.ranking_critic()) LoadModule(archive, "ranking_critic", *model.ranking_critic(), dir / "model.pt");
  LoadModule(archive, "invdyn", *model.invdyn().module(), dir / "model.pt");
  return model;
}

}  // namespace rsd::agents
