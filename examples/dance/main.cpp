// The walkthrough of <choreo/choreo.h>: read a take, train a tiny RNN on it, load the model
// file, continue the take, write the result.
//   dance OUT_DIR [TAKE]     (no TAKE: a synthetic one is written to OUT_DIR/take.npy first)
#include <choreo/choreo.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

// 8 points on a swaying, breathing ring, 30 fps: enough structure for an RNN to fit.
choreo::Motion synthetic_take(int frames) {
  const int points = 8;
  choreo::Motion m(frames, points, 30.0f);
  for (int f = 0; f < frames; ++f)
    for (int p = 0; p < points; ++p) {
      const double t = f / 30.0, a = 2 * M_PI * p / points;
      float* v = m.at(f, p);
      v[0] = float(0.3 * std::cos(a) + 0.1 * std::sin(2 * M_PI * 0.5 * t));
      v[1] = float(1.0 + 0.5 * p / points + 0.05 * std::sin(2 * M_PI * 1.3 * t + a));
      v[2] = float(0.3 * std::sin(a) * (1 + 0.2 * std::sin(2 * M_PI * 0.7 * t)));
    }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [TAKE]\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  try {
    std::filesystem::create_directories(out);
    std::string take_path = argc > 2 ? argv[2] : (out / "take.npy").string();
    if (argc <= 2) choreo::write_motion(take_path, synthetic_take(300));

    // 1. Motion in.
    const choreo::Motion take = choreo::read_motion(take_path);
    std::printf("read %s: %d frames of %d points at %g fps\n", take_path.c_str(), take.frames,
                take.points, take.fps);

    // 2. Train: the quick preset, made tiny so that it finishes in seconds.
    choreo::TrainRequest req;
    req.options = choreo::preset_options(choreo::Family::Rnn, "quick");
    choreo::apply_settings(req.options,
                           {{"layers", 1}, {"hidden", 16}, {"lookback", 8}, {"chunk", 16},
                            {"mixtures", 2}, {"steps", 20}, {"checkpoint-every", 10}},
                           "example");
    req.data = {take_path};
    req.out = (out / "tiny.rnn.choreo").string();
    req.threads = 1;
    req.write_metrics = false;
    const choreo::TrainResult trained = choreo::train_model(req);
    std::printf("trained %s: %lld steps, loss %.4g\n", req.out.c_str(), trained.steps,
                trained.final_loss);

    // 3. Load the model file.
    const choreo::Model rnn = choreo::Model::load(req.out, "cpu");
    std::printf("loaded a %s model of %d points (lookback %d, %d seed frames stored)\n",
                choreo::to_string(rnn.family()), rnn.points(), rnn.lookback(),
                rnn.meta().seed_rows);

    // 4. Continue the take after its first lookback frames.
    choreo::RnnGenerateOptions g;
    g.frames = 60;
    g.seed = 1;
    const choreo::RnnGenerated more = choreo::generate_rnn(rnn, &take, /*prompt_start=*/0, g);

    // 5. Write it, and read it back to show it is a take like any other.
    const std::string written = (out / "continued.npy").string();
    choreo::write_motion(written, more.takes.at(0));
    const choreo::Motion back = choreo::read_motion(written);
    std::printf("wrote %s: %d frames of %d points, continuing the %s\n", written.c_str(),
                back.frames, back.points, more.context.c_str());
    return 0;
  } catch (const choreo::Error& e) {
    std::fprintf(stderr, "dance: %s\n", e.what());
    return 1;
  }
}
