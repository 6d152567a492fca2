// Anchors the choreo_studio library so it always has one source (studio/ is globbed).
namespace choreo {
const char* studio_stage_name() { return "choreo_studio"; }
}  // namespace choreo
