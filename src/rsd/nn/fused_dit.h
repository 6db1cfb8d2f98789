// The fused inference path of the DiT: the same function as DitTrunk / DitDenoiser (rsd/nn/dit.h),
// computed with one direct sgemm per matrix product, preallocated buffers and no autograd, plus a
// hand-written backward that yields only the *input* gradient — what guidance needs (paper eq. 11:
// g = ∇_x ρ(z_φ(x^k, s_t, k))), at the cost of one more forward and without any weight gradient.
//
// It binds to the module's own parameter tensors (shared storage), so training steps, EMA updates
// and checkpoint loads are seen at the next call. Not thread-safe: one caller at a time (the
// buffers are members). tests/model/fused_dit_test.cc checks it against the LibTorch modules.
//
//   rsd::nn::FusedDitDenoiser fused(*denoiser);        // after FusedDitDenoiser::Supported(...)
//   at::Tensor eps = fused.Forward(x_t, t);             // == denoiser->forward(x_t, t) within float rounding
#pragma once

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <vector>

#include "rsd/nn/dit.h"
#include "rsd/nn/fused_ops.h"
#include "rsd/nn/packed_linear.h"

namespace rsd::nn {

// What one trunk forward records for the input-gradient backward, per block.
struct DitTape {
  struct Block {
    std::vector<float> modulation;    // [B, 6d]: shift/scale/gate for attention, then for the MLP
    std::vector<float> xhat1, rstd1;  // LayerNorm before attention: x̂ [B·T, d], 1/σ [B·T]
    std::vector<float> qkv;           // [B·T, 3d]
    std::vector<float> probs;         // attention weights [B, heads, T, T]
    std::vector<float> xhat2, rstd2;  // LayerNorm before the MLP
    std::vector<float> hidden;        // the MLP's pre-activation [B·T, mlp_ratio·d]
  };
  std::vector<Block> blocks;
};

class FusedDitTrunk {
 public:
  // Whether `trunk` can run fused: all tensors contiguous float32 on the CPU and a direct sgemm.
  static bool Supported(const DitTrunkImpl& trunk);
  explicit FusedDitTrunk(const DitTrunkImpl& trunk);

  const DitOptions& options() const { return options_; }

  // x [B·T, in_dim] and t [B] → h [B·T, d] and c [B, d] (the time embedding). Records into `tape`
  // when given (for BackwardInput), else into internal scratch.
  void Forward(const float* x, const float* t, int64_t batch, float* h, float* c, DitTape* tape);
  // Through the forward recorded in `tape`: dh = ∂L/∂h [B·T, d] in (overwritten, used as scratch),
  // dx = ∂L/∂x [B·T, in_dim] out. c depends on t only, so it carries no gradient to x.
  void BackwardInput(const DitTape& tape, int64_t batch, float* dh, float* dx);

 private:
  struct Block {
    PackedLinear qkv, proj, fc1, fc2, modulation;  // packed weights (nn/packed_linear.h)
  };
  void TimeEmbedding(const float* t, int64_t batch, float* c);
  void BlockForward(Block& block, int64_t batch, const float* c_silu, float* h, DitTape::Block& tape);
  void BlockBackward(Block& block, int64_t batch, const DitTape::Block& tape, float* dh);

  DitOptions options_;
  LinearRef input_;  // in_dim wide: too narrow to pack
  PackedLinear time_fc1_, time_fc2_;
  at::Tensor frequencies_, positions_;
  std::vector<Block> blocks_;
  DitTape scratch_tape_;
  // Reused buffers: sized on first use for the largest batch seen.
  std::vector<float> c_silu_, time_features_, time_hidden_, modulated_, attention_, projected_, activated_;
  std::vector<float> grad_rows_, grad_hidden_, grad_qkv_, grad_scores_;
};

// DitDenoiser's forward, fused: ε̂ = final(trunk(x, t)).
class FusedDitDenoiser {
 public:
  static bool Supported(const DitDenoiserImpl& denoiser);
  explicit FusedDitDenoiser(const DitDenoiserImpl& denoiser);
  // x [B, T, in_dim], t [B] (float32) → ε̂ [B, T, in_dim]. With `record`, keeps what
  // BackwardInput needs (one more copy of the final LayerNorm's x̂ and the trunk's tape).
  at::Tensor Forward(const at::Tensor& x, const at::Tensor& t, bool record = false);
  // v [B, T, in_dim] → vᵀ·∂ε̂/∂x [B, T, in_dim] at the last Forward(…, record = true): the
  // vector–Jacobian product that guidance on x̂_0 needs (diffusion::DenoiserVjp).
  at::Tensor BackwardInput(const at::Tensor& v);

 private:
  FusedDitTrunk trunk_;
  PackedLinear final_modulation_, final_output_;
  std::vector<float> h_, c_, c_silu_, modulation_, normed_, rstd_;
  DitTape tape_;
  std::vector<float> xhat_, grad_normed_;
  int64_t recorded_batch_ = -1;  // batch of the last recording forward, -1: none
};

// Shared by the denoiser's final layer and the trunk's blocks: out[r] = x̂[r]·(1 + scale[b]) + shift[b]
// with b = r / frames; shift and scale are rows of a [B, stride] modulation array.
// out[r] = x[r]·(offset + scale[b]) (+ shift[b] when shift is not null), b = r / frames: the one
// per-plan broadcast that modulation (offset 1) and the gradients through scales and gates share.
void AffineRows(const float* x, const float* scale, float offset, const float* shift, int64_t stride,
                int64_t batch, int64_t frames, int64_t d, float* out);
void ModulateRows(const float* xhat, const float* shift, const float* scale, int64_t stride, int64_t batch,
                  int64_t frames, int64_t d, float* out);

}  // namespace rsd::nn
