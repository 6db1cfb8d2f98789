// One place that turns whatever LibTorch throws while reading a damaged archive into an rsd::Error
// with a message a user can act on. Every reader of a LibTorch file (model.pt, agent.pt,
// train_state.pt, the behaviour policies' weights) goes through it.
//
//   rsd::nn::GuardTorchLoad("model file runs/pm/…/model.pt is damaged", [&] { archive.load_from(path); });
#pragma once

#include <c10/util/Exception.h>

#include <exception>
#include <string>

#include "rsd/core/error.h"

namespace rsd::nn {

// Runs a LibTorch load; c10::Error, torch::jit::ErrorReport from its type table (found by
// fuzz_model_file: a patched model.pt raised one), std::bad_alloc, … become an rsd::Error that
// starts with `what`. An rsd::Error thrown inside passes through unchanged.
template <typename Load>
void GuardTorchLoad(const std::string& what, Load&& load) {
  try {
    load();
  } catch (const rsd::Error&) {
    throw;
  } catch (const c10::Error& e) {
    RSD_FAIL("{} ({})", what, e.what_without_backtrace());
  } catch (const std::exception& e) {
    RSD_FAIL("{} ({})", what, e.what());
  }
}

}  // namespace rsd::nn
