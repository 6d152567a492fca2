#include "models/lstm_bptt.h"

#include <cpuid.h>

#include <string>

#include "motion/error.h"

namespace choreo {

namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

Tensor in_math(const Tensor& t, bool bf16) { return bf16 ? t.to(torch::kBFloat16) : t; }

// a·b in the operands' precision, the product in fp32 (bf16 products come back as bf16).
Tensor product(const Tensor& a, const Tensor& b) {
  Tensor r = at::mm(a, b);
  return r.scalar_type() == torch::kFloat ? r : r.to(torch::kFloat);
}

// One step's cell and hidden state from its activated gates (B, 4H: i, f, g, o):
// c = f·c_prev + i·g. Plain loops: on (B, H) these are a few microseconds, where a chain of
// tensor operations would cost a dispatch and a temporary each.
void cell_forward(const Tensor& gates, const float* c_prev, const Tensor& cell) {
  const int64_t B = cell.size(0), H = cell.size(1);
  const float* g = gates.data_ptr<float>();
  float* c = cell.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const float* row = g + b * 4 * H;
    float* cr = c + b * H;
    const float* pr = c_prev ? c_prev + b * H : nullptr;
    for (int64_t j = 0; j < H; ++j)
      cr[j] = row[j] * row[2 * H + j] + (pr ? row[H + j] * pr[j] : 0.0f);
  }
}

// The gradients of one step's pre-activation gates (written to d_gates, B x 4H) from the
// gradient reaching its hidden state (dh_out + dh_next) and its cell (dc, updated in place to
// the gradient reaching the previous cell).
void cell_backward(const float* dh_out, const float* dh_next, const float* gates,
                   const float* tanh_cell, const float* c_prev, float* dc, float* d_gates,
                   int64_t B, int64_t H) {
  for (int64_t b = 0; b < B; ++b) {
    const float* g = gates + b * 4 * H;
    float* dg = d_gates + b * 4 * H;
    for (int64_t j = 0; j < H; ++j) {
      const int64_t k = b * H + j;
      const float i = g[j], f = g[H + j], gg = g[2 * H + j], o = g[3 * H + j];
      const float tc = tanh_cell[k], cp = c_prev ? c_prev[k] : 0.0f;
      const float dh = dh_out[k] + (dh_next ? dh_next[k] : 0.0f);
      const float dcv = dc[k] + dh * o * (1.0f - tc * tc);
      dg[j] = dcv * gg * i * (1.0f - i);
      dg[H + j] = dcv * cp * f * (1.0f - f);
      dg[2 * H + j] = dcv * i * (1.0f - gg * gg);
      dg[3 * H + j] = dh * tc * o * (1.0f - o);
      dc[k] = dcv * f;
    }
  }
}

// What one layer's forward pass leaves for its backward pass (time-major, fp32).
struct LayerTrace {
  Tensor gates;       // (L, B, 4H), activated: i, f, g, o
  Tensor cells;       // (L, B, H)
  Tensor tanh_cells;  // (L, B, H)
};

// One LSTM layer over a whole phrase: x is time-major (L, B, In), or (B, In) read at every one of
// `length` steps; returns the hidden states (L, B, H). With a trace, every step's gates and
// cells are kept for the backward pass; without one (inference) a single step's buffers are
// reused, which at 478 phrases is 0.4 GB per layer less to allocate and fault in.
Tensor layer_forward(const Tensor& xm, bool repeated, int64_t length, const Tensor& wih,
                     const Tensor& whh, const Tensor& bias, bool bf16, LayerTrace* trace) {
  const int64_t H = whh.size(1), G = 4 * H;
  const int64_t B = repeated ? xm.size(0) : xm.size(0) / length, L = length;
  const auto f32 = bias.options();
  // The input's share of every step's gates, one product for the phrase: (L·B, 4H), or (B, 4H)
  // when the input repeats.
  Tensor xg = bf16 ? product(xm, wih.t()).add_(bias) : at::addmm(bias, xm, wih.t());
  const int64_t kept = trace ? L : 1;
  Tensor gates = at::empty({kept, B, G}, f32);
  Tensor cells = at::empty({kept, B, H}, f32), tanh_cells = at::empty({kept, B, H}, f32);
  Tensor hs = at::empty({L, B, H}, f32);
  const Tensor whh_t = whh.t();
  Tensor h_prev;  // in the products' precision
  for (int64_t t = 0; t < L; ++t) {
    const int64_t k = trace ? t : 0;
    Tensor g = gates[k];
    const Tensor xg_t = repeated ? xg : xg.narrow(0, t * B, B);
    if (t == 0)
      g.copy_(xg_t);
    else if (bf16)
      at::add_out(g, xg_t, at::mm(h_prev, whh_t));
    else
      at::addmm_out(g, xg_t, h_prev, whh_t);
    g.narrow(1, 0, 2 * H).sigmoid_();
    g.narrow(1, 2 * H, H).tanh_();
    g.narrow(1, 3 * H, H).sigmoid_();
    Tensor c = cells[k], tanh_c = tanh_cells[k], h = hs[t];
    // Kept: the previous step's cell; reused: the buffer itself, updated in place.
    const float* c_prev = t == 0 ? nullptr : (trace ? cells[t - 1] : c).data_ptr<float>();
    cell_forward(g, c_prev, c);
    at::tanh_out(tanh_c, c);
    at::mul_out(h, g.narrow(1, 3 * H, H), tanh_c);
    h_prev = in_math(h, bf16);
  }
  if (trace) *trace = {gates, cells, tanh_cells};
  return hs;
}

// The layer as an autograd node: forward keeps its trace, backward runs the steps in reverse.
struct LstmLayer : torch::autograd::Function<LstmLayer> {
  static Tensor forward(AutogradContext* ctx, Tensor x, Tensor w_ih, Tensor w_hh, Tensor b_ih,
                        Tensor b_hh, int64_t length, bool bf16) {
    const bool repeated = x.dim() == 2;
    Tensor xm = in_math(x.reshape({-1, x.size(-1)}).contiguous(), bf16);
    Tensor wih = in_math(w_ih, bf16), whh = in_math(w_hh, bf16);
    LayerTrace trace;
    Tensor hs = layer_forward(xm, repeated, repeated ? length : x.size(0), wih, whh, b_ih + b_hh,
                              bf16, &trace);
    ctx->save_for_backward({xm, wih, whh});
    ctx->saved_data["gates"] = trace.gates;
    ctx->saved_data["cells"] = trace.cells;
    ctx->saved_data["tanh_cells"] = trace.tanh_cells;
    ctx->saved_data["hs"] = in_math(hs, bf16);
    ctx->saved_data["repeated"] = repeated;
    ctx->saved_data["bf16"] = bf16;
    return hs;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const variable_list saved = ctx->get_saved_variables();
    const Tensor &xm = saved[0], &wih = saved[1], &whh = saved[2];
    const Tensor gates = ctx->saved_data["gates"].toTensor();
    const Tensor cells = ctx->saved_data["cells"].toTensor();
    const Tensor tanh_cells = ctx->saved_data["tanh_cells"].toTensor();
    const Tensor hs = ctx->saved_data["hs"].toTensor();
    const bool repeated = ctx->saved_data["repeated"].toBool();
    const bool bf16 = ctx->saved_data["bf16"].toBool();
    const int64_t L = gates.size(0), B = gates.size(1), G = gates.size(2), H = G / 4;
    const Tensor dhs = grads[0].to(torch::kFloat).contiguous();
    const auto f32 = gates.options();
    Tensor d_gates = at::empty({L, B, G}, f32);
    Tensor dc = at::zeros({B, H}, f32), dh_next = at::empty({B, H}, f32);
    for (int64_t t = L - 1; t >= 0; --t) {
      cell_backward(dhs[t].data_ptr<float>(), t == L - 1 ? nullptr : dh_next.data_ptr<float>(),
                    gates[t].data_ptr<float>(), tanh_cells[t].data_ptr<float>(),
                    t ? cells[t - 1].data_ptr<float>() : nullptr, dc.data_ptr<float>(),
                    d_gates[t].data_ptr<float>(), B, H);
      if (t == 0) break;
      if (bf16)
        dh_next.copy_(at::mm(d_gates[t].to(torch::kBFloat16), whh));
      else
        at::mm_out(dh_next, d_gates[t], whh);
    }
    const Tensor dg = d_gates.view({L * B, G});
    const Tensor dgm = in_math(dg, bf16);
    const Tensor d_bias = dg.sum(0);
    // The recurrent weights' gradient, every step at once: sum over t >= 1 of dG_t^T · h_{t-1}.
    Tensor d_whh = L > 1 ? product(dgm.narrow(0, B, (L - 1) * B).t(),
                                   hs.view({L * B, H}).narrow(0, 0, (L - 1) * B))
                         : at::zeros({G, H}, f32);
    Tensor d_wih, dx;
    if (repeated) {
      const Tensor dgs = in_math(d_gates.sum(0), bf16);  // (B, 4H): the input was the same each step
      d_wih = product(dgs.t(), xm);
      if (ctx->needs_input_grad(0)) dx = product(dgs, wih);
    } else {
      d_wih = product(dgm.t(), xm);
      if (ctx->needs_input_grad(0)) dx = product(dgm, wih).view({L, B, -1});
    }
    return {dx, d_wih, d_whh, d_bias, d_bias, Tensor(), Tensor()};
  }
};

Tensor run_stack(const torch::nn::LSTM& lstm, Tensor x, int64_t length, LstmMath math) {
  const auto& o = lstm->options;
  if (o.bidirectional() || o.proj_size() != 0 || (o.dropout() > 0 && lstm->is_training()))
    throw Error(ErrorKind::Unsupported,
                "lstm_bptt: only unidirectional LSTMs without projection or dropout");
  const auto params = lstm->named_parameters(/*recurse=*/false);
  const bool bf16 = math == LstmMath::Bf16;
  const bool grad = torch::GradMode::is_enabled();
  for (int64_t k = 0; k < o.num_layers(); ++k) {
    const std::string n = std::to_string(k);
    const Tensor &w_ih = params["weight_ih_l" + n], &w_hh = params["weight_hh_l" + n],
                 &b_ih = params["bias_ih_l" + n], &b_hh = params["bias_hh_l" + n];
    if (grad) {
      x = LstmLayer::apply(x, w_ih, w_hh, b_ih, b_hh, length, bf16);
    } else {
      const bool repeated = x.dim() == 2;
      x = layer_forward(in_math(x.reshape({-1, x.size(-1)}).contiguous(), bf16), repeated,
                        repeated ? length : x.size(0), in_math(w_ih, bf16), in_math(w_hh, bf16),
                        b_ih + b_hh, bf16, nullptr);
    }
  }
  return x.transpose(0, 1);  // (L, B, H) -> (B, L, H)
}

}  // namespace

bool cpu_has_bf16_matmul() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__builtin_cpu_supports("avx512f")) return false;
  const bool amx = __get_cpuid_count(7, 0, &a, &b, &c, &d) && (d & (1u << 22));  // AMX-BF16
  const bool avx512_bf16 = __get_cpuid_count(7, 1, &a, &b, &c, &d) && (a & (1u << 5));
  return amx || avx512_bf16;
}

torch::Tensor lstm_bptt(const torch::nn::LSTM& lstm, const torch::Tensor& x, LstmMath math) {
  const Tensor time_major = lstm->options.batch_first() ? x.transpose(0, 1) : x;
  Tensor h = run_stack(lstm, time_major.contiguous(), time_major.size(0), math);
  return lstm->options.batch_first() ? h : h.transpose(0, 1);
}

torch::Tensor lstm_bptt_repeated(const torch::nn::LSTM& lstm, const torch::Tensor& x,
                                 int64_t length, LstmMath math) {
  Tensor h = run_stack(lstm, x.contiguous(), length, math);
  return lstm->options.batch_first() ? h : h.transpose(0, 1);
}

}  // namespace choreo
