// Presets, the settings table (flat keys shared by CLI flags, --config files and the studio;
// their ranges and help), and the JSON stored in model files.
#include "models/options.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <variant>

#include "models/setting_switches.h"
#include "motion/error.h"

namespace choreo {

const char* to_string(RnnMode mode) {
  return mode == RnnMode::Windows ? "windows" : "teacher-forced";
}

RnnMode parse_rnn_mode(const std::string& text) {
  if (text == "windows") return RnnMode::Windows;
  if (text == "teacher-forced") return RnnMode::TeacherForced;
  throw_bad_argument(fmt::format("unknown RNN mode '{}': expected windows or teacher-forced", text));
}

namespace {

// Where a setting lives in ModelOptions.
using Member =
    std::variant<int*, long long*, unsigned long long*, double*, bool*, std::string*, RnnMode*>;
using Bind = Member (*)(ModelOptions&);
constexpr double kAny = std::numeric_limits<double>::infinity();
constexpr Family kRnn = Family::Rnn, kAe = Family::PoseAe, kVae = Family::SeqVae;

// A member of ModelOptions and the object of the model file that holds it: "rnn", "pose_ae",
// "seq_vae" or "common", ModelOptions' member of that name.
struct Field {
  const char* group;
  Bind bind;
};

// A `choreo train` flag of its own that sets a boolean setting to true or to false.
struct Switch {
  const char* flag = "";  // without "--"; "" = no such flag
  const char* help = "";  // "" = the setting's help
};

struct Setting {
  const char* key;
  std::vector<Family> families;  // a key set per family has one row per member
  Field member;
  double min = -kAny, max = kAny;  // checked by validate() for numbers
  const char* help = "";           // the first row of a key carries it
  const char* choices = "";        // Text: the allowed values, space-separated ("" = any)
  Switch on, off;                  // Bool: the flags that turn it on and off
  // The model file stores it in member.group under this key; "" = the key, '-' written '_'.
  const char* file_key = "";
  // The first options schema whose files all store it (kOptionsSchema): a file of an older
  // schema may lack it, and was then trained with `old` (see `added`).
  int since = 1;
  nlohmann::json old;
};

// A boolean row: its default is the options struct's; `choreo train` spells it as the switches
// `on` and `off` (a setting has one or both).
Setting toggle(const char* key, std::vector<Family> families, Field member, const char* help,
               Switch on, Switch off) {
  return {key, std::move(families), member, -kAny, kAny, help, "", on, off};
}

// A setting that model files of a schema before `since` may lack: a file without it was trained
// with `old`, which is what it reads as. Keys added from choreo 0.1 to 0.2.1, before the schema
// was stored, are all `added(2, ...)`; a key added later takes the schema it bumps to.
Setting added(int since, nlohmann::json old, Setting row) {
  row.since = since;
  row.old = std::move(old);
  return row;
}

// A setting that the model file stores under another name than its key.
Setting stored_as(const char* file_key, Setting row) {
  row.file_key = file_key;
  return row;
}

#define CHOREO_MEMBER(group, member) \
  Field { #group, [](ModelOptions& o) -> Member { return &o.group.member; } }

// The one table, one setting per line. Rows of a key appear together; --help lists keys in this
// order. The model file stores every row (file_fields); an `added` row says what the files that
// lack it were trained with.
const std::vector<Setting>& table() {
  // clang-format off
  static const std::vector<Setting> rows = {
      {"layers", {kRnn}, CHOREO_MEMBER(rnn, layers), 1, 8, "LSTM layers (rnn, seq-vae) or dense layers per side (pose-ae)"},
      {"layers", {kAe}, CHOREO_MEMBER(pose_ae, layers), 1, 8},
      {"layers", {kVae}, CHOREO_MEMBER(seq_vae, layers), 1, 8},
      {"hidden", {kRnn}, CHOREO_MEMBER(rnn, hidden), 4, 4096, "Units per LSTM / dense layer"},
      {"hidden", {kAe}, CHOREO_MEMBER(pose_ae, hidden), 1, 4096},
      {"hidden", {kVae}, CHOREO_MEMBER(seq_vae, hidden), 4, 4096},
      {"latent", {kAe}, CHOREO_MEMBER(pose_ae, latent), 1, 4096, "Latent dimensions (pose-ae, seq-vae)"},
      {"latent", {kVae}, CHOREO_MEMBER(seq_vae, latent), 1, 4096},
      {"seq-len", {kVae}, CHOREO_MEMBER(seq_vae, seq_len), 2, 4096, "seq-vae: phrase length l in frames"},
      {"lookback", {kRnn}, CHOREO_MEMBER(rnn, lookback), 1, 128, "rnn: context frames m (1-128)"},
      {"predict", {kRnn}, CHOREO_MEMBER(rnn, predict), 1, 4, "rnn: frames proposed at once n (1-4)"},
      {"mixtures", {kRnn}, CHOREO_MEMBER(rnn, mixtures), 1, 64, "rnn: Gaussians K in the MDN"},
      {"pca", {kRnn}, CHOREO_MEMBER(rnn, pca), 0.0, 1.0, "rnn: train in the PCA space keeping this fraction of variance (0 = off)"},
      {"mode", {kRnn}, CHOREO_MEMBER(rnn, mode), -kAny, kAny, "rnn: windows (the paper) or teacher-forced", "windows teacher-forced"},
      {"chunk", {kRnn}, CHOREO_MEMBER(rnn, chunk), 2, 4096, "rnn teacher-forced: timesteps per training sequence"},
      {"dense", {kVae}, CHOREO_MEMBER(seq_vae, dense), 1, 4096, "seq-vae: dense layer width (lstm, conv; conv-grid has none)"},
      {"stride", {kVae}, CHOREO_MEMBER(seq_vae, stride), 1, 1 << 20, "seq-vae: frames between training phrase starts"},
      {"kl-weight", {kVae}, CHOREO_MEMBER(seq_vae, kl_weight), 0, 1e6, "seq-vae: weight of the KL term"},
      {"resolution-mm", {kVae}, CHOREO_MEMBER(seq_vae, resolution_mm), 1e-6, 1e6, "seq-vae: capture resolution that scales the MSE"},
      {"offset-augment", {kAe}, CHOREO_MEMBER(pose_ae, offset_augment), 0, 100, "pose-ae: random horizontal offsets in [0, this) (0 = off)"},
      added(2, 0.0, {"self-feed", {kRnn}, CHOREO_MEMBER(rnn, self_feed), 0.0, 1.0, "rnn: fraction of inputs replaced by the model's own prediction (0-1)"}),
      added(2, "lstm", {"arch", {kVae}, CHOREO_MEMBER(seq_vae, arch), -kAny, kAny, "seq-vae: lstm (the paper), conv (1-D convolutions over time) or conv-grid (convolutions with a latent per eighth of the phrase)", "lstm conv conv-grid"}),
      added(2, 8, {"latent-every", {kVae}, CHOREO_MEMBER(seq_vae, latent_every), 2, 8, "seq-vae conv-grid: frames between the latent grid's times (8, 4 or 2)"}),
      added(2, "mse", stored_as("loss", {"vae-loss", {kVae}, CHOREO_MEMBER(seq_vae, loss), -kAny, kAny, "seq-vae: elbo (default) or mse (the paper's notebook)", "elbo mse"})),
      added(2, "gaussian", stored_as("recon", {"recon-loss", {kVae}, CHOREO_MEMBER(seq_vae, recon), -kAny, kAny, "seq-vae elbo: gaussian (squared error) or distance (each point's distance)", "gaussian distance"})),
      added(2, 0, {"refine-steps", {kVae}, CHOREO_MEMBER(seq_vae, refine_steps), 0, 100000, "seq-vae: gradient steps that refine a phrase's latent after the encoder in eval, vary, the studio and live (0 = the encoder's mean)"}),
      added(2, 15.0, {"recon-mm", {kVae}, CHOREO_MEMBER(seq_vae, recon_mm), 1e-3, 1e4, "seq-vae elbo: the decoder's standard deviation in mm"}),
      added(2, 1.0, {"beta", {kVae}, CHOREO_MEMBER(seq_vae, beta), 0, 1e3, "seq-vae elbo: weight of the KL term after the warm-up"}),
      added(2, 0.25, {"kl-warmup", {kVae}, CHOREO_MEMBER(seq_vae, kl_warmup), 0.0, 1.0, "seq-vae elbo: fraction of the steps over which beta ramps up"}),
      added(2, 1.0, {"time-warp", {kVae}, CHOREO_MEMBER(seq_vae, time_warp), 1.0, 4.0, "seq-vae: training phrases replayed at a random speed in [1/this, this] (1 = off)"}),
      added(2, 0.0, {"weight-decay", {kVae}, CHOREO_MEMBER(seq_vae, weight_decay), 0.0, 1000.0, "seq-vae: decoupled (AdamW) weight decay per unit of lr (0 = off)"}),
      added(2, 0.0, {"dropout", {kVae}, CHOREO_MEMBER(seq_vae, dropout), 0.0, 0.9, "seq-vae conv: dropout of hidden feature maps in training (0 = off)"}),
      added(2, 1.0, {"lr-end", {kVae}, CHOREO_MEMBER(seq_vae, lr_end), 0.0, 1.0, "seq-vae: the learning rate falls along a half cosine to lr * this at the last step (1 = constant)"}),
      added(2, 0.0, {"time-reverse", {kVae}, CHOREO_MEMBER(seq_vae, time_reverse), 0.0, 1.0, "seq-vae: fraction of training phrases played backwards (0 = off)"}),
      added(2, 0.0, {"input-noise-mm", {kVae}, CHOREO_MEMBER(seq_vae, input_noise_mm), 0.0, 1e4, "seq-vae: Gaussian noise (mm) on the encoder's training input; the target stays clean (0 = off)"}),
      added(2, 0.05, {"free-bits", {kVae}, CHOREO_MEMBER(seq_vae, free_bits), 0.0, 10.0, "seq-vae elbo: KL floor per latent unit, nats"}),
      {"lr", {kRnn}, CHOREO_MEMBER(rnn, lr), 1e-12, 10, "Adam learning rate"},
      {"lr", {kAe}, CHOREO_MEMBER(pose_ae, lr), 1e-12, 10},
      {"lr", {kVae}, CHOREO_MEMBER(seq_vae, lr), 1e-12, 10},
      {"batch", {kRnn}, CHOREO_MEMBER(rnn, batch), 1, 1 << 20, "Windows (frames for pose-ae) per step"},
      {"batch", {kAe}, CHOREO_MEMBER(pose_ae, batch), 1, 1 << 20},
      {"batch", {kVae}, CHOREO_MEMBER(seq_vae, batch), 1, 1 << 20},
      // An explicit epoch count also replaces a preset's length in steps (apply_settings).
      {"epochs", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, epochs), 0, 1e6, "Epochs (ignored when --steps is given)"},
      {"steps", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, steps), 0, 1e12, "Total optimizer steps (counted from 0, also when resuming)"},
      {"val-split", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, val_split), 0.0, 0.9, "Fraction of every take (its end) held out for validation"},
      {"checkpoint-every", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, checkpoint_every), 1, 1e9, "Steps between checkpoints and validations"},
      {"seed", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, seed), -kAny, kAny, "Random seed (initial weights, data order, augmentation)"},
      // Switches: each a flag that sets it one way (--no-rotate, --residual), the --config key
      // takes true or false. Where both are given, the later flag here wins (--keep-orientation).
      toggle("per-dim-sigma", {kRnn}, CHOREO_MEMBER(rnn, per_dim_sigma), "rnn: one σ per output dimension", {"per-dim-sigma"}, {}),
      added(2, false, toggle("residual", {kRnn}, CHOREO_MEMBER(rnn, residual), "rnn (experimental): propose each frame as an offset from the last one", {"residual"}, {})),
      added(2, false, toggle("travel", {kRnn}, CHOREO_MEMBER(rnn, travel), "rnn (experimental, with residual): frames keep their place in the room", {"travel", "rnn (experimental, with --residual): frames keep their place in the room, training windows are shifted at random"}, {})),
      added(2, false, toggle("travel-velocity", {kRnn}, CHOREO_MEMBER(rnn, travel_velocity), "rnn: also propose how far the dancer travels each frame, so generated takes move across the floor", {"travel-velocity"}, {"no-travel-velocity", "rnn: centred frames only: generated takes dance on the spot"})),
      added(2, false, toggle("augment", {kAe}, CHOREO_MEMBER(pose_ae, augment), "pose-ae: random rotation and proportion changes", {}, {"no-augment", "pose-ae: no random rotation and proportion changes"})),
      toggle("rotate", {kVae}, CHOREO_MEMBER(seq_vae, rotate), "seq-vae: random rotation about the up axis, one per batch", {}, {"no-rotate", "seq-vae: no random rotation augmentation"}),
      added(2, false, toggle("time-input", {kVae}, CHOREO_MEMBER(seq_vae, time_input), "seq-vae: the decoder also reads where in the phrase it is", {}, {"no-time-input", "seq-vae: the paper's decoder, which reads only z at every step"})),
      added(2, false, toggle("bf16", {kVae}, CHOREO_MEMBER(seq_vae, bf16), "seq-vae lstm: matrix products in bfloat16 on CPUs with AVX512_BF16 or AMX (about 2.5x faster steps)", {}, {"no-bf16", "seq-vae lstm: matrix products in fp32 also where the CPU has bfloat16 instructions"})),
      added(2, false, toggle("mirror", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, mirror), "Train also on left-right mirror images (half the windows; points paired by their Left/Right names)", {"mirror"}, {"no-mirror", "No left-right mirror images in training"})),
      toggle("remove-orientation", {kRnn, kAe, kVae}, CHOREO_MEMBER(common, remove_orientation), "Rotate every frame to face forward before training", {"remove-orientation"}, {"keep-orientation", "Train on frames as they face (the quick seq-vae turns them forward by default)"}),
  };
  // clang-format on
  return rows;
}

bool applies(const Setting& s, Family f) {
  return std::find(s.families.begin(), s.families.end(), f) != s.families.end();
}

SettingType type_of(const Member& m) {
  if (std::holds_alternative<double*>(m)) return SettingType::Real;
  if (std::holds_alternative<bool*>(m)) return SettingType::Bool;
  if (std::holds_alternative<std::string*>(m) || std::holds_alternative<RnnMode*>(m))
    return SettingType::Text;
  return SettingType::Int;
}

// `kind`: BadArgument for a user's settings, BadInput for a model file's.
template <typename T>
T get_as(const nlohmann::json& v, const std::string& what, const std::string& key, ErrorKind kind) {
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception&) {
    throw Error(kind, fmt::format("{}: key '{}': expected {}, got {}", what, key,
                                  std::is_same_v<T, bool>          ? "a boolean"
                                  : std::is_same_v<T, std::string> ? "a string"
                                  : std::is_integral_v<T>          ? "an integer"
                                                                   : "a number",
                                  v.dump()));
  }
}

void set(const Member& member, const nlohmann::json& v, const std::string& what,
         const std::string& key, ErrorKind kind = ErrorKind::BadArgument) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, RnnMode>) {
          const std::string text = get_as<std::string>(v, what, key, kind);
          try {
            *p = parse_rnn_mode(text);
          } catch (const Error& e) {
            throw Error(kind, fmt::format("{}: key '{}': {}", what, key, e.what()));
          }
        } else if constexpr (std::is_same_v<T, int>) {
          *p = int(get_as<long long>(v, what, key, kind));
        } else if constexpr (std::is_same_v<T, unsigned long long>) {
          *p = static_cast<unsigned long long>(get_as<long long>(v, what, key, kind));
        } else {
          *p = get_as<T>(v, what, key, kind);
        }
      },
      member);
}

nlohmann::json value_of(const Member& member) {
  return std::visit(
      [](auto* p) -> nlohmann::json {
        if constexpr (std::is_same_v<std::remove_pointer_t<decltype(p)>, RnnMode>)
          return to_string(*p);
        else
          return *p;
      },
      member);
}

}  // namespace

const std::vector<SettingInfo>& setting_keys() {
  static const std::vector<SettingInfo> keys = [] {
    std::vector<SettingInfo> out;
    ModelOptions probe;
    for (const Setting& s : table()) {
      auto same = [&](const SettingInfo& i) { return i.key == s.key; };
      auto it = std::find_if(out.begin(), out.end(), same);
      if (it == out.end()) {
        out.push_back(
            {s.key, type_of(s.member.bind(probe)), s.families, s.help, s.min, s.max, s.choices});
      } else {
        it->families.insert(it->families.end(), s.families.begin(), s.families.end());
      }
    }
    return out;
  }();
  return keys;
}

const std::vector<SettingSwitch>& setting_switches() {
  static const std::vector<SettingSwitch> switches = [] {
    std::vector<SettingSwitch> out;
    for (const Setting& s : table())
      for (const auto& [sw, value] : {std::pair{s.on, true}, std::pair{s.off, false}})
        if (*sw.flag) out.push_back({sw.flag, s.key, value, *sw.help ? sw.help : s.help});
    return out;
  }();
  return switches;
}

void apply_settings(ModelOptions& o, const nlohmann::json& j, const std::string& what) {
  if (!j.is_object())
    throw_bad_argument(fmt::format("{}: expected a JSON object of settings", what));
  for (const auto& [key, v] : j.items()) {
    if (key == "preset" || key == "family") continue;  // chosen before the settings are applied
    const Setting* row = nullptr;
    bool known = false;
    for (const Setting& s : table()) {
      if (key != s.key) continue;
      known = true;
      if (applies(s, o.family)) row = &s;
    }
    if (!known) throw_bad_argument(fmt::format("{}: unknown setting '{}'", what, key));
    if (!row)
      throw_bad_argument(fmt::format("{}: key '{}' does not apply to a {} model", what, key,
                                     to_string(o.family)));
    set(row->member.bind(o), v, what, key);
    if (key == "epochs") o.common.steps = 0;  // an explicit epoch count replaces a preset's steps
  }
}

namespace {

void check_range(const char* key, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw_bad_argument(fmt::format("{} {} is out of range: expected {} to {}", key, v, lo, hi));
}

}  // namespace

const char* travel_clash(const ModelOptions& o) {
  const LstmMdnOptions& r = o.rnn;
  if (o.family != Family::Rnn || !r.travel_velocity) return nullptr;
  return r.pca > 0                     ? "the steps ride beside point coordinates, not PCA codes"
         : r.travel                    ? "frames that keep their place (--travel) travel already"
         : o.common.remove_orientation ? "the steps are the room's, so the frames keep their facing"
         : !o.common.center            ? "the steps are those of each frame's centre, so frames are centred"
                                       : nullptr;
}

void validate(const ModelOptions& o) {
  ModelOptions copy = o;  // the table binds to mutable members; nothing is written
  for (const Setting& s : table()) {
    if (!applies(s, o.family)) continue;
    const Member m = s.member.bind(copy);
    if (const auto* text = std::get_if<std::string*>(&m); text && *s.choices) {
      const std::string choices = std::string(" ") + s.choices + " ";
      if ((**text).empty() || choices.find(" " + **text + " ") == std::string::npos) {
        std::string list = s.choices;
        list.replace(list.find(' '), 1, " or ");
        throw_bad_argument(fmt::format("{} '{}': expected {}", s.key, **text, list));
      }
      continue;
    }
    if (s.min == -kAny && s.max == kAny) continue;
    std::visit(
        [&](auto* p) {
          using T = std::remove_pointer_t<decltype(p)>;
          if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
            check_range(s.key, double(*p), s.min, s.max);
        },
        m);
  }
  const SeqVaeOptions& v = o.seq_vae;
  if (o.family == Family::SeqVae && v.arch != "lstm" && v.seq_len % 8 != 0)
    throw_bad_argument(fmt::format("seq-len {}: the conv VAE needs a multiple of 8", v.seq_len));
  if (o.family == Family::SeqVae && v.arch == "conv-grid" && v.latent_every != 2 &&
      v.latent_every != 4 && v.latent_every != 8)
    throw_bad_argument(fmt::format("latent-every {}: conv-grid takes 8, 4 or 2", v.latent_every));
  if (o.family == Family::SeqVae && v.arch == "conv-grid" &&
      v.latent % (v.seq_len / v.latent_every) != 0)
    throw_bad_argument(fmt::format(
        "latent {}: conv-grid splits the latent over seq-len / {} = {} times, so it needs a multiple of {}",
        v.latent, v.latent_every, v.seq_len / v.latent_every, v.seq_len / v.latent_every));
}

namespace {

// A preset is a --config file that a name stands for: (key, value) rows applied in this order
// through apply_settings, each to the families it names.
struct PresetRow {
  std::vector<Family> families;
  const char* key;
  nlohmann::json value;
};

const std::vector<PresetRow>& paper_rows() {
  // The paper's architectures exactly; what v2 adds to them is training and generation.
  static const std::vector<PresetRow> rows = {{{kVae}, "time-input", false}};
  return rows;
}

// Sizes that train a usable model on a 2-core CPU in a few minutes.
const std::vector<PresetRow>& quick_rows() {
  static const std::vector<PresetRow> rows = {
      {{kRnn, kVae}, "layers", 2},
      {{kRnn}, "hidden", 128},
      // The pose AE's hidden layers as wide as a 43-joint body's 129 coordinates: at the paper's
      // 64 they were its bottleneck (salsa training and validation loss equal), held-out salsa
      // 12.4 -> 7.2 mm, Bandai-Namco 7.5 -> 6.8 mm (256: 6.9 mm on salsa).
      {{kAe}, "hidden", 128},
      {{kRnn, kAe}, "lr", 1e-3},
      {{kRnn}, "mode", "teacher-forced"},
      {{kVae}, "seq-len", 32},
      {{kVae}, "dense", 128},
      {{kVae}, "latent", 64},
      {{kVae}, "stride", 8},
      // 20 epochs where --steps 0 asks for epochs; before the steps, which it would reset.
      {{kRnn, kAe, kVae}, "epochs", 20},
      // A length in steps, not epochs, so the time does not grow with the corpus: a few minutes
      // per family on one core of the development machine (docs/benchmarks.md, "Quality").
      // --epochs or --steps replace it.
      {{kRnn}, "steps", 1200},
      // The dancer travels: the RNN proposes the frames' centre step beside each centred pose,
      // each step losing its drift before it is fed back. Salsa fid_k at training seeds 1 / 2 / 3
      // 1.16 / 1.55 / 1.27x real unprompted instead of 2.05 / 2.71 / 3.02x; Bandai-Namco
      // 0.46-1.41x, jerk 1.73-1.94x but 2.29x at seed 3 unprompted (docs/benchmarks.md, "The
      // dancer travels").
      {{kRnn}, "travel-velocity", true},
      {{kAe}, "steps", 20000},
      // 12000 VAE steps: the conv-grid VAE below, mirror images and all, in 8 min 4 s at the
      // default 2 threads on the idle 2-core machine (8000: 30.2 mm held out on Bandai-Namco,
      // 12000: 28.7 mm).
      {{kVae}, "steps", 12000},
      // Convolutions over time: on Bandai-Namco, 2000 steps took 59 s instead of 257 s and
      // reconstructed held-out phrases to 59 mm instead of 80 mm; 8000 steps, 49 mm (free bits
      // 0.05, as the LSTM VAE has).
      // ... whose latent is a grid over time (conv-grid: 16 channels at each of the phrase's 4
      // eighths, 64 units) instead of one vector from a dense layer that read the whole phrase,
      // with 256 channels: held-out reconstruction on Bandai-Namco 30.2 / 30.0 mm at seeds 1 / 2
      // instead of 39.3 / 38.8, σ3/σ0.5 3.88 / 3.08, salsa 36.2 instead of 59.3 mm (8000
      // steps, docs/benchmarks.md, "A latent per eighth of the phrase"; 12000 steps: 28.7 mm,
      // σ3/σ0.5 4.43). 128 channels: 32.2 mm; latent 32 / 128: 35.1 / 36.4 mm.
      {{kVae}, "arch", "conv-grid"},
      {{kVae}, "hidden", 256},
      // ... and half its training phrases mirrored left for right (points paired by their
      // Left/Right names; figures without them train unmirrored, with a warning): held-out
      // salsa 36.4 -> 29.7 mm, Bandai-Namco 28.7 -> 28.4 mm, σ3/σ0.5 4.64 / 4.41 (12000 steps).
      // The conv VAE before the grid had not gained from it (43.8 against 39.3 mm).
      {{kVae}, "mirror", true},
      // Each latent unit keeps at least 0.2 nats: on Bandai-Namco (8000 steps) held-out
      // reconstruction 44.8 instead of 48.7 mm and σ3/σ0.5 2.95 instead of 2.45, samples still
      // moving (stagnation 0). With the LSTM VAE 0.5 had made samples stand still.
      {{kVae}, "free-bits", 0.2},
      // Phrases replayed at a random speed in [1/1.5, 1.5] at half the learning rate: held-out
      // reconstruction on Bandai-Namco 39.3 instead of 44.8 mm and σ3/σ0.5 3.07 instead of
      // 2.95 (8000 steps; time warp alone 40.4 mm / 2.78, lr 5e-4 alone 40.7 mm / 2.70).
      // Mirror images did not help that conv VAE (43.8 mm) or the salsa RNN (fid_k 3.9x); the
      // grid VAE above gains from them.
      {{kVae}, "time-warp", 1.5},
      {{kVae}, "lr", 5e-4},
      // Each phrase's latent refined by 50 Adam steps on its ELBO after the encoder: held-out
      // reconstruction on salsa 30.9 -> 22.2 mm at seed 2, 29.7 -> 21.5 at seed 1, the same
      // weights (docs/benchmarks.md, "The encoder's first guess, refined"). The encoder, fitted
      // to 14 salsa takes, places a phrase it never saw near its latent, not at it.
      {{kVae}, "refine-steps", 50},
      // Tried on top of this and not kept (2026-12-17, docs/benchmarks.md, "Regularisers"):
      // weight-decay 0.5 (46.4 mm), dropout 0.1 (39.7), time-reverse 0.5 (40.8), lr-end 0.1
      // (41.2), stride 2 (43.1); input-noise-mm 10 gave 37.2 mm at seed 1 but 48.4 and 40.7 at
      // seeds 2 and 3. This recipe itself: 39.3 / 38.8 / 39.8 mm at seeds 1 / 2 / 3, σ3/σ0.5
      // 3.07 / 2.77 / 2.67.

      // Phrases turned to face forward learn faster than phrases turned at random (held-out
      // error 74 vs 90 mm after 2500 steps on Bandai-Namco); generation puts the facing back.
      // The trainer falls back to random turns for figures without named hips/shoulders.
      {{kVae}, "remove-orientation", true},
      {{kVae}, "rotate", false},
  };
  return rows;
}

}  // namespace

ModelOptions preset_options(Family family, const std::string& preset) {
  if (preset != "paper" && preset != "quick")
    throw_bad_argument(fmt::format("unknown preset '{}': expected paper or quick", preset));
  ModelOptions o;
  o.family = family;
  o.preset = preset;
  for (const PresetRow& row : preset == "paper" ? paper_rows() : quick_rows())
    if (std::count(row.families.begin(), row.families.end(), family))
      apply_settings(o, {{row.key, row.value}}, "preset " + preset);
  return o;
}

namespace {

// One value the model file stores: where (group, key), in which member, and since when.
struct FileField {
  const char* group;
  std::string key;
  Bind bind;
  int since = 1;
  nlohmann::json old;  // what a file of a schema before `since` without it was trained with
};

#define CHOREO_STORED(group, member) \
  FileField { #group, #member, CHOREO_MEMBER(group, member).bind }

// Every row of the settings table, then the members of ModelOptions that are stored but are no
// setting: each family's own epoch count (the "epochs" setting is common.epochs, which replaces
// it when set) and choices that only the code makes. family and preset are not here: they choose
// the family's options before any of these is read (model_options_from_json).
const std::vector<FileField>& file_fields() {
  static const std::vector<FileField> fields = [] {
    std::vector<FileField> out;
    for (const Setting& s : table()) {
      std::string key = *s.file_key ? s.file_key : s.key;
      std::replace(key.begin(), key.end(), '-', '_');
      out.push_back({s.member.group, key, s.member.bind, s.since, s.old});
    }
    for (FileField f : {CHOREO_STORED(rnn, epochs), CHOREO_STORED(pose_ae, epochs),
                        CHOREO_STORED(seq_vae, epochs), CHOREO_STORED(common, center),
                        CHOREO_STORED(common, normalize), CHOREO_STORED(common, max_val_windows)})
      out.push_back(f);
    return out;
  }();
  return fields;
}

#undef CHOREO_STORED
#undef CHOREO_MEMBER

constexpr const char* kWhat = "model options";

[[noreturn]] void bad_file(const std::string& message) {
  throw Error(ErrorKind::BadInput, fmt::format("{}: {}", kWhat, message));
}

// A model file's options brought to kOptionsSchema one step at a time: the step to schema v
// fills in the keys that every file of schema v stores and older ones may lack, with what those
// were trained with. Schema 1 is every file from before the schema was stored (choreo 0.1 to
// 0.2.1). A step that renames or reinterprets a key goes in this loop under its version.
nlohmann::json upgraded(nlohmann::json j) {
  if (!j.is_object()) bad_file(fmt::format("expected a JSON object, got {}", j.dump()));
  int schema = 1;
  if (j.contains("schema")) {
    const nlohmann::json& v = j["schema"];
    if (!v.is_number_integer() || v.get<long long>() < 1)
      bad_file(fmt::format("key 'schema': expected an integer from 1, got {}", v.dump()));
    if (v.get<long long>() > kOptionsSchema)
      bad_file(
          fmt::format("schema {} was written by a newer choreo; this one reads schema {} and older "
                      "(update choreo)",
                      v.dump(), kOptionsSchema));
    schema = v.get<int>();
  }
  for (int to = schema + 1; to <= kOptionsSchema; ++to)
    for (const FileField& f : file_fields())
      if (f.since == to && j.contains(f.group) && j[f.group].is_object() &&
          !j[f.group].contains(f.key))
        j[f.group][f.key] = f.old;
  j["schema"] = kOptionsSchema;
  return j;
}

}  // namespace

nlohmann::json to_json(const ModelOptions& o) {
  ModelOptions copy = o;  // the table binds to mutable members; nothing is written
  nlohmann::json j = {
      {"schema", kOptionsSchema}, {"family", to_string(o.family)}, {"preset", o.preset}};
  for (const FileField& f : file_fields()) j[f.group][f.key] = value_of(f.bind(copy));
  return j;
}

ModelOptions model_options_from_json(const nlohmann::json& stored) {
  const nlohmann::json j = upgraded(stored);
  ModelOptions o;
  if (!j.contains("family") || !j["family"].is_string())
    bad_file("key 'family': expected rnn, pose-ae or seq-vae");
  try {
    o.family = parse_family(j["family"].get<std::string>());
  } catch (const Error& e) {
    bad_file(fmt::format("key 'family': {}", e.what()));
  }
  o.preset = j.contains("preset")
                 ? get_as<std::string>(j["preset"], kWhat, "preset", ErrorKind::BadInput)
                 : "paper";
  for (const FileField& f : file_fields()) {
    const std::string key = fmt::format("{}.{}", f.group, f.key);
    if (!j.contains(f.group)) bad_file(fmt::format("key '{}' is missing", f.group));
    if (!j[f.group].is_object())
      bad_file(fmt::format("key '{}': expected an object, got {}", f.group, j[f.group].dump()));
    if (!j[f.group].contains(f.key)) bad_file(fmt::format("key '{}' is missing", key));
    set(f.bind(o), j[f.group][f.key], kWhat, key, ErrorKind::BadInput);
  }
  return o;
}

}  // namespace choreo
