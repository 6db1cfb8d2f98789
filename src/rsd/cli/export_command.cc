// `rsd export --run R --out DIR`: a trained run's weights in formats other tools read — each
// module's state dict as a file `torch.load` opens (written by LibTorch's pickler, the format of
// Python's torch.save) and as safetensors, with model.json describing the architecture and every
// tensor's name and shape.
//
//   rsd export --run runs/pm --out exported/pm
//   python3 -c "import torch; sd = torch.load('exported/pm/planner_ema.pt'); print(list(sd))"
#include <torch/serialize.h>
#include <torch/torch.h>

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "rsd/agents/checkpoint_layout.h"
#include "rsd/agents/offline/offline_trainer.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/agents/run_dir.h"
#include "rsd/cli/commands.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/config.h"
#include "rsd/core/error.h"
#include "rsd/nn/runtime.h"

namespace fs = std::filesystem;

namespace rsd::cli {
namespace {

struct ExportArgs {
  std::string run, out;
  int64_t seed = -1;
  int64_t checkpoint = 0;
};

// Parameters and buffers under their PyTorch names ("blocks.0.attn.weight"), float32, contiguous.
std::vector<std::pair<std::string, at::Tensor>> StateDict(torch::nn::Module& module) {
  std::vector<std::pair<std::string, at::Tensor>> out;
  for (const auto& p : module.named_parameters()) out.emplace_back(p.key(), p.value().detach().contiguous());
  for (const auto& b : module.named_buffers()) out.emplace_back(b.key(), b.value().detach().contiguous());
  return out;
}

// The safetensors layout (8-byte little-endian header size, JSON header, raw little-endian data).
std::string Safetensors(const std::vector<std::pair<std::string, at::Tensor>>& tensors) {
  nlohmann::json header = nlohmann::json::object();
  std::string data;
  for (const auto& [name, tensor] : tensors) {
    const at::Tensor t = tensor.to(torch::kFloat32).contiguous();
    const size_t begin = data.size();
    data.append(static_cast<const char*>(t.data_ptr()), static_cast<size_t>(t.numel()) * sizeof(float));
    header[name] = {{"dtype", "F32"}, {"shape", t.sizes().vec()}, {"data_offsets", {begin, data.size()}}};
  }
  header["__metadata__"] = {{"format", "pt"}, {"written_by", "rsd export"}};
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // the data starts 8-byte aligned
  std::string out(8, '\0');
  uint64_t size = text.size();
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((size >> (8 * i)) & 0xFF);
  return out + text + data;
}

void RunExport(const ExportArgs& args) {
  nn::ConfigureRuntime(1);
  const fs::path run(args.run), out(args.out);
  core::Config config = fs::exists(run / "config.toml") ? core::Config::FromFile(run / "config.toml") : core::Config();
  const std::string algo = config.GetString("train.algo", "rs-diffuser");
  const int64_t seed = args.seed >= 0 ? args.seed : agents::TrainedSeeds(run).front();
  const fs::path checkpoint = agents::SeedCheckpoint(run, seed, args.checkpoint);
  std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>> modules;
  std::unique_ptr<agents::RsDiffuser> model;
  std::unique_ptr<agents::offline::OfflineAgent> agent;
  nlohmann::json architecture;
  if (algo == "rs-diffuser") {
    model = std::make_unique<agents::RsDiffuser>(agents::RsDiffuser::LoadWeights(checkpoint));
    modules = {{"planner", model->planner().ptr()}, {"planner_ema", model->planner_ema().ptr()},
               {"critic", model->critic().ptr()}, {"invdyn", model->invdyn().module()}};
    if (!model->ranking_critic().is_empty()) modules.emplace_back("ranking_critic", model->ranking_critic().ptr());
    architecture = nlohmann::json::parse(core::ReadFile(checkpoint / "model.json"));
  } else {
    agent = agents::offline::LoadOfflineAgent(checkpoint, config);
    for (const auto& [name, module] : agent->Modules()) {
      modules.emplace_back(name, std::shared_ptr<torch::nn::Module>(module, [](torch::nn::Module*) {}));
    }
    if (fs::exists(checkpoint / "agent.json")) architecture = nlohmann::json::parse(core::ReadFile(checkpoint / "agent.json"));
  }
  RSD_CHECK(!fs::exists(out) || fs::is_empty(out), "{} exists and is not empty; export into a new folder", out.string());
  core::CreateDirectories(out);
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [name, module] : modules) {
    const auto tensors = StateDict(*module);
    c10::Dict<std::string, at::Tensor> dict;
    nlohmann::json shapes = nlohmann::json::object();
    for (const auto& [key, tensor] : tensors) {
      dict.insert(key, tensor);
      shapes[key] = tensor.sizes().vec();
    }
    const std::vector<char> pickled = torch::pickle_save(c10::IValue(dict));
    core::WriteFileAtomic(out / (name + ".pt"), std::string_view(pickled.data(), pickled.size()));
    core::WriteFileAtomic(out / (name + ".safetensors"), Safetensors(tensors));
    files[name] = {{"torch", name + ".pt"}, {"safetensors", name + ".safetensors"}, {"tensors", shapes}};
  }
  const nlohmann::json description = {{"algo", algo},
                                      {"run", run.string()},
                                      {"seed", seed},
                                      {"checkpoint_step", agents::CheckpointStep(checkpoint)},
                                      {"modules", files},
                                      {"architecture", architecture},
                                      {"config", core::ReadFile(run / "config.toml")}};
  core::WriteFileAtomic(out / "model.json", description.dump(2) + "\n");
  std::cout << fmt::format("{} ({} seed {}, step {}): {} modules → {}\n", run.string(), algo, seed,
                           agents::CheckpointStep(checkpoint), modules.size(), out.string());
}

}  // namespace

void RegisterExportCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a trained run's weights as torch.load-able state dicts and safetensors, with model.json");
  cmd->add_option("--run", args->run, "run directory (runs/NAME)")->required();
  cmd->add_option("--out", args->out, "new folder for the files")->required();
  cmd->add_option("--seed", args->seed, "which trained seed (default: the first)");
  cmd->add_option("--checkpoint", args->checkpoint, "the checkpoint saved at this step (default: the latest)")
      ->check(AtLeastOne());
  commands.Add(cmd, [args] { RunExport(*args); });
}

}  // namespace rsd::cli
