// choreo: learn a dancer's movement from motion capture, generate new choreography from it.
// This is the library's public header: link choreo::choreo (CMake: find_package(choreo)) or
// `pkg-config --cflags --libs choreo`. It includes no LibTorch header; LibTorch is linked, not
// compiled against. docs/architecture.md shows where each concept lives.
//
//   #include <choreo/choreo.h>
//   using namespace choreo;
//
//   // 1. Motion capture in (BVH, C3D, NPY, JSON or CSV, chosen by the extension).
//   Motion take = read_motion("take.bvh");
//
//   // 2. Train a model on files or folders of takes. "paper" is the paper's sizes (hours),
//   //    "quick" trains a usable model on a laptop CPU in minutes.
//   TrainRequest req;
//   req.options = preset_options(Family::Rnn, "quick");   // or PoseAe, SeqVae
//   req.data = {"takes/"};
//   req.out = "dancer.rnn.choreo";
//   TrainResult trained = train_model(req);
//
//   // 3. Load it: one self-describing file holds the weights, the preprocessing, the skeleton
//   //    and a stretch of real frames to start from (Model::meta()).
//   Model rnn = Model::load("dancer.rnn.choreo");
//
//   // 4. Generate. An LSTM+MDN continues a phrase (or dances from nothing: prompt nullptr)...
//   RnnGenerateOptions g;
//   g.frames = 300;
//   RnnGenerated more = generate_rnn(rnn, &take, /*prompt_start=*/0, g);
//   //    ... a sequence VAE varies a phrase by σ or samples new ones ...
//   Model vae = Model::load("dancer.vae.choreo");
//   VaryOptions v;
//   v.sigma = 0.5f;
//   std::vector<Motion> varied = vary_phrase(vae, take, /*start=*/0, /*frames=*/0, v);
//   std::vector<Motion> fresh = sample_phrases(vae, /*count=*/4, /*sigma=*/1.0f, /*seed=*/7);
//   //    ... and a pose autoencoder turns a take into a path through its latent space.
//   Model ae = Model::load("dancer.ae.choreo");
//   LatentTrajectory path = encode_trajectory(ae, take);
//   Motion back = decode_trajectory(ae, path.codes, path.frames, &path.transforms);
//
//   //    ... and every family fills a gap of a take: in-betweening, a segment redone, keys, a
//   //    body region ("arms"), a floor path; outside the gaps the take is kept exactly.
//   FillRequest redo;
//   redo.gaps = {parse_gap("4s:6s", take.fps)};
//   redo.joints = resolve_region(take, "arms");
//   std::vector<Motion> choices = fill_motion(vae, take, redo, FillOptions{});
//
//   // 5. Feet that stay planted (each foot contact locked, the legs by two-bone IK), then write
//   //    positions in any format but BVH; BVH with joint rotations fitted to them.
//   CleanFeetReport feet = clean_feet(more.takes[0]);
//   write_motion("continued.npy", more.takes[0]);
//   export_bvh("continued.bvh", more.takes[0], "continued", /*skeleton_path=*/"", {});
//
// Errors: every call throws choreo::Error (motion/error.h), whose kind() says whose fault it
// is (BadInput: a file; BadArgument: a caller's value; Io; Unsupported) and whose message names
// the file and the place ("take.bvh:3: expected 'ROOT', got 'HIERARCHY'"). A Model is used
// from one thread at a time.
#pragma once

#include "edit/clean_feet.h"
#include "export/character_export.h"
#include "generate/fill.h"
#include "generate/latent_paths.h"
#include "generate/rnn_generate.h"
#include "generate/vae_vary.h"
#include "models/model.h"
#include "models/options.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/io.h"
#include "motion/motion.h"
#include "train/evaluate.h"
#include "train/trainer.h"
