#include "models/network.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <sstream>

#include "motion/error.h"

namespace choreo {

std::shared_ptr<torch::nn::Module> Network::module() const {
  switch (family) {
    case Family::Rnn: return rnn.ptr();
    case Family::PoseAe: return pose_ae.ptr();
    case Family::SeqVae: return seq_vae.ptr();
  }
  return nullptr;
}

Network build_network(const ModelOptions& options, int64_t dims) {
  Network n;
  n.family = options.family;
  n.dims = dims;
  switch (options.family) {
    case Family::Rnn: n.rnn = LstmMdn(dims, options.rnn); break;
    case Family::PoseAe: n.pose_ae = PoseAe(dims, options.pose_ae); break;
    case Family::SeqVae: n.seq_vae = SeqVae(dims, options.seq_vae); break;
  }
  return n;
}

std::string save_weights(const torch::nn::Module& module) {
  torch::serialize::OutputArchive archive;
  module.save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void load_weights(torch::nn::Module& module, const std::string& bytes, const torch::Device& device,
                  const std::string& what) {
  try {
    std::istringstream in(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(in, device);
    module.load(archive);
  } catch (const c10::Error& e) {
    throw_bad_input(what, fmt::format("weights do not match the architecture in the metadata ({})",
                                      e.what_without_backtrace()));
  } catch (const std::exception& e) {
    throw_bad_input(what, fmt::format("weights do not match the architecture in the metadata ({})",
                                      e.what()));
  }
}

std::string save_optimizer(const torch::optim::Optimizer& optimizer) {
  torch::serialize::OutputArchive archive;
  optimizer.save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void load_optimizer(torch::optim::Optimizer& optimizer, const std::string& bytes,
                    const std::string& what) {
  try {
    std::istringstream in(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    optimizer.load(archive);
  } catch (const c10::Error& e) {
    throw_bad_input(what, fmt::format("optimizer state does not match the model ({})",
                                      e.what_without_backtrace()));
  }
}

void set_compute_threads(int torch_threads, int blas_threads) {
  torch::set_num_threads(torch_threads);
  // Looked up at run time: the BLAS behind LibTorch is whatever Debian's alternatives chose.
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(blas_threads);
}

torch::Device pick_device(const std::string& name) {
  if (name.empty()) return torch::cuda::is_available() ? torch::kCUDA : torch::kCPU;
  if (name == "cpu") return torch::kCPU;
  if (name == "cuda") {
    if (!torch::cuda::is_available())
      throw Error(ErrorKind::Unsupported,
                  "device cuda: this LibTorch build has no CUDA or no GPU is visible");
    return torch::kCUDA;
  }
  throw_bad_argument(fmt::format("device '{}': expected cpu or cuda", name));
}

}  // namespace choreo
