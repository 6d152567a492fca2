// Data-parallel training on c10d/Gloo with two ranks as two threads on loopback: the averaged
// gradients reproduce single-process large-batch training, a missing or dead rank is an error
// (not a hang), and the per-epoch shards partition the windows.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <map>
#include <set>
#include <thread>

#include "motion/error.h"
#include "train/distributed.h"

namespace choreo {
namespace {

// An ephemeral port the kernel just handed out (closed again; a tiny reuse race is acceptable).
int free_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

DistributedOptions loopback(int world, int rank, int port, int timeout_ms = 20000) {
  DistributedOptions o;
  o.world_size = world;
  o.rank = rank;
  o.master_addr = "127.0.0.1";
  o.master_port = port;
  o.timeout = std::chrono::milliseconds(timeout_ms);
  return o;
}

// Runs fn(rank) on `world` threads; returns each rank's exception text ("" when it succeeded).
std::vector<std::string> run_ranks(int world, const std::function<void(int)>& fn) {
  std::vector<std::string> errors(world);
  std::vector<std::thread> threads;
  for (int r = 0; r < world; ++r)
    threads.emplace_back([&, r] {
      try {
        fn(r);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  return errors;
}

// A tiny MLP with deterministic weights, identical on every rank without any RNG.
torch::nn::Sequential tiny_model() {
  torch::nn::Sequential m(torch::nn::Linear(4, 8), torch::nn::Tanh(), torch::nn::Linear(8, 2));
  torch::NoGradGuard g;
  int k = 0;
  for (auto& p : m->parameters()) {
    p.copy_(torch::sin(torch::arange(p.numel(), torch::kFloat) * 0.7 + k).view(p.sizes()) * 0.5);
    ++k;
  }
  return m;
}

torch::Tensor batch_x() { return torch::cos(torch::arange(32, torch::kFloat) * 0.3).view({8, 4}); }
torch::Tensor batch_y() { return torch::sin(torch::arange(16, torch::kFloat) * 0.5).view({8, 2}); }

constexpr int kSteps = 6;

std::vector<torch::Tensor> snapshot(torch::nn::Sequential& m) {
  std::vector<torch::Tensor> out;
  for (auto& p : m->parameters()) out.push_back(p.detach().clone());
  return out;
}

TEST(Distributed, TwoRanksMatchOneProcessWithDoubleBatch) {
  // One process, batch 8.
  auto single = tiny_model();
  torch::optim::SGD sgd(single->parameters(), torch::optim::SGDOptions(0.1).momentum(0.9));
  for (int s = 0; s < kSteps; ++s) {
    sgd.zero_grad();
    torch::mse_loss(single->forward(batch_x()), batch_y()).backward();
    sgd.step();
  }
  auto expected = snapshot(single);
  auto init_model = tiny_model();
  auto initial = snapshot(init_model);

  // Two ranks, batch 4 each (rank r takes rows 4r..4r+3); tiny buckets so several are exercised.
  const int port = free_port();
  std::vector<std::vector<torch::Tensor>> finals(2);
  std::vector<size_t> buckets(2);
  auto errors = run_ranks(2, [&](int rank) {
    ProcessGroup pg(loopback(2, rank, port));
    auto m = tiny_model();
    auto params = m->parameters();
    GradientAverager avg(pg, params, /*bucket_bytes=*/64);
    buckets[rank] = avg.bucket_count();
    torch::optim::SGD opt(params, torch::optim::SGDOptions(0.1).momentum(0.9));
    auto x = batch_x().narrow(0, 4 * rank, 4), y = batch_y().narrow(0, 4 * rank, 4);
    for (int s = 0; s < kSteps; ++s) {
      opt.zero_grad();
      torch::mse_loss(m->forward(x), y).backward();
      avg.average();
      opt.step();
    }
    finals[rank] = snapshot(m);
  });
  ASSERT_EQ(errors[0], "");
  ASSERT_EQ(errors[1], "");
  EXPECT_GT(buckets[0], 1u);
  ASSERT_EQ(finals[0].size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_TRUE(torch::allclose(finals[0][i], expected[i], 1e-5, 1e-6)) << "parameter " << i;
    EXPECT_TRUE(torch::equal(finals[0][i], finals[1][i])) << "ranks diverged at parameter " << i;
    // Guard against a vacuous pass: training actually moved the weights.
    EXPECT_FALSE(torch::allclose(expected[i], initial[i], 1e-4, 1e-4)) << "parameter " << i;
  }
}

TEST(Distributed, BroadcastGivesEveryRankRootsValues) {
  const int port = free_port();
  std::vector<torch::Tensor> got(2);
  auto errors = run_ranks(2, [&](int rank) {
    ProcessGroup pg(loopback(2, rank, port));
    std::vector<torch::Tensor> t{torch::full({3}, float(rank + 7))};
    pg.broadcast(t, 0);
    got[rank] = t[0];
  });
  ASSERT_EQ(errors[0], "");
  ASSERT_EQ(errors[1], "");
  EXPECT_TRUE(torch::equal(got[1], torch::full({3}, 7.0f)));
}

TEST(Distributed, RankThatNeverJoinsIsAnErrorNotAHang) {
  const int port = free_port();
  try {
    ProcessGroup pg(loopback(2, 0, port, 1500));
    FAIL() << "rendezvous succeeded without rank 1";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    std::string msg = e.what();
    EXPECT_EQ(msg, "tcp://127.0.0.1:" + std::to_string(port) +
                       ": rank 0/2: rendezvous failed: only 1 of 2 ranks joined within 1500 ms")
        << msg;
  }
}

TEST(Distributed, MasterThatNeverStartsIsAnErrorNotAHang) {
  const int port = free_port();
  try {
    ProcessGroup pg(loopback(2, 1, port, 1500));
    FAIL() << "rendezvous succeeded without rank 0";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("rank 1/2: rendezvous (TCPStore) failed within 1500 ms"), std::string::npos)
        << msg;
  }
}

TEST(Distributed, RankThatDiesMidRunIsAnError) {
  const int port = free_port();
  auto errors = run_ranks(2, [&](int rank) {
    ProcessGroup pg(loopback(2, rank, port, 3000));
    pg.barrier();
    if (rank == 1) return;  // leaves: its process group and sockets are destroyed
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::vector<torch::Tensor> t{torch::ones({16})};
    pg.allreduce_sum(t);
  });
  EXPECT_EQ(errors[1], "");
  EXPECT_NE(errors[0].find("rank 0/2: all-reduce failed"), std::string::npos) << errors[0];
}

TEST(Distributed, FlagsWinOverEnvironment) {
  std::map<std::string, std::string> env{{"WORLD_SIZE", "4"},   {"RANK", "3"},
                                         {"LOCAL_RANK", "1"},   {"MASTER_ADDR", "node7"},
                                         {"MASTER_PORT", "1234"}};
  EnvLookup lookup = [&](const char* n) -> const char* {
    auto it = env.find(n);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  DistributedOptions o = resolve_distributed_options({}, lookup);
  EXPECT_EQ(o.world_size, 4);
  EXPECT_EQ(o.rank, 3);
  EXPECT_EQ(o.local_rank, 1);
  EXPECT_EQ(o.master_addr, "node7");
  EXPECT_EQ(o.master_port, 1234);

  DistributedFlags f;
  f.world_size = 2;
  f.rank = 1;
  f.master = "10.0.0.1:29501";
  o = resolve_distributed_options(f, lookup);
  EXPECT_EQ(o.world_size, 2);
  EXPECT_EQ(o.rank, 1);
  EXPECT_EQ(o.master_addr, "10.0.0.1");
  EXPECT_EQ(o.master_port, 29501);

  o = resolve_distributed_options({}, [](const char*) -> const char* { return nullptr; });
  EXPECT_FALSE(o.enabled());
  EXPECT_EQ(o.master_port, 29500);
}

TEST(Distributed, BadSettingsNameTheFlagOrVariable) {
  auto msg = [](const DistributedFlags& f, std::map<std::string, std::string> env) {
    try {
      resolve_distributed_options(f, [&](const char* n) -> const char* {
        auto it = env.find(n);
        return it == env.end() ? nullptr : it->second.c_str();
      });
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(msg({}, {{"WORLD_SIZE", "two"}}),
            "WORLD_SIZE: expected an integer in [1, 1048576], got 'two'");
  EXPECT_EQ(msg({}, {{"MASTER_PORT", "70000"}}),
            "MASTER_PORT: expected an integer in [1, 65535], got '70000'");
  DistributedFlags f;
  f.master = "nodeport";
  EXPECT_EQ(msg(f, {}), "master: expected HOST:PORT, got 'nodeport'");
  f.master = "node:x1";
  EXPECT_EQ(msg(f, {}), "master port: expected an integer in [1, 65535], got 'x1'");
  DistributedFlags zero;
  zero.world_size = 0;  // the library names the key; `choreo train` names its flag
  EXPECT_EQ(msg(zero, {}), "world_size: expected an integer >= 1, got 0");
  DistributedFlags g;
  g.world_size = 2;
  g.rank = 2;
  EXPECT_EQ(msg(g, {}),
            "rank 2 is out of range for world size 2 (expected 0 <= rank < world size)");
}

TEST(Distributed, ShardsPartitionTheEpochDeterministically) {
  const size_t count = 103;
  std::set<size_t> seen;
  for (int r = 0; r < 3; ++r) {
    auto s = shard_windows(count, 42, 5, r, 3);
    EXPECT_EQ(s.size(), 34u);  // 103 / 3, the tail dropped so every rank steps equally
    EXPECT_EQ(s, shard_windows(count, 42, 5, r, 3));
    for (size_t i : s) {
      EXPECT_LT(i, count);
      EXPECT_TRUE(seen.insert(i).second) << "window " << i << " given to two ranks";
    }
  }
  EXPECT_EQ(seen.size(), 102u);
  EXPECT_NE(shard_windows(count, 42, 5, 0, 3), shard_windows(count, 42, 6, 0, 3));
  // One rank gets the whole permutation.
  auto all = shard_windows(count, 42, 5, 0, 1);
  EXPECT_EQ(std::set<size_t>(all.begin(), all.end()).size(), count);
}

}  // namespace
}  // namespace choreo
