// LstmVaeDecoder (models/lstm_decode.h) against the module it copies: SeqVaeImpl::decode.
#include <gtest/gtest.h>

#include "generate_test_models.h"
#include "models/lstm_decode.h"
#include "models/model.h"
#include "models/model_impl.h"
#include "motion/error.h"

namespace choreo {
namespace {

SeqVaeOptions tiny_options(bool time_input) {
  SeqVaeOptions o;
  o.seq_len = 12;
  o.layers = 3;
  o.hidden = 7;
  o.dense = 5;
  o.latent = 4;
  o.time_input = time_input;
  o.bf16 = false;  // the module's own fp32 LSTM is the reference (bf16 would round its products)
  return o;
}

// Random (untrained) weights are as good a check as trained ones, and biases far from zero make
// a dropped bias or a swapped gate visible.
void expect_same_decoding(bool time_input, int64_t batch, int64_t length) {
  torch::manual_seed(7);
  SeqVae vae(/*dims=*/6, tiny_options(time_input));
  vae->eval();
  torch::NoGradGuard no_grad;
  for (auto& p : vae->parameters()) p.uniform_(-0.8, 0.8);
  LstmVaeDecoder fast(*vae);
  const torch::Tensor z = 2 * torch::randn({batch, 4});
  const torch::Tensor want = vae->decode(z, length);  // (B, L, D)
  const torch::Tensor got = fast.decode(z, length);
  ASSERT_EQ(got.sizes(), want.sizes());
  EXPECT_TRUE(torch::allclose(got, want, /*rtol=*/1e-4, /*atol=*/1e-6))
      << "largest difference " << (got - want).abs().max().item<float>();
  // The decoding depends on z: equal outputs for different z would mean z went nowhere.
  EXPECT_GT((fast.decode(z + 1, length) - got).abs().max().item<float>(), 1e-3);
}

TEST(LstmVaeDecoder, EqualsTheModuleAtBatchOne) { expect_same_decoding(/*time_input=*/false, 1, 12); }
TEST(LstmVaeDecoder, EqualsTheModuleWithTheClockInput) { expect_same_decoding(/*time_input=*/true, 1, 12); }
TEST(LstmVaeDecoder, EqualsTheModuleForABatch) {
  expect_same_decoding(/*time_input=*/false, 3, 12);
  expect_same_decoding(/*time_input=*/true, 3, 12);
}
TEST(LstmVaeDecoder, EqualsTheModuleForAnotherLength) { expect_same_decoding(/*time_input=*/true, 2, 5); }

TEST(LstmVaeDecoder, RefusesTheConvDecoder) {
  SeqVaeOptions o = tiny_options(true);
  o.arch = "conv";
  o.seq_len = 16;
  SeqVae vae(/*dims=*/6, o);
  try {
    LstmVaeDecoder fast(*vae);
    FAIL() << "a conv VAE was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
  }
}

// Model::decode_phrase goes through the fast decoder; what it returns is still the module's.
// (The quick preset's VAE, test::tiny_model, is a conv one.)
TEST(LstmVaeDecoder, ModelDecodePhraseIsTheModulesDecoding) {
  CHOREO_REQUIRE_SHARED_DATA();
  TrainRequest req;
  req.options = preset_options(Family::SeqVae, "quick");
  SeqVaeOptions& v = req.options.seq_vae;
  v.arch = "lstm";
  v.seq_len = 16, v.layers = 2, v.hidden = 16, v.dense = 8, v.latent = 4, v.batch = 4;
  v.bf16 = false;  // the module decodes in fp32, as the fast decoder does
  req.options.common.steps = 4;  // trained a little: the weights are a file's, not an init's
  req.options.common.checkpoint_every = 4;
  req.options.common.max_val_windows = 4;
  req.data = {test::mariel_file()};
  req.out = test::scratch_dir("lstm-decode") + "/vae.choreo";
  req.threads = 1;
  req.write_metrics = false;
  req.device = "cpu";
  train_model(req);
  const Model vae = Model::load(req.out, "cpu");
  const int count = 3, Z = vae.latent(), l = vae.seq_len();
  torch::manual_seed(3);
  const torch::Tensor z = torch::randn({count, Z});
  const std::vector<float> zv(z.data_ptr<float>(), z.data_ptr<float>() + z.numel());
  const std::vector<float> got = vae.decode_phrase(zv.data(), count);
  torch::NoGradGuard no_grad;
  const torch::Tensor want = ModelInternals::of(vae).net.seq_vae->decode(z, l).contiguous();  // (B, l, D)
  ASSERT_EQ(got.size(), size_t(want.numel()));
  const float* w = want.data_ptr<float>();
  for (size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], w[i], 1e-4 * (1 + std::abs(w[i]))) << i;
}

}  // namespace
}  // namespace choreo
