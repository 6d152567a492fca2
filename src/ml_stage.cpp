// Anchors the choreo_ml library so it always has one source (its stage folders are globbed).
namespace choreo {
const char* ml_stage_name() { return "choreo_ml"; }
}  // namespace choreo
