// choreo-distributed-bench: data-parallel throughput of 1 vs 2 ranks (threads on loopback, Gloo)
// and the gradient volume each step all-reduces. Not a test: nothing is asserted. On a 2-core
// machine 2 ranks can at best match one process using both cores; the point is the overhead.
//
//   choreo-distributed-bench [steps=40] [hidden=512] [batch_per_rank=64]
#include <torch/torch.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "train/distributed.h"

namespace {

int free_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

torch::nn::Sequential make_model(int hidden) {
  torch::manual_seed(1);
  return torch::nn::Sequential(torch::nn::Linear(64, hidden), torch::nn::Tanh(),
                               torch::nn::Linear(hidden, hidden), torch::nn::Tanh(),
                               torch::nn::Linear(hidden, 64));
}

struct Result {
  double seconds = 0, comm_seconds = 0;
  size_t bytes = 0, buckets = 0;
};

// One rank's loop; world 1 runs without a process group.
Result run_rank(int world, int rank, int port, int steps, int hidden, int batch) {
  auto model = make_model(hidden);
  auto params = model->parameters();
  torch::optim::SGD opt(params, torch::optim::SGDOptions(0.01));
  std::unique_ptr<choreo::ProcessGroup> pg;
  std::unique_ptr<choreo::GradientAverager> avg;
  if (world > 1) {
    choreo::DistributedOptions o;
    o.world_size = world;
    o.rank = rank;
    o.master_port = port;
    o.timeout = std::chrono::seconds(60);
    pg = std::make_unique<choreo::ProcessGroup>(o);
    avg = std::make_unique<choreo::GradientAverager>(*pg, params);
    pg->barrier();
  }
  auto x = torch::randn({batch, 64}), y = torch::randn({batch, 64});
  Result r;
  auto t0 = std::chrono::steady_clock::now();
  const int kWarmup = 5;  // allocator and Gloo buffers warm up before timing
  for (int s = -kWarmup; s < steps; ++s) {
    if (s == 0) {
      t0 = std::chrono::steady_clock::now();
      r.comm_seconds = 0;
    }
    opt.zero_grad();
    torch::mse_loss(model->forward(x), y).backward();
    if (avg) {
      auto c0 = std::chrono::steady_clock::now();
      avg->average();
      r.comm_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    }
    opt.step();
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (avg) {
    r.bytes = avg->bytes_per_step();
    r.buckets = avg->bucket_count();
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = argc > 1 ? std::atoi(argv[1]) : 40;
  int hidden = argc > 2 ? std::atoi(argv[2]) : 512;
  int batch = argc > 3 ? std::atoi(argv[3]) : 64;
  int cores = int(std::thread::hardware_concurrency());

  // Baselines: one process with one thread, and with all cores.
  for (int threads : {1, cores}) {
    torch::set_num_threads(threads);
    Result one = run_rank(1, 0, 0, steps, hidden, batch);
    std::printf("world 1 (%d torch threads): %.1f samples/s  (%.2f s for %d steps of batch %d)\n",
                threads, steps * batch / one.seconds, one.seconds, steps, batch);
  }

  // Two ranks as threads, each with half the cores (at least one).
  torch::set_num_threads(std::max(1, cores / 2));
  int port = free_port();
  Result rs[2];
  std::thread t1([&] { rs[1] = run_rank(2, 1, port, steps, hidden, batch); });
  rs[0] = run_rank(2, 0, port, steps, hidden, batch);
  t1.join();
  double secs = std::max(rs[0].seconds, rs[1].seconds);
  std::printf("world 2 (%d torch threads each): %.1f samples/s  (%.2f s, all-reduce %.0f%% of it)\n",
              std::max(1, cores / 2), 2.0 * steps * batch / secs, secs,
              100.0 * rs[0].comm_seconds / rs[0].seconds);
  std::printf("gradient payload per step per rank: %.2f MB in %zu bucket(s); ring all-reduce "
              "sends ~2(N-1)/N x payload = %.2f MB per rank per step\n",
              rs[0].bytes / 1e6, rs[0].buckets, rs[0].bytes / 1e6);
  return 0;
}
