// c10d glue: TCPStore rendezvous + ProcessGroupGloo collectives, wrapped so that every failure is
// a choreo::Error that names the master address and what went wrong.
//
// Debian's LibTorch 1.13 ships ProcessGroupGloo in libtorch_cpu.so, but its header is guarded by
// USE_C10D_GLOO (normally set by PyTorch's own CMake); we set it here, before the include.
#ifndef USE_C10D_GLOO
#define USE_C10D_GLOO 1
#endif

#include "train/distributed.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <charconv>
#include <cstdlib>
#include <random>
#include <thread>

#include "motion/error.h"

namespace choreo {
namespace {

// Strict integer parse: the whole string must be a number in [lo, hi].
int parse_int(const std::string& text, const std::string& what, int lo, int hi) {
  int value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < lo || value > hi)
    throw_bad_argument(what + ": expected an integer in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], got '" + text + "'");
  return value;
}

}  // namespace

EnvLookup process_environment() {
  return [](const char* name) -> const char* { return std::getenv(name); };
}

DistributedOptions resolve_distributed_options(const DistributedFlags& flags,
                                               const EnvLookup& env) {
  DistributedOptions o;
  auto var = [&](const char* name) -> std::string {
    const char* v = env ? env(name) : nullptr;
    return v ? std::string(v) : std::string();
  };
  constexpr int kMaxWorld = 1 << 20;
  if (std::string v = var("WORLD_SIZE"); !v.empty())
    o.world_size = parse_int(v, "WORLD_SIZE", 1, kMaxWorld);
  if (std::string v = var("RANK"); !v.empty()) o.rank = parse_int(v, "RANK", 0, kMaxWorld);
  if (std::string v = var("LOCAL_RANK"); !v.empty())
    o.local_rank = parse_int(v, "LOCAL_RANK", 0, kMaxWorld);
  if (std::string v = var("MASTER_ADDR"); !v.empty()) o.master_addr = v;
  if (std::string v = var("MASTER_PORT"); !v.empty())
    o.master_port = parse_int(v, "MASTER_PORT", 1, 65535);
  if (std::string v = var("CHOREO_DIST_TIMEOUT"); !v.empty())
    o.timeout = std::chrono::seconds(parse_int(v, "CHOREO_DIST_TIMEOUT", 1, 86400));

  if (flags.world_size >= 0) {
    if (flags.world_size < 1)
      throw_bad_argument("world_size: expected an integer >= 1, got " +
                         std::to_string(flags.world_size));
    o.world_size = flags.world_size;
  }
  if (flags.rank >= 0) o.rank = flags.rank;
  if (flags.local_rank >= 0) o.local_rank = flags.local_rank;
  if (!flags.master.empty()) {
    size_t colon = flags.master.rfind(':');
    if (colon == std::string::npos || colon == 0)
      throw_bad_argument("master: expected HOST:PORT, got '" + flags.master + "'");
    o.master_addr = flags.master.substr(0, colon);
    o.master_port = parse_int(flags.master.substr(colon + 1), "master port", 1, 65535);
  }
  if (flags.timeout_s > 0)
    o.timeout = std::chrono::milliseconds(static_cast<long long>(flags.timeout_s * 1000.0));
  if (o.rank >= o.world_size)
    throw_bad_argument("rank " + std::to_string(o.rank) + " is out of range for world size " +
                       std::to_string(o.world_size) + " (expected 0 <= rank < world size)");
  return o;
}

std::string distributed_backend_name() {
#ifdef CHOREO_WITH_NCCL
  if (torch::cuda::is_available()) return "nccl";
#endif
  return "gloo";
}

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;
};

void ProcessGroup::fail(const std::string& what, const std::exception& e) const {
  std::string detail = e.what();
  // c10::Error appends a C++ backtrace; the first line is the message a user needs.
  if (size_t nl = detail.find('\n'); nl != std::string::npos) detail.resize(nl);
  throw_io("tcp://" + options_.master_addr + ":" + std::to_string(options_.master_port),
           "rank " + std::to_string(options_.rank) + "/" + std::to_string(options_.world_size) +
               ": " + what + " failed within " + std::to_string(options_.timeout.count()) +
               " ms (a rank died or never joined?): " + detail);
}

ProcessGroup::ProcessGroup(const DistributedOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  if (options_.rank < 0 || options_.rank >= options_.world_size)
    throw_bad_argument("rank " + std::to_string(options_.rank) +
                       " is out of range for world size " + std::to_string(options_.world_size));
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(options_.master_port);
    so.isServer = options_.rank == 0;
    so.numWorkers = static_cast<size_t>(options_.world_size);
    // We count arrivals ourselves below: TCPStore's own wait says nothing about who is missing.
    so.waitWorkers = false;
    so.timeout = options_.timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(options_.master_addr, so);
  } catch (const std::exception& e) {
    fail("rendezvous (TCPStore)", e);
  }
  wait_for_all_ranks();
  try {
    auto go = c10d::ProcessGroupGloo::Options::create(options_.timeout);
    // The device binds to the address this host uses for the master: loopback for a local run,
    // the interface that routes to the master on a cluster.
    const char* iface = std::getenv("GLOO_SOCKET_IFNAME");
    if (iface && *iface)
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(iface));
    else if (options_.master_addr == "127.0.0.1" || options_.master_addr == "localhost")
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      go->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    go->threads = 2;
    impl_->gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, options_.rank,
                                                              options_.world_size, go);
  } catch (const std::exception& e) {
    fail("connecting the Gloo process group", e);
  }
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::wait_for_all_ranks() {
  const std::string key = "choreo/joined";
  const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
  int64_t joined = 0;
  try {
    joined = impl_->store->add(key, 1);
    while (joined < options_.world_size && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      joined = impl_->store->add(key, 0);
    }
  } catch (const std::exception& e) {
    fail("rendezvous (TCPStore)", e);
  }
  if (joined < options_.world_size)
    throw_io("tcp://" + options_.master_addr + ":" + std::to_string(options_.master_port),
             "rank " + std::to_string(options_.rank) + "/" + std::to_string(options_.world_size) +
                 ": rendezvous failed: only " + std::to_string(joined) + " of " +
                 std::to_string(options_.world_size) + " ranks joined within " +
                 std::to_string(options_.timeout.count()) + " ms");
}

void ProcessGroup::allreduce_sum(std::vector<torch::Tensor>& tensors) {
  if (tensors.empty()) return;
  try {
    c10d::AllreduceOptions ao;
    ao.reduceOp = c10d::ReduceOp::SUM;
    ao.timeout = options_.timeout;
    impl_->gloo->allreduce(tensors, ao)->wait(options_.timeout);
  } catch (const std::exception& e) {
    fail("all-reduce", e);
  }
}

void ProcessGroup::broadcast(std::vector<torch::Tensor>& tensors, int root) {
  try {
    for (auto& t : tensors) {
      // Gloo wants contiguous CPU tensors; parameters are, but a view may not be.
      torch::Tensor buf = t.is_contiguous() ? t : t.contiguous();
      std::vector<torch::Tensor> one{buf};
      c10d::BroadcastOptions bo;
      bo.rootRank = root;
      bo.timeout = options_.timeout;
      impl_->gloo->broadcast(one, bo)->wait(options_.timeout);
      if (!buf.is_same(t)) t.copy_(buf);
    }
  } catch (const std::exception& e) {
    fail("broadcast", e);
  }
}

void ProcessGroup::barrier() {
  try {
    c10d::BarrierOptions bo;
    bo.timeout = options_.timeout;
    impl_->gloo->barrier(bo)->wait(options_.timeout);
  } catch (const std::exception& e) {
    fail("barrier", e);
  }
}

GradientAverager::GradientAverager(ProcessGroup& group, std::vector<torch::Tensor> parameters,
                                   size_t bucket_bytes)
    : group_(group), parameters_(std::move(parameters)) {
  // Consecutive parameters of one dtype share a bucket until it would exceed bucket_bytes.
  size_t filled = 0;
  for (size_t i = 0; i < parameters_.size(); ++i) {
    const auto& p = parameters_[i];
    size_t bytes = size_t(p.numel()) * p.element_size();
    bytes_per_step_ += bytes;
    bool new_bucket = buckets_.empty() || (filled > 0 && filled + bytes > bucket_bytes) ||
                      parameters_[buckets_.back().front()].scalar_type() != p.scalar_type();
    if (new_bucket) {
      buckets_.emplace_back();
      filled = 0;
    }
    buckets_.back().push_back(i);
    filled += bytes;
  }
}

void GradientAverager::average() {
  if (group_.world_size() <= 1) return;
  torch::NoGradGuard no_grad;
  const double inv = 1.0 / group_.world_size();
  std::vector<torch::Tensor> flats;
  flats.reserve(buckets_.size());
  for (const auto& bucket : buckets_) {
    std::vector<torch::Tensor> pieces;
    pieces.reserve(bucket.size());
    for (size_t i : bucket) {
      auto& p = parameters_[i];
      torch::Tensor g = p.grad();
      pieces.push_back(g.defined() ? g.reshape({-1}).to(torch::kCPU)
                                   : torch::zeros({p.numel()}, p.options().device(torch::kCPU)));
    }
    flats.push_back(torch::cat(pieces));  // (sum of numel,)
  }
  // One call per bucket; Gloo reduces them in order on its worker threads.
  for (auto& flat : flats) {
    std::vector<torch::Tensor> one{flat};
    group_.allreduce_sum(one);
  }
  for (size_t b = 0; b < buckets_.size(); ++b) {
    flats[b].mul_(inv);
    int64_t offset = 0;
    for (size_t i : buckets_[b]) {
      auto& p = parameters_[i];
      torch::Tensor avg = flats[b].narrow(0, offset, p.numel()).view(p.sizes());
      offset += p.numel();
      if (p.grad().defined())
        p.mutable_grad().copy_(avg);
      else
        p.mutable_grad() = avg.to(p.device()).clone();
    }
  }
}

std::vector<size_t> shard_windows(size_t count, uint64_t seed, int epoch, int rank,
                                  int world_size) {
  if (world_size < 1 || rank < 0 || rank >= world_size)
    throw_bad_argument("shard_windows: expected 0 <= rank < world size, got rank " +
                       std::to_string(rank) + " of " + std::to_string(world_size));
  std::vector<size_t> perm(count);
  for (size_t i = 0; i < count; ++i) perm[i] = i;
  // mt19937_64 is specified bit-for-bit by the standard; std::shuffle and the distributions are
  // not, so ranks built with different standard libraries still agree on this permutation.
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(epoch) + 1);
  for (size_t i = count; i > 1; --i) {
    uint64_t bound = i, limit = UINT64_MAX - UINT64_MAX % bound, r;
    do r = rng(); while (r >= limit);  // rejection: no modulo bias
    std::swap(perm[i - 1], perm[r % bound]);
  }
  size_t per_rank = count / size_t(world_size);
  std::vector<size_t> mine;
  mine.reserve(per_rank);
  for (size_t k = 0; k < per_rank; ++k) mine.push_back(perm[k * size_t(world_size) + size_t(rank)]);
  return mine;
}

}  // namespace choreo
