#include "phases.h"

#include <algorithm>
#include <vector>

namespace whirl::prior::internal {

double ArcLength(const std::vector<PriorTrackSample>& track, const std::vector<int>& valid, int last) {
  double length = 0.0;
  for (int k = 1; k <= last; ++k) length += (track[valid[k]].p_BH - track[valid[k - 1]].p_BH).norm();
  return length;
}
ArcPoint HalfWayAlong(const std::vector<PriorTrackSample>& track, const std::vector<int>& valid,
                      int last) {
  std::vector<double> arc(last + 1, 0.0);
  for (int k = 1; k <= last; ++k) {
    arc[k] = arc[k - 1] + (track[valid[k]].p_BH - track[valid[k - 1]].p_BH).norm();
  }
  ArcPoint out{track[valid[0]].p_BH, track[valid[0]].t_s};
  const double half = 0.5 * arc[last];
  for (int k = 1; k <= last && half > 0.0; ++k) {
    if (arc[k] < half) continue;
    const double a = (half - arc[k - 1]) / std::max(arc[k] - arc[k - 1], 1e-12);
    out.p_B = (1.0 - a) * track[valid[k - 1]].p_BH + a * track[valid[k]].p_BH;
    out.t_s = (1.0 - a) * track[valid[k - 1]].t_s + a * track[valid[k]].t_s;
    break;
  }
  return out;
}

void SetWaypoints(const FrameGrid& grid, const Run& segment,
                  const std::vector<Eigen::Vector3d>& p_B, HumanPrior& prior) {
  const int first_frame = grid.first_frame, i0 = segment.begin, i1 = segment.end;
  prior.frame_interaction = first_frame + i0;
  prior.frame_end = first_frame + i1;
  prior.t_interaction_s = prior.track[i0].t_s;
  prior.t_end_s = prior.track[i1].t_s;
  prior.h_interaction_B = p_B[i0];
  prior.h_end_B = p_B[i1];
  {
    std::vector<int> valid;
    for (int i = i0; i <= i1; ++i) {
      if (p_B[i].allFinite()) valid.push_back(i);
    }
    const ArcPoint mid = HalfWayAlong(prior.track, valid, static_cast<int>(valid.size()) - 1);
    prior.h_mid_B = mid.p_B;
    prior.t_mid_s = mid.t_s;
  }
}

}  // namespace whirl::prior::internal
