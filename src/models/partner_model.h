// choreo::PartnerModel: a trained duet partner (`choreo train duet`) behind a torch-free facade.
// Given one dancer of a couple, it makes the other: the follower of a lead or the lead of a
// follower, frame by frame and causally (each partner frame from the given dancer's frames up to
// it), placed in the given dancer's room. The file is a choreo model file (models/model_file.h)
// whose metadata says "kind": "duet-partner"; Model::load refuses it with a pointer here.
//
//   PartnerModel m = PartnerModel::load("salsa-duet.choreo");
//   Motion follower = m.partner(lead_take, DuetRole::Lead);   // as long as lead_take, same fps
//   PartnerStream live = m.stream(DuetRole::Lead);            // one frame at a time
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "duet/duet_take.h"
#include "duet/partner_features.h"
#include "motion/motion.h"
#include "preprocess/body.h"

namespace choreo {

inline constexpr const char* kPartnerModelKind = "duet-partner";

// True when the model file's metadata says it is a duet partner (reads the header only; false
// for any other or unreadable file).
bool is_partner_model_file(const std::string& path);

// Everything a partner model's metadata holds, typed (meta["duet"]).
struct PartnerMeta {
  float fps = 30.0f;        // the frame rate it was trained at; takes are resampled to it
  int hidden = 128, layers = 2;
  Motion lead_shape, follow_shape;  // zero frames: names, skeleton, edges, up, unit
  BodyModel lead_body, follow_body; // each dancer's bones and joints, fitted on the training takes
  std::vector<float> input_mean, input_std, output_mean, output_std;
  // The dancers' mean height (duet/duet_measures.h, DancerTrack) and how the partner's place is
  // settled (duet/partner_features.h, PlacementOptions): her torso is kept 1.25 × the clash
  // distance from his. Files without them: 0 (no keeping apart) and 0.1 s.
  float height = 0.0f;
  float settle_seconds = 0.1f;
  nlohmann::json training = nlohmann::json::object();  // steps, loss, seconds, data, threads

  int points() const { return lead_shape.points; }
  const Motion& shape(DuetRole role) const { return role == DuetRole::Lead ? lead_shape : follow_shape; }
  const BodyModel& body(DuetRole role) const { return role == DuetRole::Lead ? lead_body : follow_body; }
  // How the partner of `given_role` is placed (torso points from the shapes' "torso" region).
  PlacementOptions placement(DuetRole given_role) const;
};
nlohmann::json to_json(const PartnerMeta& meta);
// Throws choreo::Error (BadInput) naming `path` for a malformed block.
PartnerMeta partner_meta_from_json(const nlohmann::json& j, const std::string& path);

class PartnerModel;

// The partner made live: push the given dancer's frames one at a time (positions in the room, the
// model's points), get the partner's frame for each. The first frame pushed starts the stream.
// Frames are taken as arriving at the model's fps. One thread at a time; must not outlive its
// model.
class PartnerStream {
 public:
  PartnerStream(PartnerStream&&) noexcept;
  PartnerStream& operator=(PartnerStream&&) noexcept;
  ~PartnerStream();
  // `frame`: points × 3 of the given dancer; returns the partner's points × 3.
  std::vector<float> push(const float* frame);

 private:
  friend class PartnerModel;
  struct Impl;
  explicit PartnerStream(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class PartnerModel {
 public:
  // Throws choreo::Error naming the file (not a partner model, bad metadata, weights that do not
  // match).
  static PartnerModel load(const std::string& path);
  PartnerModel(PartnerModel&&) noexcept;
  PartnerModel& operator=(PartnerModel&&) noexcept;
  ~PartnerModel();

  const PartnerMeta& meta() const;

  // The other dancer of `given`, a solo take of `given_role`'s points (throws choreo::Error
  // naming `what` when they differ from the model's: "the lead take has 31 points, the model's
  // lead has 43"). The result has given's frame count, fps, up and unit, and the partner role's
  // names and skeleton; it is made at the model's fps and resampled to given's.
  Motion partner(const Motion& given, DuetRole given_role, const std::string& what = "the take") const;
  PartnerStream stream(DuetRole given_role) const;

 private:
  struct Impl;
  explicit PartnerModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  friend class PartnerStream;
};

// A couple from one dancer: `dancer` (a solo take of the other role's points: a solo model's
// generated dance, a variation, a real take) and the partner `model` makes for it in role
// `made`, joined as one duet take (duet/duet_take.h). Throws as PartnerModel::partner.
Motion duet_with_partner(const PartnerModel& model, const Motion& dancer, DuetRole made,
                         const std::string& what = "the take");

}  // namespace choreo
